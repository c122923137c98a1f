//! Guide shoes: arcs convex towards the chain, carried by a fixed or pivoting guide.

use super::vec2::{add, rotate, scale};
use crate::model::{Guide, Shoe};

/// A shoe placed in the world for the current guide angle.
#[derive(Clone, Copy, Debug)]
pub struct PlacedShoe {
    pub centre: [f64; 2],
    pub radius: f64,
    pub mid_dir: [f64; 2],
    pub cos_half: f64,
    /// The two ends of the shoe: corners a plate back can ride over.
    pub ends: [[f64; 2]; 2],
}

pub fn place(guide: &Guide, shoe: &Shoe, cos_a: f64, sin_a: f64) -> PlacedShoe {
    let origin = guide.pivot.unwrap_or([0.0, 0.0]);
    let centre = add(origin, rotate(shoe.centre, cos_a, sin_a));
    let mid_dir = rotate(shoe.mid_dir, cos_a, sin_a);
    let sin_half = (1.0 - shoe.cos_half * shoe.cos_half).sqrt();
    let end = |s: f64| {
        add(
            centre,
            scale(rotate(mid_dir, shoe.cos_half, s), shoe.radius),
        )
    };
    PlacedShoe {
        centre,
        radius: shoe.radius,
        mid_dir,
        cos_half: shoe.cos_half,
        ends: [end(-sin_half), end(sin_half)],
    }
}
