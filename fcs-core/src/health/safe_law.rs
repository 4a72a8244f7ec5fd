//! The safe-mode wings-level law flown in Safe (and in HoldLast with nothing to hold).

use hal::messages::SensorFrame;

use super::{Channel, HealthConfigError, HealthReport};
use crate::Real;
use crate::allocation::{AllocationConfig, ControlDemand};

/// Gains of the safe-mode wings-level law (project choices).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafeModeConfig<T> {
    /// `K_φ` (rad of aileron per rad of roll), ≥ 0.
    pub roll_gain: T,
    /// `K_p` (rad of aileron per rad/s of roll rate), ≥ 0.
    pub roll_rate_gain_s: T,
    /// `|δa| ≤` this in safe mode (rad), ≥ 0.
    pub aileron_limit_rad: T,
}

impl<T: Real> SafeModeConfig<T> {
    /// `K_φ = 2`, `K_p = 0.5 s`, `|δa| ≤ 0.2 rad` (project choices). Strip theory for the seed
    /// wing (`docs/theory/controller.md, Part D`, "Safe-mode law") gives a roll inertia of
    /// 2.9e5 kg m², roll damping 3.7e6 N m s and aileron moment 3.0e5 N m/rad: the roll mode is
    /// first order (0.08 s) and this law levels the wing with a time constant ≈ 6.5 s, at most
    /// 0.015 rad/s of roll rate while the aileron is limited.
    pub fn seed() -> Self {
        Self {
            roll_gain: T::cast_f64(2.0),
            roll_rate_gain_s: T::cast_f64(0.5),
            aileron_limit_rad: T::cast_f64(0.2),
        }
    }

    /// Check the gains.
    pub fn validate(&self) -> Result<(), HealthConfigError> {
        let ok = [
            self.roll_gain,
            self.roll_rate_gain_s,
            self.aileron_limit_rad,
        ]
        .iter()
        .all(|x| x.is_finite_real() && *x >= T::zero());
        if ok {
            Ok(())
        } else {
            Err(HealthConfigError::SafeMode)
        }
    }
}

/// Which feedback the safe-mode law used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct SafeLawStatus {
    /// The roll-angle term was used (attitude healthy).
    pub used_roll_angle: bool,
    /// The roll-rate term was used (IMU rate healthy).
    pub used_roll_rate: bool,
    /// `|δa|` was limited.
    pub aileron_limited: bool,
}

/// Roll angle φ (3-1-2, about body axis 2, right wing down positive) from the attitude
/// quaternion `q_ir` (R → I): with the third row of C^{IR} (inertial Z in R components)
/// `z_r = (2(xz − wy), 2(yz + wx), 1 − 2(x² + y²))`, φ = atan2(−z_r1, z_r3). Returns `None` for a
/// non-finite or zero quaternion; finite for every finite input (atan2(0, 0) = 0 at ±90° pitch).
pub fn roll_angle_from_quaternion<T: Real>(q_ir: &[f32; 4]) -> Option<T> {
    let [w, x, y, z] = q_ir.map(T::cast_f32);
    let n2 = w * w + x * x + y * y + z * z;
    if !n2.is_finite_real() || n2 <= T::cast_f64(1.0e-12) {
        return None;
    }
    let two = T::cast_f64(2.0);
    // Normalise implicitly: both arguments scale with |q|².
    let z1 = two * (x * z - w * y);
    let z3 = n2 - two * (x * x + y * y);
    let phi = (-z1).fatan2(z3);
    if phi.is_finite_real() {
        Some(phi)
    } else {
        None
    }
}

/// The safe-mode demand: wings level with `δa = sat(K_φ φ + K_p p)` (p = roll rate, the IMU rate
/// about body axis 2); each term only if its channel (attitude, IMU rate) is healthy in
/// `report`, `δa = 0` if neither is; trim elevator, trim thrust per engine, no differential
/// thrust. `δa > 0` lowers the right flap and rolls left, so a right-wing-down roll (φ > 0) is
/// levelled. Finite for every input.
pub fn safe_mode_demand<T: Real>(
    safe: &SafeModeConfig<T>,
    allocation: &AllocationConfig<T>,
    frame: &SensorFrame,
    report: &HealthReport,
) -> (ControlDemand<T>, SafeLawStatus) {
    let mut status = SafeLawStatus::default();
    let mut da = T::zero();
    if report.channel_healthy(Channel::Attitude)
        && let Some(phi) = roll_angle_from_quaternion::<T>(&frame.imu.attitude_q_ir)
    {
        da += safe.roll_gain * phi;
        status.used_roll_angle = true;
    }
    let [_, p, _] = frame.imu.angular_rate_r_rad_s;
    let p = T::cast_f32(p);
    if report.channel_healthy(Channel::ImuRate) && p.is_finite_real() {
        da += safe.roll_rate_gain_s * p;
        status.used_roll_rate = true;
    }
    let lim = safe.aileron_limit_rad;
    if !da.is_finite_real() {
        da = T::zero();
        status.aileron_limited = true;
    } else if da > lim {
        da = lim;
        status.aileron_limited = true;
    } else if da < -lim {
        da = -lim;
        status.aileron_limited = true;
    }
    (
        ControlDemand {
            thrust_common_n: allocation.trim_thrust_n,
            delta_thrust_n: T::zero(),
            elevator_rad: allocation.trim_elevator_rad,
            aileron_rad: da,
        },
        status,
    )
}
