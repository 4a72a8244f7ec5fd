//! Unsteady strip aerodynamics with Peters finite-state inflow. See `docs/theory/aero.md`.
//!
//! - [`peters`]: the inflow model (matrices `A`, `b`, `c`, `d`, state equation).
//! - [`theodorsen`]: exact `C(k)` and Wagner's function for verification.

pub mod peters;
pub mod theodorsen;

pub use peters::{DEFAULT_INFLOW_STATES, PetersInflow};
pub use theodorsen::{theodorsen_exact, wagner_jones};
