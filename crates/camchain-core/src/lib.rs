//! camchain-core: the timing-drive solver of camchain, in pure Rust.
//!
//! The model (frozen, compiled from validated config) is kept apart from the
//! mutable state, as MuJoCo separates `mjModel` and `mjData`. One step is
//! kinematics -> contact detection -> forces -> integration -> recording.
//!
//! - `model`: the spec handed over (JSON or struct) and the frozen `Model`;
//! - `data`: positions, velocities, force sums and scratch of a run;
//! - `geometry`: link, tooth and shoe shapes, contact pairs (local detection);
//! - `forces`: bushing, contact law, tensioner, cam load, driver motion;
//! - `evaluate`: one force evaluation (the pipeline up to accelerations);
//! - `integrate`: velocity Verlet step, the step rule, divergence checks;
//! - `assembly`: static pre-load by dynamic relaxation, running start;
//! - `record`: sampled states and interval-averaged forces;
//! - `simulation`: model + data + recorder, what the binding drives.

pub mod assembly;
pub mod data;
pub mod evaluate;
pub mod forces;
pub mod geometry;
pub mod integrate;
pub mod model;
pub mod record;
pub mod simulation;

pub use data::{Data, Status};
pub use model::{Model, ModelError, ModelSpec};
pub use simulation::Simulation;

/// Version of the core crate, exposed to Python so a build can be identified.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

#[cfg(test)]
mod tests {
    #[test]
    fn version_is_semver() {
        assert_eq!(super::VERSION.split('.').count(), 3);
    }
}
