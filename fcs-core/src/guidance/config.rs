//! Parameters of the guidance laws and the input ranges they accept.

use crate::Real;

#[cfg(doc)]
use super::GuidanceStatus;

/// Largest accepted magnitude of any position coordinate, path coordinate, radius or altitude
/// (m). Larger values (≈ 2.5 Earth circumferences) are rejected as corrupt; the bound also keeps
/// every intermediate product finite in `f32`.
pub const MAX_ABS_POSITION_M: f64 = 1.0e8;

/// Largest accepted magnitude of any velocity component (m/s); larger values are rejected as
/// corrupt.
pub const MAX_ABS_VELOCITY_M_S: f64 = 1.0e4;

/// Largest accepted `L1` and `L_h` (m).
pub const MAX_LOOKAHEAD_M: f64 = 1.0e7;

/// Tunable parameters of the guidance laws (paper §III.C.1 and §IV.B; seed values in
/// [`GuidanceConfig::seed`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceConfig<T: Real> {
    /// Lateral look-ahead distance `L1` (m), Eq. 16; must be in `(0, MAX_LOOKAHEAD_M]`. Sets the
    /// straight-line natural frequency `omega_n = sqrt(2) V / L1` and the smallest trackable
    /// circle radius `L1 / 2`.
    pub l1_m: T,
    /// Vertical look-ahead distance `L_h` (m), Eq. 17; must be in `(0, MAX_LOOKAHEAD_M]`. The
    /// altitude response is first order with time constant `L_h / V`.
    pub lh_m: T,
    /// Saturation of the commanded flight-path angle, `|gamma_c| <= gamma_max_rad`; must be in
    /// `(0, pi/2]`. Keeps the climb demand within what thrust can deliver for large altitude
    /// steps (Eq. 17 itself is unbounded).
    pub gamma_max_rad: T,
    /// Ground speed (m/s) below which the track direction `chi` and therefore `eta` are
    /// considered undefined: the lateral demand is set to zero and the status is
    /// [`GuidanceStatus::LowGroundSpeed`]. Must be finite and `>= 0`.
    pub min_ground_speed_m_s: T,
}

impl<T: Real> GuidanceConfig<T> {
    /// The seed paper's values: `L1 = L_h = 1219 m` (100-s time scales at `V = 12.19 m/s`),
    /// with `gamma_max = 0.2 rad` and `min_ground_speed = 1 m/s` (project choices; the seed never
    /// commands more than 0.01 rad and flies at 12.19 m/s).
    pub fn seed() -> Self {
        Self {
            l1_m: T::cast_f64(1219.0),
            lh_m: T::cast_f64(1219.0),
            gamma_max_rad: T::cast_f64(0.2),
            min_ground_speed_m_s: T::cast_f64(1.0),
        }
    }

    /// True if every field is finite and within its documented range.
    pub fn is_valid(&self) -> bool {
        let max_l = T::cast_f64(MAX_LOOKAHEAD_M);
        let zero = T::zero();
        self.l1_m.is_finite_real()
            && self.lh_m.is_finite_real()
            && self.gamma_max_rad.is_finite_real()
            && self.min_ground_speed_m_s.is_finite_real()
            && self.l1_m > zero
            && self.l1_m <= max_l
            && self.lh_m > zero
            && self.lh_m <= max_l
            && self.gamma_max_rad > zero
            && self.gamma_max_rad <= T::frac_pi_2()
            && self.min_ground_speed_m_s >= zero
    }
}
