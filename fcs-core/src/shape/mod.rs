//! Deformed reference-line reconstruction from strain-sensor curvatures.
//!
//! The wing reference line is parametrised by the signed arc length s (m) of the UNDEFORMED line,
//! 0 at the root (wing centre), positive toward the right tip. The root frame R is the local beam
//! frame at s = 0 (axis 1 spanwise to the right, 2 forward, 3 up), so the reconstruction is
//! relative to R: it gives the position `r(s)` (R components) and the rotation C^{B(s) R} of the
//! local beam frame. Both follow from the beam kinematics (reference §4; the reference line is
//! inextensible, γ ≈ 0):
//!
//! ```text
//!   C' = -K~ C,   r' = C^T e1,   K = k (initial curvature/twist) + κ (measured elastic curvature)
//! ```
//!
//! integrated from s = 0 outward on BOTH halves (rightward in +s; leftward the same equations in
//! −s). Method (see `docs/theory/controller.md, Part A`):
//! - Breakpoints: nodes, valid sensor stations and kinks. Between breakpoints K(s) is smooth (the
//!   measured curvature is interpolated linearly — or by cubic Hermite, [`Interpolation`] —
//!   between valid stations; k is constant per straight segment), so the interval is split into
//!   `substeps` equal sub-steps with K frozen at the sub-step midpoint and the EXACT solution for
//!   constant K is used per sub-step:
//!   C ← exp(−K~ h) C, r ← r + C^T h J(K h) e1 (J = SO(3) left Jacobian). Constant K is therefore
//!   reproduced exactly (a circular arc or helix to round-off); a varying K gives a second-order
//!   (midpoint/Magnus) error in the sub-step length.
//! - Kinks (dihedral Γ, positive raising the outboard part): C ← C2(−Γ) C on the right half,
//!   C2(+Γ) C on the left half (frame rotation about the local forward axis 2).
//! - Invalid stations (flag false, non-finite or implausible curvature) are dropped: the curvature
//!   is interpolated between the nearest valid neighbours (bridged).
//! - Beyond the outermost valid station of a half: [`Extrapolation::TaperToTip`] (default) ramps
//!   the curvature linearly to zero at the tip (a free tip carries no bending or torsion moment,
//!   so κ = M/EI vanishes there); [`Extrapolation::Hold`] keeps the outermost value. Between the
//!   innermost valid stations of the two halves the interpolation runs straight across the root
//!   (the moment is continuous there). With no valid station at all the previous shape is held
//!   (the undeformed shape before the first valid frame) and the status says so.
//! - Deformation rates: successive reconstructions are differenced, (r_n(t) − r_n(t−dt))/dt and
//!   −log(C_n(t) C_n(t−dt)^T)/dt, and passed through a first-order low-pass
//!   y ← y + dt/(τ + dt) (x − y) (backward-Euler discretisation of τ y' + y = x). The results
//!   are velocities and angular velocities of the node frames RELATIVE to R, in R components.
//!
//! Capacities are fixed at compile time (`NS` stations, `NN` nodes, at most
//! [`MAX_KINKS_PER_HALF`] kinks per half) and the counts in use come with the geometry
//! ([`WingGeometry::station_count`], [`WingGeometry::node_count`]), so one build serves wings of
//! different discretisations; every loop is bounded by the capacities; no allocation. [`ShapeEstimator`] holds geometry,
//! workspace and state and updates in place once per sensor frame.

mod estimator;
mod geometry;
mod profile;
mod reconstruct;
mod strain;

pub use estimator::{ShapeEstimator, ShapeStatus};
pub use geometry::{
    Extrapolation, GeometryError, HalfWing, Interpolation, Kink, NodeShape, WingGeometry,
};
pub use profile::CurvatureProfile;
pub use reconstruct::reconstruct;
pub use strain::{StrainMappingError, stations_from_hal};

/// Capacity of the kink list of each half wing.
pub const MAX_KINKS_PER_HALF: usize = 8;
/// Upper bound of [`WingGeometry::substeps`] (sub-steps per breakpoint interval).
pub const MAX_SUBSTEPS: usize = 256;
/// Upper bound for the node and station counts accepted by [`WingGeometry::new`].
pub const MAX_POINTS: usize = 64;
/// Plausibility limit of a measured curvature component (1/m): a station reporting a bending
/// radius below 1 mm is treated as failed (invalid).
pub const MAX_ABS_CURVATURE_PER_M: f64 = 1.0e3;
/// Accepted range of the frame interval for the rate estimate (s); outside it the rates are held.
pub const DT_RANGE_S: (f64, f64) = (1.0e-6, 10.0);
