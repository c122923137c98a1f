//! Guide shoes: arcs convex towards the chain, carried by a fixed or pivoting guide.

use super::vec2::{add, rotate};
use crate::model::{Guide, Shoe};

/// A shoe placed in the world for the current guide angle.
#[derive(Clone, Copy, Debug)]
pub struct PlacedShoe {
    pub centre: [f64; 2],
    pub radius: f64,
    pub mid_dir: [f64; 2],
    pub cos_half: f64,
}

pub fn place(guide: &Guide, shoe: &Shoe, cos_a: f64, sin_a: f64) -> PlacedShoe {
    let origin = guide.pivot.unwrap_or([0.0, 0.0]);
    PlacedShoe {
        centre: add(origin, rotate(shoe.centre, cos_a, sin_a)),
        radius: shoe.radius,
        mid_dir: rotate(shoe.mid_dir, cos_a, sin_a),
        cos_half: shoe.cos_half,
    }
}
