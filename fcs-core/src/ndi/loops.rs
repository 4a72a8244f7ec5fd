//! Steps 3-5, the inner loops: Euler-rate demands, the rate loop and the moment inversion.

use super::{NdiConfig, NdiFlags, NdiInputs, NdiOutput, wrap_pi};
use crate::FNorm;
use crate::Real;
use crate::kinematics::{
    Euler312, Euler312Rates, GIMBAL_LOCK_COS, dcm_from_euler_312, omega_from_euler_rates,
};
use crate::model::{Controls, Motion, RigidAircraft, control_jacobian, forces_and_moments};
use nalgebra::{Matrix3, Vector3};

/// Result of the moment inversion (step 5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MomentInversion<T: Real> {
    /// Controls: T as given, ΔT, δe, δa from the inversion (clamped).
    pub controls: Controls<T>,
    /// Required moment I Ω̇^d + İ Ω + Ω × I Ω (N m, MA).
    pub moment_required_ma_n_m: Vector3<T>,
    /// |M(controls) − required| (N m): round-off unless clamped or singular.
    pub residual_n_m: T,
    /// Flags raised by this step.
    pub flags: NdiFlags,
}

/// Step 3a, Eqs. 21-23: Euler-rate demands from the commanded and current attitude and the
/// track heading χ; the heading error χ + ψ is wrapped to (−π, π].
pub fn euler_rate_demands<T: Real>(
    cfg: &NdiConfig<T>,
    euler: &Euler312<T>,
    chi_rad: T,
    theta_c_rad: T,
    phi_c_rad: T,
) -> Euler312Rates<T> {
    let k = cfg.k_theta_rad_s;
    Euler312Rates {
        phi_dot_rad_s: k * (phi_c_rad - euler.phi_rad),
        theta_dot_rad_s: k * (theta_c_rad - euler.theta_rad),
        psi_dot_rad_s: -k * wrap_pi(chi_rad + euler.psi_rad),
    }
}

/// Step 4, Eq. 24: Ω̇^d = K_Ω (Ω_Mc − Ω_M) (MA, rad/s²).
pub fn omega_dot_demand<T: Real>(
    cfg: &NdiConfig<T>,
    omega_c_ma_rad_s: &Vector3<T>,
    omega_ma_rad_s: &Vector3<T>,
) -> Vector3<T> {
    (omega_c_ma_rad_s - omega_ma_rad_s) * cfg.k_omega_rad_s
}

/// The rate-error integral advanced by `dt_s` (≤ 0 or non-finite: unchanged), each component
/// bounded by [`NdiConfig::omega_integral_limit_rad`]; non-finite results fall back to
/// `integral_ma_rad`.
pub fn integrate_rate_error<T: Real>(
    cfg: &NdiConfig<T>,
    integral_ma_rad: &Vector3<T>,
    rate_error_ma_rad_s: &Vector3<T>,
    dt_s: T,
) -> Vector3<T> {
    if !(dt_s.is_finite_real() && dt_s > T::zero()) {
        return *integral_ma_rad;
    }
    let lim = cfg.omega_integral_limit_rad;
    let next = (integral_ma_rad + rate_error_ma_rad_s * dt_s).map(|x| x.max(-lim).min(lim));
    if next.iter().all(|x| x.is_finite_real()) {
        next
    } else {
        *integral_ma_rad
    }
}

/// Step 5, Eq. 15: solve M(T, ΔT, δe, δa) = I Ω̇^d + İ Ω + Ω × I Ω for (ΔT, δe, δa) at the
/// current `motion` with the common thrust `thrust_n`, by one exact 3×3 linear solve (the model
/// is affine in these controls). Singular matrix (relative determinant below 1e3 ε): `previous`
/// ΔT, δe, δa kept with `MOMENT_SINGULAR`. Results are clamped to the limits (`CONTROL_LIMITED`).
pub fn moment_inversion<T: Real, const NS: usize>(
    ac: &RigidAircraft<T, NS>,
    cfg: &NdiConfig<T>,
    motion: &Motion<T>,
    thrust_n: T,
    omega_dot_d_ma_rad_s2: &Vector3<T>,
    previous: &Controls<T>,
) -> MomentInversion<T> {
    let i = &ac.inertia_cg_ma_kg_m2;
    let w = &motion.omega_ma_rad_s;
    let required = i * omega_dot_d_ma_rad_s2 + ac.inertia_rate_ma_kg_m2_s * w + w.cross(&(i * w));
    let base = Controls {
        thrust_n,
        ..Controls::default()
    };
    let m0 = forces_and_moments(ac, motion, &base).moment_ma_n_m;
    let j = control_jacobian(ac, motion);
    let b: Matrix3<T> = j.moment_ma.fixed_view::<3, 3>(0, 1).into_owned();
    let mut flags = NdiFlags::default();
    let scale = b.column_iter().fold(T::one(), |a, c| a * c.fnorm());
    let det = b.determinant();
    let regular = scale > T::zero()
        && det.is_finite_real()
        && det.abs() > T::cast_f64(1.0e3) * T::default_epsilon() * scale;
    let solved = if regular {
        b.try_inverse().map(|inv| inv * (required - m0))
    } else {
        None
    };
    let mut controls = match solved {
        Some(u) if u.iter().all(|x| x.is_finite_real()) => Controls {
            thrust_n,
            delta_thrust_n: u.x,
            elevator_rad: u.y,
            aileron_rad: u.z,
        },
        _ => {
            flags.insert(NdiFlags::MOMENT_SINGULAR);
            Controls {
                thrust_n,
                ..*previous
            }
        }
    };
    let mut hit = false;
    let dl = cfg.delta_thrust_limit_n;
    let fl = cfg.flap_limit_rad;
    controls.delta_thrust_n = clamp_strict(controls.delta_thrust_n, dl, &mut hit);
    controls.elevator_rad = clamp_strict(controls.elevator_rad, fl, &mut hit);
    controls.aileron_rad = clamp_strict(controls.aileron_rad, fl, &mut hit);
    if hit {
        flags.insert(NdiFlags::CONTROL_LIMITED);
    }
    let achieved = m0
        + b * Vector3::new(
            controls.delta_thrust_n,
            controls.elevator_rad,
            controls.aileron_rad,
        );
    MomentInversion {
        controls,
        moment_required_ma_n_m: required,
        residual_n_m: (achieved - required).fnorm(),
        flags,
    }
}

/// Clamp to ±limit, setting `hit` only if the value was changed (or was NaN).
fn clamp_strict<T: Real>(x: T, limit: T, hit: &mut bool) -> T {
    if !x.is_finite_real() {
        *hit = true;
        return T::zero();
    }
    let c = x.max(-limit).min(limit);
    if c != x {
        *hit = true;
    }
    c
}

/// Steps 3-5 for a given commanded attitude and thrust (the "inner loops"): Euler-rate demands,
/// Ω_Mc (Eq. 18), Ω̇^d (Eq. 24, proportional only) and the moment inversion (Eq. 15).
pub fn attitude_loops<T: Real, const NS: usize>(
    ac: &RigidAircraft<T, NS>,
    cfg: &NdiConfig<T>,
    inputs: &NdiInputs<T>,
    theta_c_rad: T,
    phi_c_rad: T,
    thrust_n: T,
    previous: &Controls<T>,
) -> NdiOutput<T> {
    let none = RateIntegral {
        integral_ma_rad: Vector3::zeros(),
        dt_s: T::zero(),
    };
    attitude_loops_integrating(
        ac,
        cfg,
        inputs,
        (theta_c_rad, phi_c_rad, thrust_n),
        previous,
        &none,
    )
}

/// The rate-loop integral carried between steps and the time since the previous step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RateIntegral<T: Real> {
    /// ∫(Ω_Mc − Ω_M) dt so far, MA (rad).
    pub integral_ma_rad: Vector3<T>,
    /// Time since the previous step (s); 0 does not integrate.
    pub dt_s: T,
}

/// [`attitude_loops`] with the rate-loop integral of Eq. 24 (module docs, step 4): the integral
/// advances by (Ω_Mc − Ω_M) dt and enters Ω̇^d with K_I; while the moment inversion clamps a
/// control (or is singular) the integral is held at its previous value (anti-windup).
/// `commands` = (θ_c rad, φ_c rad, T N).
pub fn attitude_loops_integrating<T: Real, const NS: usize>(
    ac: &RigidAircraft<T, NS>,
    cfg: &NdiConfig<T>,
    inputs: &NdiInputs<T>,
    commands: (T, T, T),
    previous: &Controls<T>,
    integral: &RateIntegral<T>,
) -> NdiOutput<T> {
    let (theta_c_rad, phi_c_rad, thrust_n) = commands;
    let e = &inputs.euler;
    let rates = euler_rate_demands(cfg, e, inputs.chi_rad, theta_c_rad, phi_c_rad);
    let omega_c = omega_from_euler_rates(e, &rates);
    let rate_error = omega_c - inputs.omega_ma_rad_s;
    let next_integral =
        integrate_rate_error(cfg, &integral.integral_ma_rad, &rate_error, integral.dt_s);
    let omega_dot_d = omega_dot_demand(cfg, &omega_c, &inputs.omega_ma_rad_s)
        + next_integral * cfg.k_omega_integral_per_s2;
    let motion = Motion {
        velocity_ma_m_s: inputs.velocity_ma_m_s,
        omega_ma_rad_s: inputs.omega_ma_rad_s,
        c_ma_i: dcm_from_euler_312(e.psi_rad, e.theta_rad, e.phi_rad),
    };
    let mi = moment_inversion(ac, cfg, &motion, thrust_n, &omega_dot_d, previous);
    let mut flags = mi.flags;
    if e.theta_rad.fcos().abs() < T::cast_f64(GIMBAL_LOCK_COS) {
        flags.insert(NdiFlags::GIMBAL_LOCK);
    }
    let wound_up =
        flags.contains(NdiFlags::CONTROL_LIMITED) || flags.contains(NdiFlags::MOMENT_SINGULAR);
    NdiOutput {
        theta_c_rad,
        phi_c_rad,
        euler_rate_demand: rates,
        omega_c_ma_rad_s: omega_c,
        omega_dot_d_ma_rad_s2: omega_dot_d,
        omega_error_integral_ma_rad: if wound_up {
            integral.integral_ma_rad
        } else {
            next_integral
        },
        moment_required_ma_n_m: mi.moment_required_ma_n_m,
        controls: mi.controls,
        newton_iterations: 0,
        newton_residual_n: T::zero(),
        moment_residual_n_m: mi.residual_n_m,
        flags,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::seed::seed_aircraft;

    #[test]
    fn heading_error_is_wrapped_and_eq18_maps_pitch_rate_to_omega1() {
        let cfg = NdiConfig::<f64>::seed();
        let e = Euler312 {
            psi_rad: 3.1,
            theta_rad: 0.05,
            phi_rad: 0.0,
        };
        // χ + ψ = 6.2 rad is −0.0832 rad after wrapping: a small correction, not a 6.2-rad one.
        let r = euler_rate_demands(&cfg, &e, 3.1, 0.08, 0.01);
        let wrapped = 6.2 - 2.0 * core::f64::consts::PI;
        assert!((r.psi_dot_rad_s + 0.1 * wrapped).abs() < 1e-12);
        assert!((r.theta_dot_rad_s - 0.1 * 0.03).abs() < 1e-12);
        assert!((r.phi_dot_rad_s - 0.1 * 0.01).abs() < 1e-12);
        // With φ = 0, Eq. 18 gives Ω1 = θ̇, Ω2 = φ̇ + sin θ ψ̇, Ω3 = cos θ ψ̇.
        let w = omega_from_euler_rates(&e, &r);
        assert!((w.x - r.theta_dot_rad_s).abs() < 1e-15);
        assert!((w.y - (r.phi_dot_rad_s + 0.05f64.sin() * r.psi_dot_rad_s)).abs() < 1e-15);
        assert!((w.z - 0.05f64.cos() * r.psi_dot_rad_s).abs() < 1e-15);
        assert!((wrap_pi(-7.0) - (-7.0 + 2.0 * core::f64::consts::PI)).abs() < 1e-12);
        assert!(wrap_pi(1e12_f64).is_finite());
    }

    #[test]
    fn moment_inversion_is_exact_in_off_trim_states() {
        let ac = seed_aircraft::<f64, 24>(45.35, 0.003).unwrap();
        let cfg = NdiConfig::seed();
        for (k, (v, w)) in [
            (
                Vector3::new(0.4, 12.0, -0.9),
                Vector3::new(0.01, -0.002, 0.001),
            ),
            (
                Vector3::new(-0.5, 11.0, -0.3),
                Vector3::new(-0.03, 0.003, -0.002),
            ),
            (Vector3::new(0.0, 14.0, -1.5), Vector3::new(0.0, 0.0, 0.003)),
        ]
        .iter()
        .enumerate()
        {
            let motion = Motion {
                velocity_ma_m_s: *v,
                omega_ma_rad_s: *w,
                c_ma_i: dcm_from_euler_312(0.2 * k as f64, 0.04, -0.03),
            };
            let wd = Vector3::new(0.002, -0.004, 0.001) * (k as f64 + 1.0);
            let mi = moment_inversion(&ac, &cfg, &motion, 33.0, &wd, &Controls::default());
            assert!(mi.flags.is_empty(), "{:?} {:?}", mi.flags, mi.controls);
            // Re-evaluate Eq. 15 with the full model: the plant's Ω̇ equals the demand.
            let loads = forces_and_moments(&ac, &motion, &mi.controls);
            let (_, w_dot) = crate::model::accelerations(&ac, &motion, &loads).unwrap();
            assert!(
                (w_dot - wd).norm() < 1e-10 * wd.norm().max(1.0),
                "{w_dot} vs {wd}"
            );
            assert!(mi.residual_n_m < 1e-8);
        }
    }
}
