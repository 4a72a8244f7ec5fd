//! Multistep nonlinear dynamic inversion (paper §III.C.2, Fig. 4, Eqs. 14, 15, 18-24) and trim
//! of the onboard model.
//!
//! One control step, on the frozen-shape rigid model of [`crate::model`]:
//! 1. **Guidance demand** in V axes: ^V a^d = (a_l^d, 0, 0) (a_l^d > 0 to the right of the track)
//!    and the commanded flight-path angle γ_c (from [`crate::guidance`]).
//! 2. **Force inversion** (Eq. 14 with Eq. 19): find (T, θ_c, φ_c) with
//!    F(T, θ, φ) = m C^{MV}(θ, φ, ψ + χ) ^V a^d, where the cg velocity is held at the commanded
//!    value ^M V_cg = C^{MV} (0, V_c cos γ_c, V_c sin γ_c), C^{MV} = C2(φ) C1(θ) C3(ψ + χ)
//!    (Eq. 20), gravity uses C^{MI} = C2(φ) C1(θ) C3(ψ), Ω_M is the current value and ΔT, δe, δa
//!    are held at their previous values (m(V̇ + Ω × V) = F makes the Ω × P term of Eq. 14
//!    cancel against Eq. 19's Ω × V). Bounded Newton–Raphson (analytic Jacobian, box
//!    limits, line search, at most `max_newton_iterations`); if it does not converge the previous
//!    (T, θ_c, φ_c) are kept and [`NdiFlags::NEWTON_NOT_CONVERGED`] is raised.
//! 3. **Euler-rate demands** (Eqs. 21-23): φ̇ = K_θ(φ_c − φ), θ̇ = K_θ(θ_c − θ),
//!    ψ̇ = −K_θ wrap(χ + ψ) (wrapped to (−π, π] so that a growing heading never winds up), turned
//!    into Ω_Mc by Eq. 18 at the current attitude.
//! 4. **Rate loop** (Eq. 24): Ω̇^d = K_Ω (Ω_Mc − Ω_M) + K_I ∫(Ω_Mc − Ω_M) dt. The integral term is
//!    this project's addition (K_I = 0 is the paper's law, [`NdiConfig::k_omega_integral_per_s2`]):
//!    with proportional loops only, any steady moment error of the onboard model (the flexible
//!    plant is not the model) leaves a steady rate error, hence a steady attitude error that the
//!    guidance then pays for as a steady cross-track offset. The integral is bounded and frozen
//!    while a control is clamped (anti-windup); see `docs/theory/controller.md`.
//! 5. **Moment inversion** (Eq. 15): I Ω̇^d + İ Ω + Ω × (I Ω) = M(T_c, ΔT, δe, δa) at the current
//!    motion. The model's moment is exactly affine in (ΔT, δe, δa) ([`crate::model::control_jacobian`]),
//!    so one 3×3 linear solve inverts it exactly; a numerically singular matrix keeps the previous
//!    values and raises [`NdiFlags::MOMENT_SINGULAR`].
//!
//! Every output is clamped to the documented limits of [`NdiConfig`], with a flag when a clamp
//! acted; finite input never produces NaN (non-finite input holds the previous commands and
//! raises [`NdiFlags::INVALID_INPUT`]). See `docs/theory/controller.md, Part C`.

mod newton;

use crate::FNorm;
use crate::Real;
use crate::kinematics::{
    Euler312, Euler312Rates, GIMBAL_LOCK_COS, c1, c2, c3, dcm_from_euler_312,
    omega_from_euler_rates,
};
use crate::model::{
    Controls, Motion, RigidAircraft, control_jacobian, force_velocity_jacobian, forces_and_moments,
};
use nalgebra::{Matrix3, Vector3};
use newton::{Newton3Settings, fd_jacobian, solve3};

/// Gains, command and limits of the inversion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NdiConfig<T: Real> {
    /// Rate-loop gain K_Ω (1/s), Eq. 24. Seed: 1.
    pub k_omega_rad_s: T,
    /// Attitude-loop gain K_θ (1/s), Eqs. 21-23. Seed: 0.1.
    pub k_theta_rad_s: T,
    /// Integral gain K_I of the rate loop (1/s²), ≥ 0 (0: the paper's Eq. 24). Seed: 0.1
    /// (closed rate loop s² + K_Ω s + K_I: poles −0.89 and −0.11 1/s, the slow one nearly
    /// cancelled by the zero at −K_I/K_Ω = −0.1).
    pub k_omega_integral_per_s2: T,
    /// Bound of each component of the integrated rate error (rad). Seed: 0.5 (K_I × 0.5 =
    /// 0.05 rad/s² of authority, ≈ 15 N m in pitch on the seed wing).
    pub omega_integral_limit_rad: T,
    /// Commanded airspeed V_c (m/s). Seed: 12.19.
    pub velocity_command_m_s: T,
    /// Newton iteration cap of the force inversion (≤ 64). Default 8.
    pub max_newton_iterations: usize,
    /// Newton convergence: |force residual| ≤ tol × m g with tol = max(this, 50 ε). Default 1e-8.
    pub newton_relative_tolerance: T,
    /// |θ_c| limit (rad); also the Newton box. Default 0.5 (28.6°).
    pub theta_limit_rad: T,
    /// |φ_c| limit (rad); also the Newton box. Default 0.7 (40°).
    pub phi_limit_rad: T,
    /// Lower limit of the common thrust per engine T (N). Default 0.
    pub thrust_min_n: T,
    /// Upper limit of T (N). Default 200 (trim ≈ 32 N).
    pub thrust_max_n: T,
    /// |ΔT| limit (N). Default 100. (Engine saturation |ΔT| ≥ T/2 is the allocator's business.)
    pub delta_thrust_limit_n: T,
    /// |δe| and |δa| limit (rad). Default 0.5.
    pub flap_limit_rad: T,
}

impl<T: Real> NdiConfig<T> {
    /// The paper's gains (K_Ω = 1, K_θ = 0.1, V_c = 12.19 m/s) and the project's limits.
    pub fn seed() -> Self {
        Self {
            k_omega_rad_s: T::one(),
            k_theta_rad_s: T::cast_f64(0.1),
            k_omega_integral_per_s2: T::cast_f64(0.1),
            omega_integral_limit_rad: T::cast_f64(0.5),
            velocity_command_m_s: T::cast_f64(12.19),
            max_newton_iterations: 8,
            newton_relative_tolerance: T::cast_f64(1.0e-8),
            theta_limit_rad: T::cast_f64(0.5),
            phi_limit_rad: T::cast_f64(0.7),
            thrust_min_n: T::zero(),
            thrust_max_n: T::cast_f64(200.0),
            delta_thrust_limit_n: T::cast_f64(100.0),
            flap_limit_rad: T::cast_f64(0.5),
        }
    }

    /// True if every gain and limit is finite and consistently ordered (gains > 0, V_c > 0,
    /// limits > 0 and θ limit below the gimbal-lock band, thrust_min < thrust_max).
    pub fn is_valid(&self) -> bool {
        let z = T::zero();
        let all = [
            self.k_omega_rad_s,
            self.k_theta_rad_s,
            self.k_omega_integral_per_s2,
            self.omega_integral_limit_rad,
            self.velocity_command_m_s,
            self.newton_relative_tolerance,
            self.theta_limit_rad,
            self.phi_limit_rad,
            self.thrust_min_n,
            self.thrust_max_n,
            self.delta_thrust_limit_n,
            self.flap_limit_rad,
        ];
        all.iter().all(|x| x.is_finite_real())
            && self.k_omega_rad_s > z
            && self.k_theta_rad_s > z
            && self.k_omega_integral_per_s2 >= z
            && self.omega_integral_limit_rad > z
            && self.velocity_command_m_s > z
            && self.newton_relative_tolerance >= z
            && self.theta_limit_rad > z
            && self.theta_limit_rad.fcos() > T::cast_f64(10.0 * GIMBAL_LOCK_COS)
            && self.phi_limit_rad > z
            && self.thrust_min_n < self.thrust_max_n
            && self.delta_thrust_limit_n > z
            && self.flap_limit_rad > z
    }
}

/// Status bits of one inversion step (a `u16` for telemetry).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NdiFlags(pub u16);

impl NdiFlags {
    /// Force-inversion Newton did not reach its tolerance within the cap: previous (T, θ_c, φ_c)
    /// kept.
    pub const NEWTON_NOT_CONVERGED: Self = Self(1);
    /// Force-inversion Jacobian numerically singular (implies `NEWTON_NOT_CONVERGED`).
    pub const NEWTON_SINGULAR: Self = Self(2);
    /// A commanded attitude (θ_c, φ_c) sits on its limit.
    pub const ATTITUDE_LIMITED: Self = Self(4);
    /// The common thrust T sits on a limit.
    pub const THRUST_LIMITED: Self = Self(8);
    /// Moment-inversion matrix ∂M/∂(ΔT, δe, δa) numerically singular: previous values kept.
    pub const MOMENT_SINGULAR: Self = Self(16);
    /// ΔT, δe or δa was clamped: the moment demand is not met exactly.
    pub const CONTROL_LIMITED: Self = Self(32);
    /// Non-finite input or invalid configuration: previous commands held.
    pub const INVALID_INPUT: Self = Self(64);
    /// The attitude is within the 3-1-2 gimbal-lock band (|cos θ| small).
    pub const GIMBAL_LOCK: Self = Self(128);

    /// No bit set.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
    /// All bits of `other` are set.
    pub fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }
    /// Set the bits of `other`.
    pub fn insert(&mut self, other: Self) {
        self.0 |= other.0;
    }
}

/// Measured state and guidance demand for one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NdiInputs<T: Real> {
    /// Lateral acceleration demand a_l^d (m/s²) along V axis 1 (right of the track), Eq. 16.
    pub accel_lateral_m_s2: T,
    /// Commanded flight-path angle γ_c (rad), Eq. 17.
    pub gamma_c_rad: T,
    /// Ground-track heading χ = atan2(V_X, V_Y) (rad).
    pub chi_rad: T,
    /// 3-1-2 Euler angles of the mean axes (rad).
    pub euler: Euler312<T>,
    /// V_cg in MA components (m/s).
    pub velocity_ma_m_s: Vector3<T>,
    /// Ω_M in MA components (rad/s).
    pub omega_ma_rad_s: Vector3<T>,
}

impl<T: Real> NdiInputs<T> {
    /// Glue to the estimators and guidance: a_l^d, γ_c and χ from the guidance output; Euler
    /// angles, V_cg and Ω_M (MA components) from the mean-axis outputs of the same instant.
    pub fn from_estimates(
        mean_axis: &crate::mean_axis::MeanAxisOutputs<T>,
        guidance: &crate::guidance::GuidanceOutput<T>,
    ) -> Self {
        Self {
            accel_lateral_m_s2: guidance.accel_lateral_m_s2,
            gamma_c_rad: guidance.gamma_c_rad,
            chi_rad: guidance.chi_rad,
            euler: mean_axis.euler_ma,
            velocity_ma_m_s: mean_axis.velocity_cg_ma_m_s,
            omega_ma_rad_s: mean_axis.omega_ma_ma_rad_s,
        }
    }

    fn is_finite(&self) -> bool {
        let s = [
            self.accel_lateral_m_s2,
            self.gamma_c_rad,
            self.chi_rad,
            self.euler.psi_rad,
            self.euler.theta_rad,
            self.euler.phi_rad,
        ];
        s.iter().all(|x| x.is_finite_real())
            && self.velocity_ma_m_s.iter().all(|x| x.is_finite_real())
            && self.omega_ma_rad_s.iter().all(|x| x.is_finite_real())
    }
}

/// What the inversion remembers between steps: the last commands.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NdiMemory<T: Real> {
    /// Last commanded controls (T, ΔT, δe, δa).
    pub controls: Controls<T>,
    /// Last commanded pitch θ_c (rad).
    pub theta_c_rad: T,
    /// Last commanded roll φ_c (rad).
    pub phi_c_rad: T,
}

impl<T: Real> NdiMemory<T> {
    /// Start from a trim solution (φ_c = 0).
    pub fn from_trim(trim: &TrimSolution<T>) -> Self {
        Self {
            controls: trim.controls,
            theta_c_rad: trim.theta_rad,
            phi_c_rad: T::zero(),
        }
    }
}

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

/// Everything one step computed (telemetry) and the commands.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NdiOutput<T: Real> {
    /// Commanded pitch θ_c (rad).
    pub theta_c_rad: T,
    /// Commanded roll φ_c (rad).
    pub phi_c_rad: T,
    /// Euler-rate demands, Eqs. 21-23 (rad/s).
    pub euler_rate_demand: Euler312Rates<T>,
    /// Commanded angular velocity Ω_Mc, MA (rad/s), Eq. 18.
    pub omega_c_ma_rad_s: Vector3<T>,
    /// Demanded angular acceleration Ω̇^d, MA (rad/s²), Eq. 24.
    pub omega_dot_d_ma_rad_s2: Vector3<T>,
    /// Integrated rate error ∫(Ω_Mc − Ω_M) dt after this step, MA (rad) (zero without
    /// integration).
    pub omega_error_integral_ma_rad: Vector3<T>,
    /// Required moment about the cg, MA (N m), left side of Eq. 15.
    pub moment_required_ma_n_m: Vector3<T>,
    /// Commands (T, ΔT, δe, δa).
    pub controls: Controls<T>,
    /// Force-inversion Newton updates.
    pub newton_iterations: u8,
    /// Force-inversion residual (N).
    pub newton_residual_n: T,
    /// Moment-inversion residual (N m).
    pub moment_residual_n_m: T,
    /// Status bits.
    pub flags: NdiFlags,
}

impl<T: Real> NdiOutput<T> {
    /// The memory to pass to the next step.
    pub fn memory(&self) -> NdiMemory<T> {
        NdiMemory {
            controls: self.controls,
            theta_c_rad: self.theta_c_rad,
            phi_c_rad: self.phi_c_rad,
        }
    }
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

/// The output that holds the previous commands (invalid input or configuration).
fn hold<T: Real>(memory: &NdiMemory<T>, flags: NdiFlags) -> NdiOutput<T> {
    let finite_or_zero = |x: T| if x.is_finite_real() { x } else { T::zero() };
    let c = &memory.controls;
    NdiOutput {
        theta_c_rad: finite_or_zero(memory.theta_c_rad),
        phi_c_rad: finite_or_zero(memory.phi_c_rad),
        controls: Controls {
            thrust_n: finite_or_zero(c.thrust_n),
            delta_thrust_n: finite_or_zero(c.delta_thrust_n),
            elevator_rad: finite_or_zero(c.elevator_rad),
            aileron_rad: finite_or_zero(c.aileron_rad),
        },
        flags,
        ..NdiOutput::default()
    }
}

fn output_is_finite<T: Real>(o: &NdiOutput<T>) -> bool {
    let s = [
        o.theta_c_rad,
        o.phi_c_rad,
        o.euler_rate_demand.phi_dot_rad_s,
        o.euler_rate_demand.theta_dot_rad_s,
        o.euler_rate_demand.psi_dot_rad_s,
        o.newton_residual_n,
        o.moment_residual_n_m,
    ];
    s.iter().all(|x| x.is_finite_real())
        && o.controls.is_finite()
        && o.omega_c_ma_rad_s.iter().all(|x| x.is_finite_real())
        && o.omega_dot_d_ma_rad_s2.iter().all(|x| x.is_finite_real())
        && o.moment_required_ma_n_m.iter().all(|x| x.is_finite_real())
}

/// One full multistep inversion step (Fig. 4, steps 2-5; module docs). `memory` holds the
/// previous commands (Newton start and fallback, and the held ΔT, δe, δa of step 2).
pub fn ndi_step<T: Real, const NS: usize>(
    ac: &RigidAircraft<T, NS>,
    cfg: &NdiConfig<T>,
    inputs: &NdiInputs<T>,
    memory: &NdiMemory<T>,
) -> NdiOutput<T> {
    ndi_step_integrating(ac, cfg, inputs, memory, &RateIntegral::default())
}

/// [`ndi_step`] with the rate-loop integral (step 4): `integral` carries ∫(Ω_Mc − Ω_M) dt from
/// the previous step and the time since it; the output holds the advanced integral (the
/// previous one when holding).
pub fn ndi_step_integrating<T: Real, const NS: usize>(
    ac: &RigidAircraft<T, NS>,
    cfg: &NdiConfig<T>,
    inputs: &NdiInputs<T>,
    memory: &NdiMemory<T>,
    integral: &RateIntegral<T>,
) -> NdiOutput<T> {
    let held = |flags| {
        let mut h = hold(memory, flags);
        h.omega_error_integral_ma_rad = integral.integral_ma_rad;
        h
    };
    if !cfg.is_valid() || !inputs.is_finite() {
        return held(NdiFlags::INVALID_INPUT);
    }
    let fi = force_inversion(ac, cfg, inputs, memory);
    let mut out = attitude_loops_integrating(
        ac,
        cfg,
        inputs,
        (fi.theta_c_rad, fi.phi_c_rad, fi.thrust_n),
        &memory.controls,
        integral,
    );
    out.newton_iterations = fi.iterations;
    out.newton_residual_n = fi.residual_n;
    out.flags.insert(fi.flags);
    if !output_is_finite(&out)
        || !out
            .omega_error_integral_ma_rad
            .iter()
            .all(|x| x.is_finite_real())
    {
        let mut f = out.flags;
        f.insert(NdiFlags::INVALID_INPUT);
        return held(f);
    }
    out
}

/// The inversion with its configuration and memory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NdiController<T: Real> {
    /// Gains and limits.
    pub config: NdiConfig<T>,
    /// Previous commands.
    pub memory: NdiMemory<T>,
    /// Rate-loop integral ∫(Ω_Mc − Ω_M) dt, MA (rad).
    pub omega_error_integral_ma_rad: Vector3<T>,
}

impl<T: Real> NdiController<T> {
    /// New controller starting from `memory` (e.g. [`NdiMemory::from_trim`]).
    pub fn new(config: NdiConfig<T>, memory: NdiMemory<T>) -> Self {
        Self {
            config,
            memory,
            omega_error_integral_ma_rad: Vector3::zeros(),
        }
    }

    /// One step ([`ndi_step`], no integration); the memory is updated with the new commands.
    pub fn update<const NS: usize>(
        &mut self,
        ac: &RigidAircraft<T, NS>,
        inputs: &NdiInputs<T>,
    ) -> NdiOutput<T> {
        self.update_with_dt(ac, inputs, T::zero())
    }

    /// One step with the rate-loop integral advanced by `dt_s` since the previous step
    /// ([`ndi_step_integrating`]).
    pub fn update_with_dt<const NS: usize>(
        &mut self,
        ac: &RigidAircraft<T, NS>,
        inputs: &NdiInputs<T>,
        dt_s: T,
    ) -> NdiOutput<T> {
        let integral = RateIntegral {
            integral_ma_rad: self.omega_error_integral_ma_rad,
            dt_s,
        };
        let out = ndi_step_integrating(ac, &self.config, inputs, &self.memory, &integral);
        self.memory = out.memory();
        self.omega_error_integral_ma_rad = out.omega_error_integral_ma_rad;
        out
    }
}

// ------------------------------------------------------------------------------------------
// Trim
// ------------------------------------------------------------------------------------------

/// Level-flight trim of the onboard model (wings level, Ω = 0, ΔT = δa = 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrimSolution<T: Real> {
    /// Pitch θ = angle of attack of the inboard wing (rad).
    pub theta_rad: T,
    /// Trim controls (T, 0, δe, 0).
    pub controls: Controls<T>,
    /// Newton updates.
    pub iterations: u8,
    /// Longitudinal residual (F2 N, F3 N, M1 N m) in MA at the solution.
    pub residual: Vector3<T>,
    /// Lateral residual (F1 N, M2 N m, M3 N m): zero for symmetric shapes; an asymmetric shape
    /// cannot be trimmed by this longitudinal routine and this says by how much.
    pub lateral_residual: Vector3<T>,
    /// Longitudinal residual within tolerance (|F| ≤ tol m g, |M1| ≤ tol m g c).
    pub converged: bool,
}

/// Trim the frozen shape `ac` in straight and level flight at `speed_m_s` along +Y (ψ = φ = 0):
/// Newton on (T, θ, δe) for (F2, F3, M1) = 0 with V_cg = C1(θ) (0, V, 0), at most
/// `max_iterations` (≤ 64) updates, tolerance max(1e-12, 50 ε) relative to the weight.
/// Bounds: |θ|, |δe| ≤ 0.5 rad, 0 ≤ T ≤ m g. The result is always finite.
pub fn trim_level_flight<T: Real, const NS: usize>(
    ac: &RigidAircraft<T, NS>,
    speed_m_s: T,
    max_iterations: usize,
) -> TrimSolution<T> {
    let zero = T::zero();
    let motion_at = |theta: T| Motion {
        velocity_ma_m_s: c1(theta) * Vector3::new(zero, speed_m_s, zero),
        omega_ma_rad_s: Vector3::zeros(),
        c_ma_i: c1(theta),
    };
    let controls_at = |x: &Vector3<T>| Controls {
        thrust_n: x.x,
        delta_thrust_n: zero,
        elevator_rad: x.z,
        aileron_rad: zero,
    };
    let residual = |x: &Vector3<T>| {
        let l = forces_and_moments(ac, &motion_at(x.y), &controls_at(x));
        Vector3::new(l.force_ma_n.y, l.force_ma_n.z, l.moment_ma_n_m.x)
    };
    let weight = ac.weight_n().abs().max(T::default_epsilon());
    let chord = ac
        .active_strips()
        .first()
        .map(|s| s.chord_m)
        .unwrap_or(T::one())
        .abs()
        .max(T::default_epsilon());
    // Initial thrust: profile drag shared by the five engines.
    let half = T::cast_f64(0.5);
    let drag = ac.active_strips().iter().fold(zero, |a, s| {
        a + half * ac.air_density_kg_m3 * speed_m_s * speed_m_s * s.chord_m * s.span_m * s.aero.cd0
    });
    let x0 = Vector3::new(drag / T::cast_f64(5.0), T::cast_f64(0.05), T::cast_f64(0.1));
    let h = T::default_epsilon().cbrt();
    let tol = T::cast_f64(1.0e-12).max(T::cast_f64(50.0) * T::default_epsilon());
    let lim = T::cast_f64(0.5);
    let fd_step = Vector3::new(h * x0.x.abs().max(T::one()), h, h);
    let settings = Newton3Settings {
        max_iterations,
        tolerance: tol,
        lower: Vector3::new(zero, -lim, -lim),
        upper: Vector3::new(weight, lim, lim),
        weights: Vector3::new(
            T::one() / weight,
            T::one() / weight,
            T::one() / (weight * chord),
        ),
    };
    let o = solve3(
        &residual,
        &|x: &Vector3<T>| fd_jacobian(&residual, x, &fd_step),
        &x0,
        &settings,
    );
    let l = forces_and_moments(ac, &motion_at(o.x.y), &controls_at(&o.x));
    let safe = |x: T| if x.is_finite_real() { x } else { zero };
    TrimSolution {
        theta_rad: safe(o.x.y),
        controls: Controls {
            thrust_n: safe(o.x.x),
            delta_thrust_n: zero,
            elevator_rad: safe(o.x.z),
            aileron_rad: zero,
        },
        iterations: o.iterations,
        residual: o.residual.map(safe),
        lateral_residual: Vector3::new(l.force_ma_n.x, l.moment_ma_n_m.y, l.moment_ma_n_m.z)
            .map(safe),
        converged: o.converged,
    }
}

/// The [`NdiInputs`] of a rigid-body state with no guidance demand (a_l = 0) and flight-path
/// command `gamma_c_rad`: χ from the inertial velocity (atan2(V_X, V_Y)).
pub fn inputs_from_state<T: Real>(
    state: &crate::model::RigidBodyState<T>,
    accel_lateral_m_s2: T,
    gamma_c_rad: T,
) -> NdiInputs<T> {
    let v_i = state.velocity_i_m_s();
    NdiInputs {
        accel_lateral_m_s2,
        gamma_c_rad,
        chi_rad: v_i.x.fatan2(v_i.y),
        euler: state.euler,
        velocity_ma_m_s: state.velocity_ma_m_s,
        omega_ma_rad_s: state.omega_ma_rad_s,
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

    #[test]
    fn invalid_config_holds_and_flags() {
        let ac = seed_aircraft::<f64, 24>(45.35, 0.0).unwrap();
        let cfg = NdiConfig {
            k_omega_rad_s: -1.0,
            ..NdiConfig::seed()
        };
        assert!(!cfg.is_valid() && NdiConfig::<f64>::seed().is_valid());
        let mem = NdiMemory {
            theta_c_rad: 0.05,
            ..NdiMemory::default()
        };
        let out = ndi_step(&ac, &cfg, &NdiInputs::default(), &mem);
        assert!(out.flags.contains(NdiFlags::INVALID_INPUT));
        assert_eq!(out.theta_c_rad, 0.05);
    }
}
