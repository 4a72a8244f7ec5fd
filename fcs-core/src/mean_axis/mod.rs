//! Mean-axis quantities from the reconstructed shape and the onboard mass model (paper Eqs. 1–13).
//!
//! The aircraft is a set of rigid bodies (paper §III.B.1): point masses with their own rotary
//! inertia, each attached to a node of the reconstructed reference line ([`crate::shape`]) with a
//! fixed offset in that node's beam frame. From the shape (positions, orientations, velocities
//! relative to the root frame R), the root's inertial velocity and angular velocity, every body's
//! inertial velocity follows: `V^n = V_root + Ω_R × r^n + v_rel^n` (R components). Then
//! (R components, ρ^n = r^n − r_cg):
//! - M = Σ μ^n; r_cg = Σ μ^n r^n / M; P = Σ μ^n V^n (Eq. 1); V_cg = P / M (Eq. 12).
//! - I_cg = Σ μ^n ((ρ·ρ) 𝕀 − ρ ρ^T) (Eq. 6) + Σ 𝓘^n (bodies' own inertias).
//! - H_cg = Σ ρ^n × μ^n V^n + Σ 𝓘^n Ω^n (Eq. 4).
//! - Ω_M = I_cg^{-1} H_cg (Eq. 13, generalised): with the bodies' own inertias included in both
//!   I_cg and H_cg, the deformation then carries zero angular momentum about the cg relative to
//!   the mean axes INCLUDING the bodies' spin relative to M. [`RotaryInertia::PaperEq13`] uses
//!   the paper's literal form instead (point-mass parts only, Eq. 6 and Σ ρ × μV); both give
//!   Ω_M = Ω_R for rigid motion. Solved by a 3×3 Cholesky factorisation that reports a singular
//!   (non positive definite) matrix instead of failing.
//! - İ_cg (Eq. 9) with ρ̇ the derivative relative to the mean axes, ρ̇|_M = V^n − V_cg − Ω_M × ρ,
//!   plus (in `Include` mode) the rate of the bodies' own inertias in M: ω̃𝓘 − 𝓘ω̃,
//!   ω = Ω^n − Ω_M.
//!
//! Mean-axis ORIENTATION. The paper defines only the angular velocity of M; integrating it
//! drifts. This module defines the orientation algebraically, as Buckens' mean axes: the rotation
//! Q = C^{RM} minimising the mass-weighted squared distance between the current mass
//! distribution and the undeformed reference distribution, both about their own cgs:
//! `min_Q Σ μ^n |ρ^n − Q ρ0^n|²` over all mass, where each body's own distribution enters
//! through its second-moment tensor S = ½ tr(𝓘) 𝕀 − 𝓘 (so a wing whose masses lie on one line
//! still has a defined pitch). The maximiser of tr(Q^T B), B = Σ μ ρ ρ0^T + Σ C^T S C0, is found by
//! Horn's quaternion method (largest eigenvector of a symmetric 4×4 matrix), which always returns
//! a proper rotation. Buckens' condition linearised is Σ μ ρ0 × u = 0, whose time derivative is
//! the linearised Tisserand condition (zero relative angular momentum) that Eq. 13 enforces: the
//! two definitions agree to first order in the deformation (the difference of the rates is second
//! order, tested; for this wing the pitch inertia is small, so the pitch-rate difference can reach
//! several per cent under large deformation rates). [`OrientationMode::Blended`] removes that
//! inconsistency: it propagates C^{RM} with Ω_M − Ω_R and pulls it slowly (time constant τ)
//! toward the Buckens fit. Then C^{MI} = Q^T C^{RI}, the mean-axis
//! 3-1-2 Euler angles follow from it, and the inertial cg position and velocity from the root
//! GNSS position/velocity and the root attitude.
//!
//! All quantities are also provided in mean-axis components (`_ma`), as used by the force and
//! moment equations (paper Eqs. 14, 15, 19).

mod estimator;
mod fit;
mod mass_model;
mod outputs;

pub use estimator::{FlexibleStateEstimator, MeanAxisEstimator, OrientationMode};
pub use fit::{SolveStatus, best_fit_rotation, solve_spd3};
pub use mass_model::{MassModel, MassModelError, PointMass, RotaryInertia};
pub use outputs::{MeanAxisOutputs, MeanAxisStatus, RootMotion};

/// Plausibility limit of every input component of [`MeanAxisEstimator::update`] (positions in
/// m, velocities in m/s, rates in rad/s, rotation entries): beyond it the input is rejected.
pub const INPUT_LIMIT: f64 = 1.0e8;
