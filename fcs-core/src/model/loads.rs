//! Quasi-steady strip aerodynamics, thrust and gravity: the resultant loads about the cg and
//! their exact derivatives with respect to the controls and the cg velocity.

use super::types::{Controls, FlapSection, Loads, Motion, RigidAircraft, Strip, engine_lever};
use crate::Real;
use nalgebra::{Matrix3, Matrix3x4, Vector3};

/// Loads of one strip in its own frame B, and their derivative with respect to its flap angle.
struct StripLoads<T: Real> {
    force_b: Vector3<T>,
    moment_b: Vector3<T>,
    dforce_b_ddelta: Vector3<T>,
    dmoment_b_ddelta: Vector3<T>,
}

/// Quasi-steady strip loads (N, N m, B components) for strip velocity `v_b` (m/s, B components)
/// and flap deflection `delta` (rad). Zero section speed gives zero loads (α = atan2(0, 0) = 0).
fn strip_loads<T: Real>(strip: &Strip<T>, v_b: &Vector3<T>, delta: T, rho: T) -> StripLoads<T> {
    let a = &strip.aero;
    let (v2, v3) = (v_b.y, v_b.z);
    let u2 = v2 * v2 + v3 * v3;
    let u = u2.fsqrt();
    let alpha = (-v3).fatan2(v2);
    let half = T::cast_f64(0.5);
    // k = ½ ρ c ds u: lift = k CL (0, −v3, v2), drag = k CD (0, −v2, −v3) (both |·| = q c ds C).
    let k = half * rho * strip.chord_m * strip.span_m * u;
    let cl = a.cl0 + a.cl_alpha_per_rad * alpha + a.cl_delta_per_rad * delta;
    let lift_dir = Vector3::new(T::zero(), -v3, v2);
    let drag_dir = Vector3::new(T::zero(), -v2, -v3);
    let force_b = lift_dir * (k * cl) + drag_dir * (k * a.cd0);
    let dforce_b_ddelta = lift_dir * (k * a.cl_delta_per_rad);
    // Moment about the reference axis: section moment plus the a.c. offset (0, x_ac, 0) × f.
    let qc2ds = half * rho * u2 * strip.chord_m * strip.chord_m * strip.span_m;
    let x_ac = (strip.reference_axis_chord_fraction - T::cast_f64(0.25)) * strip.chord_m;
    let m1 = qc2ds * (a.cm0 + a.cm_delta_per_rad * delta) + x_ac * force_b.z;
    let dm1 = qc2ds * a.cm_delta_per_rad + x_ac * dforce_b_ddelta.z;
    StripLoads {
        force_b,
        moment_b: Vector3::new(m1, T::zero(), T::zero()),
        dforce_b_ddelta,
        dmoment_b_ddelta: Vector3::new(dm1, T::zero(), T::zero()),
    }
}

/// Flap deflection of a section for controls `c`.
fn section_deflection<T: Real>(flap: FlapSection, c: &Controls<T>) -> T {
    match flap {
        FlapSection::Left => c.flap_left_rad(),
        FlapSection::Right => c.flap_right_rad(),
    }
}

/// Resultant force and moment about the cg (MA components) on the frozen shape `ac` moving with
/// `motion` under `controls`: quasi-steady strip aerodynamics + five thrusts + gravity (module
/// docs give the formulas). Finite for every finite input.
pub fn forces_and_moments<T: Real, const NS: usize>(
    ac: &RigidAircraft<T, NS>,
    motion: &Motion<T>,
    controls: &Controls<T>,
) -> Loads<T> {
    let mut aero_f = Vector3::zeros();
    let mut aero_m = Vector3::zeros();
    for strip in ac.active_strips() {
        let v_ma = motion.velocity_ma_m_s + motion.omega_ma_rad_s.cross(&strip.position_ma_m);
        let v_b = strip.c_b_ma * v_ma;
        let delta = section_deflection(strip.flap, controls);
        let sl = strip_loads(strip, &v_b, delta, ac.air_density_kg_m3);
        let c_ma_b = strip.c_b_ma.transpose();
        let f = c_ma_b * sl.force_b;
        aero_f += f;
        aero_m += strip.position_ma_m.cross(&f) + c_ma_b * sl.moment_b;
    }
    let mut thrust_f = Vector3::zeros();
    let mut thrust_m = Vector3::zeros();
    for (engine, t) in ac.engines.iter().zip(controls.engine_thrusts_n().iter()) {
        let f = engine.thrust_axis_ma * *t;
        thrust_f += f;
        thrust_m += engine.position_ma_m.cross(&f);
    }
    let gravity = motion.c_ma_i * Vector3::new(T::zero(), T::zero(), -ac.gravity_m_s2 * ac.mass_kg);
    Loads {
        force_ma_n: aero_f + thrust_f + gravity,
        moment_ma_n_m: aero_m + thrust_m,
        aero_force_ma_n: aero_f,
        aero_moment_ma_n_m: aero_m,
        thrust_force_ma_n: thrust_f,
        thrust_moment_ma_n_m: thrust_m,
        gravity_force_ma_n: gravity,
    }
}

/// Exact derivative of the loads with respect to the controls, columns in the order
/// (T, ΔT, δe, δa); the loads are affine in them:
/// `loads(u) = loads(0) + J u` for the same motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlJacobian<T: Real> {
    /// ∂F/∂(T, ΔT, δe, δa), MA components (N per N, N per rad).
    pub force_ma: Matrix3x4<T>,
    /// ∂M/∂(T, ΔT, δe, δa) about the cg, MA components (N m per N, N m per rad).
    pub moment_ma: Matrix3x4<T>,
}

/// ∂f_b/∂v_b of the strip force (B components, N per m/s); only the 2-3 block is non-zero
/// (the spanwise velocity is ignored). Zero at zero section speed, where α is undefined.
fn strip_force_velocity_jacobian<T: Real>(
    strip: &Strip<T>,
    v_b: &Vector3<T>,
    delta: T,
    rho: T,
) -> Matrix3<T> {
    let a = &strip.aero;
    let (v2, v3) = (v_b.y, v_b.z);
    let u2 = v2 * v2 + v3 * v3;
    let z = T::zero();
    let moving = u2 > z;
    if !moving {
        return Matrix3::zeros();
    }
    let u = u2.fsqrt();
    let k = T::cast_f64(0.5) * rho * strip.chord_m * strip.span_m;
    let cl = a.cl0 + a.cl_alpha_per_rad * (-v3).fatan2(v2) + a.cl_delta_per_rad * delta;
    let (cla, cd) = (a.cl_alpha_per_rad, a.cd0);
    // f2 = k u (−CL v3 − CD v2), f3 = k u (CL v2 − CD v3); ∂u/∂v = v/u, ∂α/∂v2 = v3/u²,
    // ∂α/∂v3 = −v2/u².
    let g2 = cl * v3 + cd * v2;
    let g3 = cl * v2 - cd * v3;
    let d22 = k * (-(v2 / u) * g2 - cla * v3 * v3 / u - cd * u);
    let d23 = k * (-(v3 / u) * g2 + cla * v2 * v3 / u - cl * u);
    let d32 = k * ((v2 / u) * g3 + cla * v2 * v3 / u + cl * u);
    let d33 = k * ((v3 / u) * g3 - cla * v2 * v2 / u - cd * u);
    Matrix3::new(z, z, z, z, d22, d23, z, d32, d33)
}

/// ∂F/∂V_cg (MA components, N per m/s): derivative of the total aerodynamic force with respect
/// to the cg velocity at fixed Ω_M and controls (thrust and gravity do not depend on V_cg).
/// Analytic, from the strip formulas of [`forces_and_moments`].
pub fn force_velocity_jacobian<T: Real, const NS: usize>(
    ac: &RigidAircraft<T, NS>,
    motion: &Motion<T>,
    controls: &Controls<T>,
) -> Matrix3<T> {
    let mut j = Matrix3::zeros();
    for strip in ac.active_strips() {
        let v_ma = motion.velocity_ma_m_s + motion.omega_ma_rad_s.cross(&strip.position_ma_m);
        let v_b = strip.c_b_ma * v_ma;
        let delta = section_deflection(strip.flap, controls);
        let jb = strip_force_velocity_jacobian(strip, &v_b, delta, ac.air_density_kg_m3);
        j += strip.c_b_ma.transpose() * jb * strip.c_b_ma;
    }
    j
}

/// Analytic control Jacobian for the given motion (see [`ControlJacobian`]).
pub fn control_jacobian<T: Real, const NS: usize>(
    ac: &RigidAircraft<T, NS>,
    motion: &Motion<T>,
) -> ControlJacobian<T> {
    let mut f_t = Vector3::zeros();
    let mut m_t = Vector3::zeros();
    let mut f_dt = Vector3::zeros();
    let mut m_dt = Vector3::zeros();
    for (k, engine) in ac.engines.iter().enumerate() {
        let lever = engine_lever::<T>(k);
        let m = engine.position_ma_m.cross(&engine.thrust_axis_ma);
        f_t += engine.thrust_axis_ma;
        m_t += m;
        f_dt += engine.thrust_axis_ma * lever;
        m_dt += m * lever;
    }
    let mut f_de = Vector3::zeros();
    let mut m_de = Vector3::zeros();
    let mut f_da = Vector3::zeros();
    let mut m_da = Vector3::zeros();
    for strip in ac.active_strips() {
        let v_ma = motion.velocity_ma_m_s + motion.omega_ma_rad_s.cross(&strip.position_ma_m);
        let v_b = strip.c_b_ma * v_ma;
        let sl = strip_loads(strip, &v_b, T::zero(), ac.air_density_kg_m3);
        let c_ma_b = strip.c_b_ma.transpose();
        let df = c_ma_b * sl.dforce_b_ddelta;
        let dm = strip.position_ma_m.cross(&df) + c_ma_b * sl.dmoment_b_ddelta;
        // dδ/dδe = 1 on both halves; dδ/dδa = −1 left, +1 right.
        f_de += df;
        m_de += dm;
        match strip.flap {
            FlapSection::Left => {
                f_da -= df;
                m_da -= dm;
            }
            FlapSection::Right => {
                f_da += df;
                m_da += dm;
            }
        }
    }
    ControlJacobian {
        force_ma: Matrix3x4::from_columns(&[f_t, f_dt, f_de, f_da]),
        moment_ma: Matrix3x4::from_columns(&[m_t, m_dt, m_de, m_da]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::dcm_from_euler_312;
    use crate::model::AeroCoefficients;
    use crate::model::seed::seed_aircraft;

    fn motion(v: Vector3<f64>, w: Vector3<f64>) -> Motion<f64> {
        Motion {
            velocity_ma_m_s: v,
            omega_ma_rad_s: w,
            c_ma_i: dcm_from_euler_312(0.1, 0.05, -0.2),
        }
    }

    #[test]
    fn control_jacobian_is_exact_affine_map() {
        let ac = seed_aircraft::<f64, 24>(45.35, -0.004).unwrap();
        let m = motion(
            Vector3::new(0.3, 12.0, -0.7),
            Vector3::new(0.02, -0.01, 0.03),
        );
        let j = control_jacobian(&ac, &m);
        let u = Controls {
            thrust_n: 31.0,
            delta_thrust_n: -4.0,
            elevator_rad: 0.09,
            aileron_rad: -0.02,
        };
        let l0 = forces_and_moments(&ac, &m, &Controls::default());
        let l = forces_and_moments(&ac, &m, &u);
        let uv =
            nalgebra::Vector4::new(u.thrust_n, u.delta_thrust_n, u.elevator_rad, u.aileron_rad);
        let ef = (l.force_ma_n - l0.force_ma_n - j.force_ma * uv).norm();
        let em = (l.moment_ma_n_m - l0.moment_ma_n_m - j.moment_ma * uv).norm();
        assert!(
            ef < 1e-9 * l.aero_force_ma_n.norm(),
            "force affine error {ef}"
        );
        assert!(
            em < 1e-9 * l.aero_force_ma_n.norm(),
            "moment affine error {em}"
        );
    }

    #[test]
    fn flat_strip_loads_match_hand_formulas() {
        // One flat strip, α = 0.1 rad, δ = 0.05: lift/drag/moment by hand.
        let s = Strip {
            position_ma_m: Vector3::zeros(),
            c_b_ma: Matrix3::identity(),
            span_m: 2.0,
            chord_m: 2.4384,
            reference_axis_chord_fraction: 0.25,
            aero: AeroCoefficients::seed(),
            flap: FlapSection::Right,
        };
        let (u, a, d) = (12.0_f64, 0.1_f64, 0.05);
        let v = Vector3::new(0.0, u * a.cos(), -u * a.sin());
        let l = strip_loads(&s, &v, d, 1.225);
        let q = 0.5 * 1.225 * u * u;
        let lift = q * 2.4384 * 2.0 * (2.0 * core::f64::consts::PI * a + d);
        let drag = q * 2.4384 * 2.0 * 0.01;
        // lift ⟂ wind (tilted forward by α), drag along wind (aft, upward by α).
        let fy = lift * a.sin() - drag * a.cos();
        let fz = lift * a.cos() + drag * a.sin();
        assert!((l.force_b.y - fy).abs() < 1e-10 && (l.force_b.z - fz).abs() < 1e-10);
        let m = q * 2.4384 * 2.4384 * 2.0 * (0.025 - 0.25 * d);
        assert!((l.moment_b.x - m).abs() < 1e-10);
        // Reference axis 10 % chord behind the a.c.: lift adds a nose-up moment 0.1 c F3.
        let s2 = Strip {
            reference_axis_chord_fraction: 0.35,
            ..s
        };
        let l2 = strip_loads(&s2, &v, d, 1.225);
        assert!((l2.moment_b.x - m - 0.1 * 2.4384 * fz).abs() < 1e-9);
    }

    #[test]
    fn force_velocity_jacobian_matches_central_differences() {
        let ac = seed_aircraft::<f64, 24>(45.35, 0.004).unwrap();
        let m = motion(
            Vector3::new(0.5, 12.0, -0.8),
            Vector3::new(0.01, -0.003, 0.002),
        );
        let u = Controls {
            thrust_n: 30.0,
            delta_thrust_n: 1.0,
            elevator_rad: 0.1,
            aileron_rad: 0.02,
        };
        let j = force_velocity_jacobian(&ac, &m, &u);
        let h = 1e-5;
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = h;
            let mp = Motion {
                velocity_ma_m_s: m.velocity_ma_m_s + e,
                ..m
            };
            let mm = Motion {
                velocity_ma_m_s: m.velocity_ma_m_s - e,
                ..m
            };
            let fd = (forces_and_moments(&ac, &mp, &u).force_ma_n
                - forces_and_moments(&ac, &mm, &u).force_ma_n)
                / (2.0 * h);
            let col = j.column(k).into_owned();
            assert!(
                (fd - col).norm() < 1e-6 * j.norm(),
                "column {k}: {fd} vs {col}"
            );
        }
    }

    #[test]
    fn positive_aileron_rolls_left_positive_dt_yaws_left() {
        let ac = seed_aircraft::<f64, 24>(45.35, 0.0).unwrap();
        let m = Motion {
            velocity_ma_m_s: Vector3::new(0.0, 12.19, -0.6),
            omega_ma_rad_s: Vector3::zeros(),
            c_ma_i: Matrix3::identity(),
        };
        let j = control_jacobian(&ac, &m);
        // Roll right-wing-down is +φ about axis 2; right wing up (δa > 0) gives M2 < 0.
        assert!(j.moment_ma.m24 < 0.0);
        // ΔT > 0 pushes the right wing forward: yaw left, +M3.
        assert!(j.moment_ma.m32 > 0.0);
        // Elevator TE down: nose-down moment, M1 < 0.
        assert!(j.moment_ma.m13 < 0.0);
    }
}
