//! Shapes and contact detection: links, sprocket teeth, guide shoes.
//!
//! Detection is local: a pin is tested only against the one tooth nearest to
//! it on a sprocket it is close to, and a link back only against the shoes it
//! lies over, so the cost grows linearly with the link count.

pub mod link;
pub mod pair;
pub mod shoe;
pub mod tooth;
pub mod vec2;

/// One contact found by detection, seen from the link it acts on.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Contact {
    /// World point where the force acts (on both bodies).
    pub point: [f64; 2],
    /// Unit normal of the force on the link.
    pub normal: [f64; 2],
    /// Penetration depth [m], > 0.
    pub depth: f64,
    /// Which corner made it, where a pair has several (`pair::edge_on_convex`:
    /// 0, 1 the link edge's ends on the facing edge, 4 to 7 on the other
    /// lines; 2, 3 the facing edge's ends, 8 the far corner on the link edge,
    /// 9 to 12 the corners on the plate's other lines), else 0.
    pub vertex: u8,
}
