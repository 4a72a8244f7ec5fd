//! Step 2: the force inversion for the common thrust and the commanded attitude.

use super::newton::{Newton3Settings, solve3};
use super::{NdiConfig, NdiFlags, NdiInputs, NdiMemory};
use crate::FNorm;
use crate::Real;
use crate::kinematics::{c1, c2, c3, dcm_from_euler_312};
use crate::model::{Controls, Motion, RigidAircraft, force_velocity_jacobian, forces_and_moments};
use nalgebra::{Matrix3, Vector3};

/// Result of the force inversion (step 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceInversion<T: Real> {
    /// Commanded common thrust T (N).
    pub thrust_n: T,
    /// Commanded pitch θ_c (rad).
    pub theta_c_rad: T,
    /// Commanded roll φ_c (rad).
    pub phi_c_rad: T,
    /// Newton updates performed.
    pub iterations: u8,
    /// |force residual| (N) at the Newton's last iterate.
    pub residual_n: T,
    /// Newton converged (otherwise the values above are the previous ones).
    pub converged: bool,
    /// Flags raised by this step.
    pub flags: NdiFlags,
}

fn clamp_flag<T: Real>(x: T, lo: T, hi: T, hit: &mut bool) -> T {
    let c = x.max(lo).min(hi);
    if c != x || c == lo || c == hi {
        *hit = true;
    }
    c
}

/// d C1(a)/da = [[0,0,0],[0,−s,c],[0,−c,−s]].
fn c1_derivative<T: Real>(a: T) -> Matrix3<T> {
    let (s, c) = a.fsin_cos();
    let z = T::zero();
    Matrix3::new(z, z, z, z, -s, c, z, -c, -s)
}

/// d C2(a)/da = [[−s,0,−c],[0,0,0],[c,0,−s]].
fn c2_derivative<T: Real>(a: T) -> Matrix3<T> {
    let (s, c) = a.fsin_cos();
    let z = T::zero();
    Matrix3::new(-s, z, -c, z, z, z, c, z, -s)
}

/// Wrap an angle to (−π, π] (finite for finite input).
pub fn wrap_pi<T: Real>(a: T) -> T {
    let (s, c) = a.fsin_cos();
    s.fatan2(c)
}

/// The Newton tolerance (N) for aircraft weight `weight_n`.
fn force_tolerance<T: Real>(cfg: &NdiConfig<T>, weight_n: T) -> T {
    let floor = T::cast_f64(50.0) * T::default_epsilon();
    cfg.newton_relative_tolerance.max(floor) * weight_n.abs()
}

/// The force-inversion problem of step 2: residual R(T, θ, φ) (N, MA) and its analytic
/// Jacobian ∂R/∂(T, θ, φ).
#[allow(clippy::type_complexity)]
fn force_problem<'a, T: Real, const NS: usize>(
    ac: &'a RigidAircraft<T, NS>,
    cfg: &NdiConfig<T>,
    inputs: &'a NdiInputs<T>,
    memory: &'a NdiMemory<T>,
) -> (
    impl Fn(&Vector3<T>) -> Vector3<T> + 'a,
    impl Fn(&Vector3<T>) -> Matrix3<T> + 'a,
) {
    let vc = cfg.velocity_command_m_s;
    let (sg, cg) = inputs.gamma_c_rad.fsin_cos();
    let v_v = Vector3::new(T::zero(), vc * cg, vc * sg);
    let a_v = Vector3::new(inputs.accel_lateral_m_s2, T::zero(), T::zero());
    let psi = inputs.euler.psi_rad;
    let psi_v = wrap_pi(psi + inputs.chi_rad);
    let mass = ac.mass_kg;
    let gravity_i = Vector3::new(T::zero(), T::zero(), -ac.gravity_m_s2 * mass);
    let motion_at = move |x: &Vector3<T>| {
        let c_mv = dcm_from_euler_312(psi_v, x.y, x.z);
        let motion = Motion {
            velocity_ma_m_s: c_mv * v_v,
            omega_ma_rad_s: inputs.omega_ma_rad_s,
            c_ma_i: dcm_from_euler_312(psi, x.y, x.z),
        };
        let u = Controls {
            thrust_n: x.x,
            ..memory.controls
        };
        (c_mv, motion, u)
    };
    let residual = move |x: &Vector3<T>| {
        let (c_mv, motion, u) = motion_at(x);
        forces_and_moments(ac, &motion, &u).force_ma_n - c_mv * a_v * mass
    };
    // Analytic Jacobian: ∂R/∂T = Σ thrust axes (F is affine in T); for q = θ, φ
    // ∂R/∂q = (∂F/∂V) (∂C^{MV}/∂q) ^V V_c + (∂C^{MI}/∂q) m g_I − m (∂C^{MV}/∂q) ^V a^d.
    let thrust_axis_sum = ac
        .engines
        .iter()
        .fold(Vector3::zeros(), |a, e| a + e.thrust_axis_ma);
    let jacobian = move |x: &Vector3<T>| {
        let (_, motion, u) = motion_at(x);
        let jv = force_velocity_jacobian(ac, &motion, &u);
        let (c2p, c1t) = (c2(x.z), c1(x.y));
        let (c2d, c1d) = (c2_derivative(x.z), c1_derivative(x.y));
        let (c3v, c3i) = (c3(psi_v), c3(psi));
        let d_theta_v = c2p * c1d * c3v;
        let d_phi_v = c2d * c1t * c3v;
        let d_theta_i = c2p * c1d * c3i;
        let d_phi_i = c2d * c1t * c3i;
        let col =
            |dv: &Matrix3<T>, di: &Matrix3<T>| jv * (dv * v_v) + di * gravity_i - dv * a_v * mass;
        Matrix3::from_columns(&[
            thrust_axis_sum,
            col(&d_theta_v, &d_theta_i),
            col(&d_phi_v, &d_phi_i),
        ])
    };
    (residual, jacobian)
}

/// Step 2: invert the force equation (Eq. 14 with Eqs. 19-20) for (T, θ_c, φ_c); see module
/// docs. Starts from the previous solution in `memory`; on failure returns it unchanged with
/// `NEWTON_NOT_CONVERGED` (and `NEWTON_SINGULAR` if the Jacobian was singular).
pub fn force_inversion<T: Real, const NS: usize>(
    ac: &RigidAircraft<T, NS>,
    cfg: &NdiConfig<T>,
    inputs: &NdiInputs<T>,
    memory: &NdiMemory<T>,
) -> ForceInversion<T> {
    let (residual, jacobian) = force_problem(ac, cfg, inputs, memory);
    let weight = ac.weight_n();
    let inv_w = if weight > T::zero() {
        T::one() / weight
    } else {
        T::one()
    };
    let settings = Newton3Settings {
        max_iterations: cfg.max_newton_iterations,
        tolerance: force_tolerance(cfg, weight) * inv_w,
        lower: Vector3::new(cfg.thrust_min_n, -cfg.theta_limit_rad, -cfg.phi_limit_rad),
        upper: Vector3::new(cfg.thrust_max_n, cfg.theta_limit_rad, cfg.phi_limit_rad),
        weights: Vector3::repeat(inv_w),
    };
    let x0 = Vector3::new(
        memory.controls.thrust_n,
        memory.theta_c_rad,
        memory.phi_c_rad,
    );
    let o = solve3(&residual, &jacobian, &x0, &settings);
    let mut flags = NdiFlags::default();
    let residual_n = o.residual.fnorm();
    let (t, th, ph) = if o.converged {
        (o.x.x, o.x.y, o.x.z)
    } else {
        flags.insert(NdiFlags::NEWTON_NOT_CONVERGED);
        if o.singular {
            flags.insert(NdiFlags::NEWTON_SINGULAR);
        }
        (
            memory.controls.thrust_n,
            memory.theta_c_rad,
            memory.phi_c_rad,
        )
    };
    // Keep the returned values inside the limits whatever the memory held.
    let mut att = false;
    let mut thr = false;
    let th = clamp_flag(th, -cfg.theta_limit_rad, cfg.theta_limit_rad, &mut att);
    let ph = clamp_flag(ph, -cfg.phi_limit_rad, cfg.phi_limit_rad, &mut att);
    let t = clamp_flag(t, cfg.thrust_min_n, cfg.thrust_max_n, &mut thr);
    if att {
        flags.insert(NdiFlags::ATTITUDE_LIMITED);
    }
    if thr {
        flags.insert(NdiFlags::THRUST_LIMITED);
    }
    ForceInversion {
        thrust_n: t,
        theta_c_rad: th,
        phi_c_rad: ph,
        iterations: o.iterations,
        residual_n,
        converged: o.converged,
        flags,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::Euler312;
    use crate::model::seed::seed_aircraft;
    use crate::ndi::newton::fd_jacobian;

    #[test]
    fn analytic_force_jacobian_matches_central_differences() {
        let ac = seed_aircraft::<f64, 24>(45.35, 0.004).unwrap();
        let cfg = NdiConfig::seed();
        let inputs = NdiInputs {
            accel_lateral_m_s2: 0.3,
            gamma_c_rad: 0.02,
            chi_rad: 0.7,
            euler: Euler312 {
                psi_rad: -0.65,
                theta_rad: 0.04,
                phi_rad: 0.03,
            },
            velocity_ma_m_s: Vector3::new(0.1, 12.0, -0.5),
            omega_ma_rad_s: Vector3::new(0.002, -0.001, 0.003),
        };
        let memory = NdiMemory {
            controls: Controls {
                thrust_n: 30.0,
                delta_thrust_n: 1.5,
                elevator_rad: 0.1,
                aileron_rad: -0.01,
            },
            theta_c_rad: 0.05,
            phi_c_rad: 0.02,
        };
        let (r, j) = force_problem(&ac, &cfg, &inputs, &memory);
        for x in [
            Vector3::new(33.0, 0.05, 0.02),
            Vector3::new(20.0, -0.1, 0.3),
        ] {
            let ja = j(&x);
            let jf = fd_jacobian(&r, &x, &Vector3::new(1e-3, 1e-6, 1e-6));
            assert!((ja - jf).norm() < 1e-6 * ja.norm(), "{ja} vs {jf}");
        }
    }
}
