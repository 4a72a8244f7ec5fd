//! Rigid-body equations of motion of the frozen shape (Eqs. 14, 15 and 18): accelerations and
//! the 6-DOF state derivative.

use super::loads::forces_and_moments;
use super::types::{Controls, Loads, Motion, RigidAircraft};
use crate::Real;
use crate::kinematics::{
    Euler312, Euler312Rates, EulerStatus, dcm_from_euler_312, euler_rates_from_omega,
};
use nalgebra::Vector3;

/// Accelerations from Eqs. 14 and 15 of a rigid shape:
/// V̇ = F/m − Ω × V and Ω̇ = I⁻¹ (M − İ Ω − Ω × I Ω) (MA components, m/s², rad/s²).
/// Returns `None` if the mass is not positive or I_cg is not invertible.
pub fn accelerations<T: Real, const NS: usize>(
    ac: &RigidAircraft<T, NS>,
    motion: &Motion<T>,
    loads: &Loads<T>,
) -> Option<(Vector3<T>, Vector3<T>)> {
    if ac.mass_kg <= T::zero() || !ac.mass_kg.is_finite_real() {
        return None;
    }
    let inv = ac.inertia_cg_ma_kg_m2.try_inverse()?;
    let v = &motion.velocity_ma_m_s;
    let w = &motion.omega_ma_rad_s;
    let v_dot = loads.force_ma_n / ac.mass_kg - w.cross(v);
    let h = ac.inertia_cg_ma_kg_m2 * w;
    let w_dot = inv * (loads.moment_ma_n_m - ac.inertia_rate_ma_kg_m2_s * w - w.cross(&h));
    Some((v_dot, w_dot))
}

/// Full rigid 6-DOF state of the frozen shape (the "deformed" case of the paper, and the
/// plant of the controller tests).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RigidBodyState<T: Real> {
    /// cg position, inertial components (m); Z = altitude h.
    pub position_i_m: Vector3<T>,
    /// 3-1-2 Euler angles of the mean axes (C^{MI} = C2(φ) C1(θ) C3(ψ)).
    pub euler: Euler312<T>,
    /// V_cg, MA components (m/s).
    pub velocity_ma_m_s: Vector3<T>,
    /// Ω_M, MA components (rad/s).
    pub omega_ma_rad_s: Vector3<T>,
}

impl<T: Real> RigidBodyState<T> {
    /// The [`Motion`] (velocity, angular velocity, attitude matrix) of this state.
    pub fn motion(&self) -> Motion<T> {
        Motion {
            velocity_ma_m_s: self.velocity_ma_m_s,
            omega_ma_rad_s: self.omega_ma_rad_s,
            c_ma_i: dcm_from_euler_312(
                self.euler.psi_rad,
                self.euler.theta_rad,
                self.euler.phi_rad,
            ),
        }
    }

    /// Inertial velocity of the cg C^{IM} V_cg (m/s).
    pub fn velocity_i_m_s(&self) -> Vector3<T> {
        self.motion().c_ma_i.transpose() * self.velocity_ma_m_s
    }
}

/// Time derivative of a [`RigidBodyState`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RigidBodyRates<T: Real> {
    /// d(position_i)/dt = C^{IM} V_cg (m/s).
    pub position_dot_i_m_s: Vector3<T>,
    /// Euler-angle rates from the inverse of Eq. 18 (rad/s).
    pub euler_rates: Euler312Rates<T>,
    /// V̇_cg (m/s², MA components; derivative of the components).
    pub velocity_dot_ma_m_s2: Vector3<T>,
    /// Ω̇_M (rad/s², MA components).
    pub omega_dot_ma_rad_s2: Vector3<T>,
}

/// Outcome of [`rigid_body_rates`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RatesStatus {
    /// Everything regular.
    Ok,
    /// Pitch within the gimbal-lock band: Euler rates bounded but not meaningful.
    GimbalLock,
    /// Non-positive mass or singular inertia: accelerations set to zero.
    BadMassProperties,
}

/// Rigid 6-DOF state derivative of the frozen shape under `controls` (Eqs. 14, 15, 18).
pub fn rigid_body_rates<T: Real, const NS: usize>(
    ac: &RigidAircraft<T, NS>,
    state: &RigidBodyState<T>,
    controls: &Controls<T>,
) -> (RigidBodyRates<T>, RatesStatus) {
    let motion = state.motion();
    let loads = forces_and_moments(ac, &motion, controls);
    let (euler_rates, es) = euler_rates_from_omega(&state.euler, &state.omega_ma_rad_s);
    let mut status = match es {
        EulerStatus::Regular => RatesStatus::Ok,
        EulerStatus::GimbalLock => RatesStatus::GimbalLock,
    };
    let (v_dot, w_dot) = match accelerations(ac, &motion, &loads) {
        Some(a) => a,
        None => {
            status = RatesStatus::BadMassProperties;
            (Vector3::zeros(), Vector3::zeros())
        }
    };
    (
        RigidBodyRates {
            position_dot_i_m_s: motion.c_ma_i.transpose() * state.velocity_ma_m_s,
            euler_rates,
            velocity_dot_ma_m_s2: v_dot,
            omega_dot_ma_rad_s2: w_dot,
        },
        status,
    )
}
