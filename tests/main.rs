//! The one integration-test binary (one link of rapier instead of one per file).

mod rigid_body;
