//! camchain-core: the timing-drive solver of camchain, in pure Rust.
//!
//! The model (frozen, compiled from validated config) is kept apart from the
//! mutable state, as MuJoCo separates `mjModel` and `mjData`. One step is
//! kinematics -> contact detection -> forces -> integration -> recording.
//!
//! - `spec`: the spec handed over (JSON or struct), `error`: what is refused;
//! - `model`: the frozen `Model` compiled from the spec;
//! - `state`: the layout of positions and velocities, kick and drift;
//! - `data`: state vectors, per-element outputs, contact list, scratch of a run;
//! - `geometry`: link, tooth and shoe shapes, contact pairs (local detection);
//! - `forces`: bushing, contact law, tensioner, cam load, driver motion, each
//!   with its own parameter types;
//! - `contacts`: detection into the contact list, then the contact forces;
//! - `contact_memory`: what a contact keeps while closed (impact speed, friction anchor);
//! - `joints`: the bushing stage (joint forces, link force sums);
//! - `evaluate`: the kinematics, tensioner and body-motion stages;
//! - `integrate`: the stages of a step in their order (`Stages`, written once
//!   for the run, the staged profile and the reference kernels), velocity
//!   Verlet, the step rule, divergence checks;
//! - `assembly`: static pre-load by dynamic relaxation, running start;
//! - `record`: the table of recorded fields, the recorder;
//! - `simulation`: model + data + recorder, what the binding drives.

pub mod assembly;
pub mod contact_memory;
pub mod contacts;
pub mod data;
pub mod error;
pub mod evaluate;
pub mod forces;
pub mod geometry;
pub mod integrate;
pub mod joints;
pub mod linearise;
pub mod model;
pub mod record;
#[cfg(any(test, feature = "reference"))]
pub mod reference;
pub mod simulation;
pub mod spec;
#[cfg(any(test, feature = "reference"))]
pub mod staged;
pub mod state;

pub use data::{Data, Status};
pub use error::ModelError;
pub use model::Model;
pub use simulation::Simulation;
pub use spec::ModelSpec;

/// Version of the core crate, exposed to Python so a build can be identified.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

#[cfg(test)]
mod tests {
    #[test]
    fn version_is_semver() {
        assert_eq!(super::VERSION.split('.').count(), 3);
    }
}
