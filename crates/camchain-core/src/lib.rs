//! camchain-core: the timing-drive solver of camchain, in pure Rust.
//!
//! The model (frozen, compiled from validated config) is kept apart from the
//! mutable state, as MuJoCo separates `mjModel` and `mjData`.

/// Version of the core crate, exposed to Python so a build can be identified.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

#[cfg(test)]
mod tests {
    #[test]
    fn version_is_semver() {
        assert_eq!(super::VERSION.split('.').count(), 3);
    }
}
