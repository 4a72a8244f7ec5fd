//! What one guidance evaluation returns: the status and the commands with their diagnostics.

use nalgebra::{Vector2, Vector3};

use crate::Real;

#[cfg(doc)]
use super::{
    GuidanceConfig, L1Guidance, MAX_ABS_POSITION_M, MAX_ABS_VELOCITY_M_S, WrongWayMonitor,
};

/// Outcome of one guidance evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GuidanceStatus {
    /// The `L1` circle meets the path ahead; Eq. 16 applied as published.
    Tracking,
    /// No reference point: the vehicle is farther than `L1` from the path. Fallback: aim at the
    /// closest point of the path (eta saturated at ±90°), which turns the vehicle toward the path
    /// and flies it in perpendicularly until the reference point reappears.
    NoReferencePointBeyondL1,
    /// No reference point: the `L1` circle encloses the whole commanded circle
    /// (`distance to centre + R < L1`, possible only near the centre of a circle with
    /// `L1/2 <= R < L1`). Fallback: aim at the circle point beyond the centre, on the line
    /// through the vehicle and the centre (the limit of the reference point at the region's
    /// boundary); the vehicle crosses the centre region and the reference point reappears.
    NoReferencePointPathInsideL1,
    /// The commanded circle is below the law's minimum radius (`R < L1/2`): with the configured
    /// `L1` no reference point would exist on the path (the `L1` circle would enclose it).
    /// Fallback: the circle is flown with the reduced look-ahead `L1_eff = R` (reference point
    /// 60° ahead on the circle, well damped; `l1_used_m` says so). On the path the demand is
    /// still exactly `V^2/R`; whether the airframe can fly it is for the inner loops to decide.
    CircleBelowMinimumRadius,
    /// Circles through [`L1Guidance`] only: the vehicle made a net full orbit against the
    /// commanded sense (the saturated law's wrong-way limit cycle); a maximum-rate turn away
    /// from the centre is commanded until it heads the commanded way ([`WrongWayMonitor`]).
    WrongWayEscape,
    /// Ground speed below `min_ground_speed_m_s`: `chi`/`eta` undefined, lateral demand 0.
    /// Geometry (reference point, cross-track, ΔR) and `gamma_c` are still valid.
    LowGroundSpeed,
    /// Invalid configuration (see [`GuidanceConfig::is_valid`]); all outputs zero.
    InvalidConfig,
    /// Non-finite or out-of-range input ([`MAX_ABS_POSITION_M`], [`MAX_ABS_VELOCITY_M_S`]). The
    /// affected part of the output is neutral (lateral: zero demand; altitude: `gamma_c = 0`);
    /// the caller should hold its previous command or enter a failsafe.
    InvalidInput,
}

impl GuidanceStatus {
    /// True when a reference point on the path exists (Eq. 16 as published).
    pub fn has_reference_point(self) -> bool {
        matches!(
            self,
            Self::Tracking | Self::LowGroundSpeed | Self::CircleBelowMinimumRadius
        )
    }

    /// True for [`Self::InvalidConfig`] and [`Self::InvalidInput`].
    pub fn is_error(self) -> bool {
        matches!(self, Self::InvalidConfig | Self::InvalidInput)
    }
}

/// Guidance commands and diagnostics (all finite whatever the input).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceOutput<T: Real> {
    /// Demanded lateral acceleration `a_l^d` (m/s^2), Eq. 16: along V axis 1, i.e. normal to the
    /// ground velocity, positive to the right of the track.
    pub accel_lateral_m_s2: T,
    /// Geometric `eta` (rad) in `(-pi, pi]`: angle from the ground velocity to the LOS to the aim
    /// point, positive to the right. `sin` is applied to `eta` clamped to `±pi/2`.
    pub eta_rad: T,
    /// True if `|eta| > pi/2` so the clamped value was used.
    pub eta_saturated: bool,
    /// Ground-track heading `chi = atan2(V_X, V_Y)` (rad), from +Y toward +X; `C^{VI} = C3(-chi)`.
    pub chi_rad: T,
    /// Horizontal ground speed `V_g` (m/s).
    pub ground_speed_m_s: T,
    /// Commanded flight-path angle `gamma_c` (rad), Eq. 17, saturated to `±gamma_max_rad`.
    pub gamma_c_rad: T,
    /// True if `gamma_c` was saturated.
    pub gamma_saturated: bool,
    /// Aim point (X, Y) in m: the reference point, or the fallback point (see `status`).
    pub reference_point_i_m: Vector2<T>,
    /// Signed distance from the path (m), positive when the PATH is to the right (the vehicle is
    /// left of the path, looking along the path direction), so that, flying along the path, a
    /// positive value calls for a right turn (positive `a_l^d`), as in `hal::Telemetry`.
    /// Circles: `+ΔR` clockwise, `-ΔR` counter-clockwise.
    pub cross_track_m: T,
    /// Circles: `ΔR = R(t) - R_c` (m), distance from the centre minus the radius; 0 otherwise.
    pub delta_r_m: T,
    /// Look-ahead distance actually used in Eq. 16 (m): `config.l1_m`, or the circle radius for a
    /// circle below the minimum radius ([`GuidanceStatus::CircleBelowMinimumRadius`]); 0 when
    /// the lateral output is invalid.
    pub l1_used_m: T,
    /// Active polyline leg (0 for lines and circles).
    pub leg_index: usize,
    /// What happened.
    pub status: GuidanceStatus,
}

impl<T: Real> GuidanceOutput<T> {
    /// Every command zero, tracking, in `const` contexts (storage, not an evaluation).
    pub const fn zero() -> Self {
        let z = T::ZERO;
        Self {
            accel_lateral_m_s2: z,
            eta_rad: z,
            eta_saturated: false,
            chi_rad: z,
            ground_speed_m_s: z,
            gamma_c_rad: z,
            gamma_saturated: false,
            reference_point_i_m: Vector2::new(z, z),
            cross_track_m: z,
            delta_r_m: z,
            l1_used_m: z,
            leg_index: 0,
            status: GuidanceStatus::Tracking,
        }
    }

    pub(super) fn neutral(status: GuidanceStatus) -> Self {
        Self {
            accel_lateral_m_s2: T::zero(),
            eta_rad: T::zero(),
            eta_saturated: false,
            chi_rad: T::zero(),
            ground_speed_m_s: T::zero(),
            gamma_c_rad: T::zero(),
            gamma_saturated: false,
            reference_point_i_m: Vector2::zeros(),
            cross_track_m: T::zero(),
            delta_r_m: T::zero(),
            l1_used_m: T::zero(),
            leg_index: 0,
            status,
        }
    }

    /// The demand in V-frame components, `^V a^d = (a_l^d, 0, 0)` (m/s^2), as fed to paper
    /// Eq. 19 through `C^{MV}` (Eq. 20).
    pub fn accel_v_m_s2(&self) -> Vector3<T> {
        Vector3::new(self.accel_lateral_m_s2, T::zero(), T::zero())
    }

    /// The demand in inertial components, `C^{IV} ^V a^d = a (cos chi, -sin chi, 0)` (m/s^2).
    pub fn accel_i_m_s2(&self) -> Vector3<T> {
        let (s, c) = self.chi_rad.fsin_cos();
        Vector3::new(
            self.accel_lateral_m_s2 * c,
            -self.accel_lateral_m_s2 * s,
            T::zero(),
        )
    }
}
