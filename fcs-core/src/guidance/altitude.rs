//! The altitude law (Eq. 17) and its merge into the guidance output.

use nalgebra::Vector3;

use super::{GuidanceConfig, GuidanceOutput, GuidanceStatus, MAX_ABS_POSITION_M, clamp};
use crate::Real;

/// Altitude law, paper Eq. 17: `gamma_c = (h_c - h) / L_h` clamped to `±gamma_max`.
/// Returns `(gamma_c, saturated)`. With `h_dot = V sin(gamma_c)` and small angles the altitude
/// error decays as `exp(-V t / L_h)`. Non-finite or out-of-range altitudes or an invalid config
/// give `(0, false)`; use [`altitude_inputs_valid`] to tell.
pub fn altitude_command<T: Real>(config: &GuidanceConfig<T>, h_c_m: T, h_m: T) -> (T, bool) {
    if !config.is_valid() || !altitude_inputs_valid(h_c_m, h_m) {
        return (T::zero(), false);
    }
    let gamma = (h_c_m - h_m) / config.lh_m;
    let g = clamp(gamma, -config.gamma_max_rad, config.gamma_max_rad);
    (g, g != gamma)
}

/// True if both altitudes are finite and within `±MAX_ABS_POSITION_M`.
pub fn altitude_inputs_valid<T: Real>(h_c_m: T, h_m: T) -> bool {
    let max = T::cast_f64(MAX_ABS_POSITION_M);
    h_c_m.is_finite_real() && h_m.is_finite_real() && h_c_m.abs() <= max && h_m.abs() <= max
}

/// Fill in the altitude law; an invalid altitude input turns the status into `InvalidInput`.
pub(super) fn with_altitude<T: Real>(
    config: &GuidanceConfig<T>,
    mut out: GuidanceOutput<T>,
    position_i_m: &Vector3<T>,
    h_c_m: T,
) -> GuidanceOutput<T> {
    let h = position_i_m.z;
    if altitude_inputs_valid(h_c_m, h) {
        let (g, sat) = altitude_command(config, h_c_m, h);
        out.gamma_c_rad = g;
        out.gamma_saturated = sat;
    } else {
        out.gamma_c_rad = T::zero();
        out.gamma_saturated = false;
        out.status = GuidanceStatus::InvalidInput;
    }
    out
}
