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

use crate::FNorm;
use crate::Real;
use crate::kinematics::{
    Euler312, Euler312Rates, EulerStatus, euler_312_from_dcm_with_psi, euler_rates_from_omega,
    exp_so3, log_so3, reorthonormalize, skew,
};
use crate::shape::{NodeShape, ShapeEstimator, ShapeStatus, WingGeometry};
use nalgebra::{Matrix3, Vector3};

/// Plausibility limit of every input component of [`MeanAxisEstimator::update`] (positions in
/// m, velocities in m/s, rates in rad/s, rotation entries): beyond it the input is rejected.
pub const INPUT_LIMIT: f64 = 1.0e8;

/// One rigid body of the mass model: a point mass with rotary inertia, attached to a node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointMass<T> {
    /// Index of the node (in the shape's node list) that carries the body.
    pub node: usize,
    /// Offset of the body's cg from the node's reference-line point, node-frame B components (m)
    /// (e.g. a pod hanging below the wing: (0, 0, −0.9144)).
    pub offset_b_m: Vector3<T>,
    /// Mass (kg), >= 0.
    pub mass_kg: T,
    /// Inertia about the body's own cg, node-frame B components (kg m²), symmetric.
    pub inertia_b_kg_m2: Matrix3<T>,
}

impl<T: Real> Default for PointMass<T> {
    fn default() -> Self {
        Self {
            node: 0,
            offset_b_m: Vector3::zeros(),
            mass_kg: T::zero(),
            inertia_b_kg_m2: Matrix3::zeros(),
        }
    }
}

/// Why a mass model was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MassModelError {
    /// No room left (capacity `NM`).
    Full,
    /// A node index is not below the shape's node count.
    BadNode,
    /// Negative, non-finite or implausible (> [`INPUT_LIMIT`]) mass, offset or inertia, or a
    /// non-symmetric inertia.
    BadValue,
    /// Fewer than two nodes for a beam, or node arc lengths not increasing.
    BadBeam,
}

/// Onboard mass model: a fixed-capacity array of point masses (built by host code from the
/// vehicle file; the payload entry can be changed in flight with
/// [`MeanAxisEstimator::set_point_mass`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassModel<T, const NM: usize> {
    /// Entries in use.
    pub count: usize,
    /// The bodies; entries past `count` are ignored.
    pub points: [PointMass<T>; NM],
}

impl<T: Real, const NM: usize> Default for MassModel<T, NM> {
    fn default() -> Self {
        Self {
            count: 0,
            points: [PointMass::default(); NM],
        }
    }
}

impl<T: Real, const NM: usize> MassModel<T, NM> {
    /// The bodies in use.
    pub fn active(&self) -> &[PointMass<T>] {
        self.points.get(..self.count).unwrap_or(&[])
    }

    /// Total mass (kg).
    pub fn total_mass_kg(&self) -> T {
        self.active()
            .iter()
            .fold(T::zero(), |acc, p| acc + p.mass_kg)
    }

    /// Append a body; returns its index.
    pub fn push(&mut self, p: PointMass<T>) -> Result<usize, MassModelError> {
        check_point(&p)?;
        let i = self.count;
        let slot = self.points.get_mut(i).ok_or(MassModelError::Full)?;
        *slot = p;
        self.count += 1;
        Ok(i)
    }

    /// Lump a uniform beam onto its nodes: node n gets the mass μ L_n and the rotary inertia
    /// diag(i11, i22, i33) L_n (B components, per-length section inertias of reference §1.2),
    /// where L_n is the tributary length (half the distance to each neighbour; the end nodes are
    /// taken as the beam ends). This is the trapezoidal rule for the mass integrals: the
    /// translational inertia of a uniform straight wing is over-estimated by h²/(2a²) relative
    /// (h node spacing, a half span; 0.35 % for 24 elements on the 73-m wing).
    pub fn add_beam(
        &mut self,
        node_arc_length_m: &[T],
        mass_per_length_kg_m: T,
        section_inertia_per_length_kg_m: [T; 3],
    ) -> Result<(), MassModelError> {
        let nn = node_arc_length_m.len();
        if nn < 2
            || node_arc_length_m.windows(2).any(|w| match w {
                [a, b] => b <= a,
                _ => false,
            })
        {
            return Err(MassModelError::BadBeam);
        }
        let [i11, i22, i33] = section_inertia_per_length_kg_m;
        let half = T::cast_f64(0.5);
        for n in 0..nn {
            let s = node_arc_length_m.get(n).copied().unwrap_or_else(T::zero);
            let prev = n
                .checked_sub(1)
                .and_then(|k| node_arc_length_m.get(k))
                .copied()
                .unwrap_or(s);
            let next = node_arc_length_m.get(n + 1).copied().unwrap_or(s);
            let l = (next - prev) * half;
            self.push(PointMass {
                node: n,
                offset_b_m: Vector3::zeros(),
                mass_kg: mass_per_length_kg_m * l,
                inertia_b_kg_m2: Matrix3::from_diagonal(&Vector3::new(i11 * l, i22 * l, i33 * l)),
            })?;
        }
        Ok(())
    }
}

/// Every body on a node of `undeformed` and physically valid.
fn check_model<T: Real, const NN: usize, const NM: usize>(
    mass: &MassModel<T, NM>,
    undeformed: &NodeShape<T, NN>,
) -> Result<(), MassModelError> {
    mass.validate(undeformed.node_count.min(NN))
}

impl<T: Real, const NM: usize> MassModel<T, NM> {
    /// Every body in use on one of the first `node_count` nodes and physically valid (what
    /// [`MeanAxisEstimator::new`] requires).
    pub fn validate(&self, node_count: usize) -> Result<(), MassModelError> {
        for p in self.active() {
            if p.node >= node_count {
                return Err(MassModelError::BadNode);
            }
            check_point(p)?;
        }
        Ok(())
    }
}

fn check_point<T: Real>(p: &PointMass<T>) -> Result<(), MassModelError> {
    let finite = p.mass_kg.is_finite_real()
        && p.offset_b_m.iter().all(|x| x.is_finite_real())
        && p.inertia_b_kg_m2.iter().all(|x| x.is_finite_real());
    let asym = (p.inertia_b_kg_m2 - p.inertia_b_kg_m2.transpose()).fnorm();
    let scale = p.inertia_b_kg_m2.fnorm() + T::one();
    let lim = T::cast_f64(INPUT_LIMIT);
    let bounded = p.mass_kg <= lim
        && p.offset_b_m.iter().all(|x| x.abs() <= lim)
        && p.inertia_b_kg_m2.iter().all(|x| x.abs() <= lim);
    if !finite || !bounded || p.mass_kg < T::zero() || asym > scale * T::cast_f64(1e-6) {
        return Err(MassModelError::BadValue);
    }
    Ok(())
}

/// Which rigid-body inertias enter the mean-axis angular velocity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RotaryInertia {
    /// I_cg and H_cg include the bodies' own inertias (default; zero total relative angular
    /// momentum).
    #[default]
    Include,
    /// The paper's Eq. 13 literally: Ω_M = (Eq. 6 inertia)^{-1} Σ ρ × μ V.
    PaperEq13,
}

/// How the mean-axis orientation C^{RM} is produced each update.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum OrientationMode<T> {
    /// Buckens' best fit every update (algebraic, drift-free; its rate agrees with Ω_M only to
    /// first order in the deformation).
    #[default]
    Buckens,
    /// Complementary blend: C^{RM} is propagated with the Eq. 13 relative rate Ω_M − Ω_R
    /// (exact exponential over dt) and pulled toward the Buckens fit with time constant τ:
    /// Q ← Q_p exp(α log(Q_p^T Q_B)), α = dt/(τ + dt). High frequencies follow Eq. 13 (so the
    /// Euler-angle rates are consistent with Ω_M through Eq. 18), low frequencies follow Buckens
    /// (no drift). Needs `dt` ([`MeanAxisEstimator::update_with_dt`]); a missing or bad dt
    /// re-initialises to the Buckens fit.
    Blended {
        /// Time constant τ of the pull toward Buckens (s), > 0.
        time_constant_s: T,
    },
}

/// Root-frame motion measured at the root reference point (IMU + GNSS at the wing centre).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootMotion<T> {
    /// Root position in I (m) (a local origin keeps this small enough for f32).
    pub position_i_m: Vector3<T>,
    /// Root velocity relative to I, I components (m/s).
    pub velocity_i_m_s: Vector3<T>,
    /// C^{RI}: maps inertial components to root components.
    pub c_ri: Matrix3<T>,
    /// Angular velocity of R relative to I, R components (rad/s).
    pub omega_r_rad_s: Vector3<T>,
}

impl<T: Real> RootMotion<T> {
    /// Root motion from a [`hal::SensorFrame`]: GNSS position (minus `origin_i_m`, a local origin
    /// that keeps f32 positions precise) and velocity, the IMU attitude quaternion q_ir
    /// (C^{RI} = C(q_ir)^T) and angular rate. Returns the status of the quaternion conversion
    /// (a degenerate quaternion gives the identity attitude).
    pub fn from_sensor_frame(
        frame: &hal::SensorFrame,
        origin_i_m: &[f64; 3],
    ) -> (Self, crate::kinematics::QuaternionStatus) {
        let [w, x, y, z] = frame.imu.attitude_q_ir;
        let q = [
            T::cast_f32(w),
            T::cast_f32(x),
            T::cast_f32(y),
            T::cast_f32(z),
        ];
        let (c_ir, st) = crate::kinematics::dcm_from_quaternion(&q);
        let p = frame.gnss.position_i_m;
        let [ox, oy, oz] = *origin_i_m;
        let [vx, vy, vz] = frame.gnss.velocity_i_m_s;
        let [wx, wy, wz] = frame.imu.angular_rate_r_rad_s;
        let [px, py, pz] = p;
        (
            Self {
                position_i_m: Vector3::new(
                    T::cast_f64(px - ox),
                    T::cast_f64(py - oy),
                    T::cast_f64(pz - oz),
                ),
                velocity_i_m_s: Vector3::new(T::cast_f32(vx), T::cast_f32(vy), T::cast_f32(vz)),
                c_ri: c_ir.transpose(),
                omega_r_rad_s: Vector3::new(T::cast_f32(wx), T::cast_f32(wy), T::cast_f32(wz)),
            },
            st,
        )
    }
}

impl<T: Real> Default for RootMotion<T> {
    fn default() -> Self {
        Self {
            position_i_m: Vector3::zeros(),
            velocity_i_m_s: Vector3::zeros(),
            c_ri: Matrix3::identity(),
            omega_r_rad_s: Vector3::zeros(),
        }
    }
}

/// Outcome of one mean-axis update.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeanAxisStatus {
    /// Total mass not positive: nothing was updated.
    pub no_mass: bool,
    /// A non-finite or implausible (beyond [`INPUT_LIMIT`]) input (shape, rates or root motion):
    /// nothing was updated.
    pub non_finite_input: bool,
    /// I_cg not positive definite (e.g. all mass on one line): Ω_M was set to the root rate.
    pub inertia_singular: bool,
    /// The best-fit rotation is not unique (eigenvalue gap too small) or the eigen-solver did
    /// not converge: the previous mean-axis orientation relative to R was held.
    pub attitude_ill_conditioned: bool,
    /// Status of the mean-axis Euler-angle extraction.
    pub euler: EulerStatus,
}

impl Default for MeanAxisStatus {
    fn default() -> Self {
        Self {
            no_mass: false,
            non_finite_input: false,
            inertia_singular: false,
            attitude_ill_conditioned: false,
            euler: EulerStatus::Regular,
        }
    }
}

impl MeanAxisStatus {
    /// True when every output was computed normally.
    pub fn is_ok(&self) -> bool {
        !self.no_mass
            && !self.non_finite_input
            && !self.inertia_singular
            && !self.attitude_ill_conditioned
            && self.euler == EulerStatus::Regular
    }
}

/// Mean-axis outputs of one update. `_r` = root-frame components, `_ma` = mean-axis components.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeanAxisOutputs<T> {
    /// Total mass M (kg).
    pub mass_kg: T,
    /// Position of the cg relative to the root point, R components (m).
    pub cg_r_m: Vector3<T>,
    /// I_cg about the cg: Eq. 6 plus the bodies' own inertias, R components (kg m²).
    pub inertia_cg_r_kg_m2: Matrix3<T>,
    /// Point-mass part only (Eq. 6), R components (kg m²).
    pub inertia_points_cg_r_kg_m2: Matrix3<T>,
    /// İ_cg relative to the mean axes (Eq. 9, plus own-inertia rates in `Include` mode),
    /// R components (kg m²/s).
    pub inertia_cg_dot_r_kg_m2_s: Matrix3<T>,
    /// Linear momentum P (Eq. 1), R components (kg m/s).
    pub momentum_r_kg_m_s: Vector3<T>,
    /// Angular momentum about the cg H_cg (Eq. 4), R components (kg m²/s).
    pub angular_momentum_cg_r_kg_m2_s: Vector3<T>,
    /// V_cg (Eq. 12), R components (m/s).
    pub velocity_cg_r_m_s: Vector3<T>,
    /// Ω_M (Eq. 13), R components (rad/s).
    pub omega_ma_r_rad_s: Vector3<T>,
    /// Relative linear momentum of the deformation Σ μ ρ̇|_M, R components (diagnostic, ~0).
    pub relative_momentum_r_kg_m_s: Vector3<T>,
    /// Relative angular momentum of the deformation about the cg (incl. bodies' spin relative to
    /// M in `Include` mode), R components (diagnostic, ~0).
    pub relative_angular_momentum_r_kg_m2_s: Vector3<T>,
    /// C^{RM}: maps mean-axis components to root components (the Buckens fit, or the blend of
    /// [`OrientationMode::Blended`]).
    pub c_rm: Matrix3<T>,
    /// The Buckens best fit Q of this update (equal to `c_rm` in `Buckens` mode).
    pub c_rm_buckens: Matrix3<T>,
    /// C^{MI}: maps inertial components to mean-axis components.
    pub c_mi: Matrix3<T>,
    /// Mean-axis 3-1-2 Euler angles (psi_mi, theta_mi, phi_mi).
    pub euler_ma: Euler312<T>,
    /// Their rates from Ω_M by the inverse of Eq. 18 (bounded in gimbal lock, see
    /// [`crate::kinematics::euler_rates_from_omega`]).
    pub euler_rates_ma: Euler312Rates<T>,
    /// Inertial position of the cg (m).
    pub position_cg_i_m: Vector3<T>,
    /// Inertial velocity of the cg, I components (m/s).
    pub velocity_cg_i_m_s: Vector3<T>,
    /// V_cg in mean-axis components (m/s).
    pub velocity_cg_ma_m_s: Vector3<T>,
    /// Ω_M in mean-axis components (rad/s).
    pub omega_ma_ma_rad_s: Vector3<T>,
    /// I_cg in mean-axis components (kg m²).
    pub inertia_cg_ma_kg_m2: Matrix3<T>,
    /// İ_cg in mean-axis components (kg m²/s).
    pub inertia_cg_dot_ma_kg_m2_s: Matrix3<T>,
    /// H_cg in mean-axis components (kg m²/s).
    pub angular_momentum_cg_ma_kg_m2_s: Vector3<T>,
    /// Root velocity relative to I, R components (m/s), as used in this update.
    pub velocity_root_r_m_s: Vector3<T>,
    /// Root angular velocity Ω_R, R components (rad/s), as used in this update.
    pub omega_root_r_rad_s: Vector3<T>,
}

impl<T: Real> MeanAxisOutputs<T> {
    /// Position of a point given relative to the root (R components) relative to the cg, in
    /// mean-axis components: C^{MR} (r − r_cg) (m).
    pub fn position_ma_m(&self, position_r_m: &Vector3<T>) -> Vector3<T> {
        self.c_rm.transpose() * (position_r_m - self.cg_r_m)
    }

    /// C^{BM} of a node frame given C^{BR}: maps mean-axis components to the node frame.
    pub fn c_bm(&self, c_br: &Matrix3<T>) -> Matrix3<T> {
        c_br * self.c_rm
    }

    /// Inertial velocity (M components, m/s) of a point of the wing frozen in its current shape
    /// and moving with the mean axes: V_cg + Ω_M × ρ — the "deformed rigid" velocity the paper's
    /// force-equation inversion uses (§III.C.2).
    pub fn rigid_velocity_ma_m_s(&self, position_r_m: &Vector3<T>) -> Vector3<T> {
        self.velocity_cg_ma_m_s
            + self
                .omega_ma_ma_rad_s
                .cross(&self.position_ma_m(position_r_m))
    }

    /// Actual inertial velocity (M components, m/s) of a point at `position_r_m` moving with
    /// `velocity_rel_r_m_s` relative to R: C^{MR} (V_root + Ω_R × r + v_rel).
    pub fn velocity_ma_m_s(
        &self,
        position_r_m: &Vector3<T>,
        velocity_rel_r_m_s: &Vector3<T>,
    ) -> Vector3<T> {
        self.c_rm.transpose()
            * (self.velocity_root_r_m_s
                + self.omega_root_r_rad_s.cross(position_r_m)
                + velocity_rel_r_m_s)
    }
}

impl<T: Real> Default for MeanAxisOutputs<T> {
    fn default() -> Self {
        let z = Vector3::zeros();
        let zm = Matrix3::zeros();
        Self {
            mass_kg: T::zero(),
            cg_r_m: z,
            inertia_cg_r_kg_m2: zm,
            inertia_points_cg_r_kg_m2: zm,
            inertia_cg_dot_r_kg_m2_s: zm,
            momentum_r_kg_m_s: z,
            angular_momentum_cg_r_kg_m2_s: z,
            velocity_cg_r_m_s: z,
            omega_ma_r_rad_s: z,
            relative_momentum_r_kg_m_s: z,
            relative_angular_momentum_r_kg_m2_s: z,
            c_rm: Matrix3::identity(),
            c_rm_buckens: Matrix3::identity(),
            c_mi: Matrix3::identity(),
            euler_ma: Euler312::default(),
            euler_rates_ma: Euler312Rates::default(),
            position_cg_i_m: z,
            velocity_cg_i_m_s: z,
            velocity_cg_ma_m_s: z,
            omega_ma_ma_rad_s: z,
            inertia_cg_ma_kg_m2: zm,
            inertia_cg_dot_ma_kg_m2_s: zm,
            angular_momentum_cg_ma_kg_m2_s: z,
            velocity_root_r_m_s: z,
            omega_root_r_rad_s: z,
        }
    }
}

/// Outcome of a 3×3 symmetric positive-definite solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolveStatus {
    /// Solved.
    Ok,
    /// A pivot was not positive relative to the trace (matrix singular or indefinite).
    Singular,
}

/// Solve `a x = b` for symmetric positive-definite `a` by Cholesky (a = L L^T, written out for
/// 3×3; only the lower triangle is read). A pivot below `1e-12 · trace(a)` (or non-finite) gives
/// `(0, Singular)`; never panics.
pub fn solve_spd3<T: Real>(a: &Matrix3<T>, b: &Vector3<T>) -> (Vector3<T>, SolveStatus) {
    let tol = a.trace().abs() * T::cast_f64(1e-12);
    let fail = (Vector3::zeros(), SolveStatus::Singular);
    let ok = |p: T| p.is_finite_real() && p > tol && p > T::zero();
    let d1 = a.m11;
    if !ok(d1) {
        return fail;
    }
    let l11 = d1.fsqrt();
    let l21 = a.m21 / l11;
    let l31 = a.m31 / l11;
    let d2 = a.m22 - l21 * l21;
    if !ok(d2) {
        return fail;
    }
    let l22 = d2.fsqrt();
    let l32 = (a.m32 - l31 * l21) / l22;
    let d3 = a.m33 - l31 * l31 - l32 * l32;
    if !ok(d3) {
        return fail;
    }
    let l33 = d3.fsqrt();
    // Forward then back substitution.
    let y1 = b.x / l11;
    let y2 = (b.y - l21 * y1) / l22;
    let y3 = (b.z - l31 * y1 - l32 * y2) / l33;
    let x3 = y3 / l33;
    let x2 = (y2 - l32 * x3) / l22;
    let x1 = (y1 - l21 * x2 - l31 * x3) / l11;
    (Vector3::new(x1, x2, x3), SolveStatus::Ok)
}

/// Rotation maximising tr(Q^T B) over SO(3) (Horn's quaternion method). With
/// B = Σ w b a^T for current points b and reference points a, Q minimises Σ w |b − Q a|².
/// Returns `None` if the maximiser is not unique (relative eigenvalue gap below `1e3 ε`) or the
/// eigen-solver did not converge within its sweep cap.
pub fn best_fit_rotation<T: Real>(b: &Matrix3<T>) -> Option<Matrix3<T>> {
    let n = horn_matrix(b);
    if n.iter().flatten().any(|x| !x.is_finite_real()) {
        return None;
    }
    let eps = T::cast_f64(f64::EPSILON).max(T::default_epsilon());
    let Eigen4 {
        values, vectors, ..
    } = symmetric_eigen4(n, eps, JACOBI_MAX_SWEEPS)?;
    // Largest and second-largest eigenvalues.
    let mut best = 0usize;
    let mut best_val = T::min_value()?;
    for (i, v) in values.iter().enumerate() {
        if *v > best_val {
            best_val = *v;
            best = i;
        }
    }
    let mut second = T::min_value()?;
    for (i, v) in values.iter().enumerate() {
        if i != best && *v > second {
            second = *v;
        }
    }
    let scale = values.iter().fold(T::zero(), |m, v| m.max(v.abs()));
    if scale <= T::zero() || best_val - second <= scale * eps * T::cast_f64(1e3) {
        return None;
    }
    // Column `best` of the eigenvector matrix: Horn's (w, x, y, z).
    let mut q = [T::zero(); 4];
    for (qk, row) in q.iter_mut().zip(vectors.iter()) {
        *qk = *row.get(best)?;
    }
    match crate::kinematics::dcm_from_quaternion(&q) {
        (c, crate::kinematics::QuaternionStatus::Ok) => Some(c),
        (_, crate::kinematics::QuaternionStatus::Degenerate) => None,
    }
}

/// Horn's symmetric 4×4 matrix N of B (rows): its eigenvector of the largest eigenvalue is the
/// quaternion (w, x, y, z) of the best-fit rotation.
fn horn_matrix<T: Real>(b: &Matrix3<T>) -> [[T; 4]; 4] {
    // Horn's S_xy = Σ a_x b_y = B^T.
    let s = b.transpose();
    let (sxx, sxy, sxz) = (s.m11, s.m12, s.m13);
    let (syx, syy, syz) = (s.m21, s.m22, s.m23);
    let (szx, szy, szz) = (s.m31, s.m32, s.m33);
    [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ]
}

/// Sweep cap of [`symmetric_eigen4`]. Cyclic Jacobi converges quadratically once the
/// off-diagonal part is small; on Horn's 4×4 matrix both precisions need at most 5 sweeps over
/// the 20 000 test inputs (tests below). The cap, twice that, bounds the flight step's cost.
const JACOBI_MAX_SWEEPS: usize = 10;

/// The six (p, q) pairs of one cyclic Jacobi sweep over a 4×4 matrix, row by row.
const JACOBI_PAIRS: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];

/// Eigen-decomposition of a symmetric 4×4 matrix.
#[derive(Clone, Copy, Debug)]
struct Eigen4<T> {
    values: [T; 4],
    /// Rows of the orthogonal eigenvector matrix V; column j belongs to `values[j]`.
    vectors: [[T; 4]; 4],
}

/// Eigen-decomposition of a symmetric 4×4 matrix (rows) by cyclic Jacobi rotations.
/// Converged when every off-diagonal element is at most `ε` times the largest element of the
/// input (a max-norm test: squares would overflow or underflow for f32 inputs far from unity);
/// `None` if that is not reached within `max_sweeps` (flight: [`JACOBI_MAX_SWEEPS`]). Bounded,
/// allocation-free and panic-free: every element access is checked and the rotations cannot
/// divide by zero.
fn symmetric_eigen4<T: Real>(mut a: [[T; 4]; 4], eps: T, max_sweeps: usize) -> Option<Eigen4<T>> {
    let (zero, one) = (T::zero(), T::one());
    let mut v = [[zero; 4]; 4];
    for (k, row) in v.iter_mut().enumerate() {
        *row.get_mut(k)? = one;
    }
    let tol = a.iter().flatten().fold(zero, |m, x| m.max(x.abs())) * eps;
    let mut sweeps = 0;
    while off_diagonal_max(&a) > tol {
        if sweeps == max_sweeps {
            return None;
        }
        for (p, q) in JACOBI_PAIRS {
            jacobi_rotate(&mut a, &mut v, p, q)?;
        }
        sweeps += 1;
    }
    let mut values = [zero; 4];
    for (k, (value, row)) in values.iter_mut().zip(a.iter()).enumerate() {
        *value = *row.get(k)?;
    }
    Some(Eigen4 { values, vectors: v })
}

/// Largest magnitude in the strictly upper triangle (the matrix is kept symmetric).
fn off_diagonal_max<T: Real>(a: &[[T; 4]; 4]) -> T {
    a.iter()
        .enumerate()
        .flat_map(|(i, row)| row.iter().skip(i + 1))
        .fold(T::zero(), |m, x| m.max(x.abs()))
}

/// The elements `p < q` of a 4-array, both mutable; `None` unless `p < q < 4`.
fn pair_mut<U>(a: &mut [U; 4], p: usize, q: usize) -> Option<(&mut U, &mut U)> {
    let (lo, hi) = a.split_at_mut_checked(q)?;
    Some((lo.get_mut(p)?, hi.first_mut()?))
}

/// Plane rotation of the pair (x, y): (c x − s y, s x + c y).
fn rotate_pair<T: Real>(x: &mut T, y: &mut T, c: T, s: T) {
    let (xp, yq) = (*x, *y);
    *x = c * xp - s * yq;
    *y = s * xp + c * yq;
}

/// One Jacobi rotation A ← Pᵀ A P, V ← V P annihilating a_pq (p < q). The angle follows the
/// symmetric Schur decomposition with the smaller root t = tan φ (|φ| ≤ π/4), so the rotation
/// stays close to the identity; the 2×2 block is then set to its exact rotated value.
fn jacobi_rotate<T: Real>(
    a: &mut [[T; 4]; 4],
    v: &mut [[T; 4]; 4],
    p: usize,
    q: usize,
) -> Option<()> {
    let app = *a.get(p)?.get(p)?;
    let aqq = *a.get(q)?.get(q)?;
    let apq = *a.get(p)?.get(q)?;
    if apq == T::zero() {
        return Some(());
    }
    let one = T::one();
    let theta = (aqq - app) / (apq + apq);
    // θ² overflowing to ∞ gives t = 0: a_pq is then negligible against a_qq − a_pp.
    let sign = if theta >= T::zero() { one } else { -one };
    let t = sign / (theta.abs() + (theta * theta + one).fsqrt());
    let c = one / (t * t + one).fsqrt();
    let s = t * c;
    {
        let (rp, rq) = pair_mut(a, p, q)?;
        for (x, y) in rp.iter_mut().zip(rq.iter_mut()) {
            rotate_pair(x, y, c, s);
        }
    }
    for row in a.iter_mut().chain(v.iter_mut()) {
        let (x, y) = pair_mut(row, p, q)?;
        rotate_pair(x, y, c, s);
    }
    *a.get_mut(p)?.get_mut(p)? = app - t * apq;
    *a.get_mut(q)?.get_mut(q)? = aqq + t * apq;
    *a.get_mut(p)?.get_mut(q)? = T::zero();
    *a.get_mut(q)?.get_mut(p)? = T::zero();
    Some(())
}

/// Second-moment tensor of a body's mass distribution from its inertia: S = ½ tr(𝓘) 𝕀 − 𝓘
/// (Σ m d d^T for a distribution with inertia 𝓘 about its cg).
fn second_moment<T: Real>(inertia: &Matrix3<T>) -> Matrix3<T> {
    Matrix3::identity() * (inertia.trace() * T::cast_f64(0.5)) - inertia
}

/// Preallocated mean-axis estimator: mass model, undeformed reference distribution, per-body
/// workspace and outputs. Call [`MeanAxisEstimator::update`] once per control step after the
/// shape update.
#[derive(Clone, Copy, Debug)]
pub struct MeanAxisEstimator<T, const NN: usize, const NM: usize> {
    mass: MassModel<T, NM>,
    /// Which inertias enter Ω_M.
    pub rotary_inertia: RotaryInertia,
    /// How the orientation is produced (default Buckens).
    pub orientation: OrientationMode<T>,
    blend_initialized: bool,
    undeformed: NodeShape<T, NN>,
    /// Reference positions about the reference cg (undeformed shape, R0 components).
    ref_rho: [Vector3<T>; NM],
    /// Node frames of the bodies in the undeformed shape, C0^{BR}.
    ref_c: [Matrix3<T>; NM],
    // Workspace, per body, R components.
    ws_r: [Vector3<T>; NM],
    ws_v: [Vector3<T>; NM],
    ws_w: [Vector3<T>; NM],
    ws_j: [Matrix3<T>; NM],
    ws_c: [Matrix3<T>; NM],
    /// Outputs of the last successful update.
    pub out: MeanAxisOutputs<T>,
    /// Status of the last update.
    pub status: MeanAxisStatus,
}

impl<T: Real, const NN: usize, const NM: usize> MeanAxisEstimator<T, NN, NM> {
    /// Build from a mass model and the undeformed shape (the Buckens reference). Every body must
    /// reference a node in use in `undeformed`.
    pub fn new(
        mass: MassModel<T, NM>,
        undeformed: &NodeShape<T, NN>,
        rotary_inertia: RotaryInertia,
    ) -> Result<Self, MassModelError> {
        let mut s = Self::blank();
        s.reset(mass, undeformed, rotary_inertia)?;
        Ok(s)
    }

    /// [`Self::new`] in place; an error leaves `self` unchanged.
    pub fn reset(
        &mut self,
        mass: MassModel<T, NM>,
        undeformed: &NodeShape<T, NN>,
        rotary_inertia: RotaryInertia,
    ) -> Result<(), MassModelError> {
        check_model(&mass, undeformed)?;
        self.mass = mass;
        self.rotary_inertia = rotary_inertia;
        self.orientation = OrientationMode::Buckens;
        self.blend_initialized = false;
        self.undeformed = *undeformed;
        // Zero fills (small code): the bodies' entries are set before they are read.
        self.ref_rho = [Vector3::zeros(); NM];
        self.ref_c = [Matrix3::zeros(); NM];
        self.ws_r = [Vector3::zeros(); NM];
        self.ws_v = [Vector3::zeros(); NM];
        self.ws_w = [Vector3::zeros(); NM];
        self.ws_j = [Matrix3::zeros(); NM];
        self.ws_c = [Matrix3::zeros(); NM];
        self.out = MeanAxisOutputs::default();
        self.status = MeanAxisStatus::default();
        self.rebuild_reference();
        Ok(())
    }

    /// Storage for [`Self::reset`]: no body, zero fills (small code; `reset` sets every field).
    fn blank() -> Self {
        Self {
            mass: MassModel::default(),
            rotary_inertia: RotaryInertia::Include,
            orientation: OrientationMode::Buckens,
            blend_initialized: false,
            undeformed: NodeShape::zeroed(),
            ref_rho: [Vector3::zeros(); NM],
            ref_c: [Matrix3::zeros(); NM],
            ws_r: [Vector3::zeros(); NM],
            ws_v: [Vector3::zeros(); NM],
            ws_w: [Vector3::zeros(); NM],
            ws_j: [Matrix3::zeros(); NM],
            ws_c: [Matrix3::zeros(); NM],
            out: MeanAxisOutputs::default(),
            status: MeanAxisStatus::default(),
        }
    }

    /// The mass model in use.
    pub fn mass_model(&self) -> &MassModel<T, NM> {
        &self.mass
    }

    /// Change the mass of body `index` (e.g. the payload estimate after a drop); the reference
    /// distribution is recomputed. Errors leave the model unchanged.
    pub fn set_point_mass(&mut self, index: usize, mass_kg: T) -> Result<(), MassModelError> {
        if index >= self.mass.count {
            return Err(MassModelError::BadNode);
        }
        if !mass_kg.is_finite_real() || mass_kg < T::zero() || mass_kg > T::cast_f64(INPUT_LIMIT) {
            return Err(MassModelError::BadValue);
        }
        if let Some(p) = self.mass.points.get_mut(index) {
            p.mass_kg = mass_kg;
        }
        self.rebuild_reference();
        Ok(())
    }

    fn rebuild_reference(&mut self) {
        let mut m = T::zero();
        let mut mr = Vector3::zeros();
        let count = self.mass.count;
        for ((p, rho), c) in self
            .mass
            .points
            .iter()
            .take(count)
            .zip(self.ref_rho.iter_mut())
            .zip(self.ref_c.iter_mut())
        {
            let (r_node, c_node) = match (
                self.undeformed.position_r_m.get(p.node),
                self.undeformed.c_br.get(p.node),
            ) {
                (Some(r), Some(c)) => (*r, *c),
                _ => (Vector3::zeros(), Matrix3::identity()),
            };
            *rho = r_node + c_node.transpose() * p.offset_b_m;
            *c = c_node;
            m += p.mass_kg;
            mr += *rho * p.mass_kg;
        }
        let cg = if m > T::zero() {
            mr / m
        } else {
            Vector3::zeros()
        };
        for rho in self.ref_rho.iter_mut().take(count) {
            *rho -= cg;
        }
    }

    /// Update from the current shape (positions and frames relative to R), the node velocities
    /// and angular velocities relative to R (R components) and the root motion, without a time
    /// step (the orientation is the Buckens fit even in `Blended` mode, which is re-initialised).
    pub fn update(
        &mut self,
        shape: &NodeShape<T, NN>,
        velocity_rel_r_m_s: &[Vector3<T>; NN],
        omega_rel_r_rad_s: &[Vector3<T>; NN],
        root: &RootMotion<T>,
    ) -> MeanAxisStatus {
        self.update_with_dt(
            shape,
            velocity_rel_r_m_s,
            omega_rel_r_rad_s,
            root,
            T::zero(),
        )
    }

    /// As [`MeanAxisEstimator::update`], with the time `dt_s` since the previous update (used by
    /// [`OrientationMode::Blended`]; valid range as [`crate::shape::DT_RANGE_S`]).
    pub fn update_with_dt(
        &mut self,
        shape: &NodeShape<T, NN>,
        velocity_rel_r_m_s: &[Vector3<T>; NN],
        omega_rel_r_rad_s: &[Vector3<T>; NN],
        root: &RootMotion<T>,
        dt_s: T,
    ) -> MeanAxisStatus {
        let mut status = MeanAxisStatus::default();
        // Plausibility gate: finite and |x| <= INPUT_LIMIT keeps every product below f32 overflow.
        let lim = T::cast_f64(INPUT_LIMIT);
        let ok = |x: &T| x.is_finite_real() && x.abs() <= lim;
        let finite_v = |v: &Vector3<T>| v.iter().all(ok);
        let finite_m = |m: &Matrix3<T>| m.iter().all(ok);
        let nodes = shape.node_count.min(NN);
        let (positions, frames) = (shape.positions(), shape.frames());
        let velocities = velocity_rel_r_m_s.get(..nodes).unwrap_or(&[]);
        let omegas = omega_rel_r_rad_s.get(..nodes).unwrap_or(&[]);
        if !(positions.iter().all(finite_v)
            && frames.iter().all(finite_m)
            && velocities.iter().all(finite_v)
            && omegas.iter().all(finite_v)
            && finite_v(&root.position_i_m)
            && finite_v(&root.velocity_i_m_s)
            && finite_v(&root.omega_r_rad_s)
            && finite_m(&root.c_ri))
        {
            status.non_finite_input = true;
            self.status = status;
            return status;
        }
        let count = self.mass.count;
        let v_root_r = root.c_ri * root.velocity_i_m_s;
        let om = root.omega_r_rad_s;
        // Pass 1: per-body kinematics, mass, first moments, momentum.
        let mut m_tot = T::zero();
        let mut mr = Vector3::zeros();
        let mut p_lin = Vector3::zeros();
        for (((((p, r), v), w), j), c) in self
            .mass
            .points
            .iter()
            .take(count)
            .zip(self.ws_r.iter_mut())
            .zip(self.ws_v.iter_mut())
            .zip(self.ws_w.iter_mut())
            .zip(self.ws_j.iter_mut())
            .zip(self.ws_c.iter_mut())
        {
            let (Some(rn), Some(cn), Some(vn), Some(wn)) = (
                positions.get(p.node),
                frames.get(p.node),
                velocities.get(p.node),
                omegas.get(p.node),
            ) else {
                continue;
            };
            let d_r = cn.transpose() * p.offset_b_m;
            *r = rn + d_r;
            let v_rel = vn + wn.cross(&d_r);
            *v = v_root_r + om.cross(r) + v_rel;
            *w = om + wn;
            *j = cn.transpose() * p.inertia_b_kg_m2 * cn;
            *c = *cn;
            m_tot += p.mass_kg;
            mr += *r * p.mass_kg;
            p_lin += *v * p.mass_kg;
        }
        if !m_tot.is_finite_real() || m_tot <= T::zero() {
            status.no_mass = true;
            self.status = status;
            return status;
        }
        let cg = mr / m_tot;
        let v_cg = p_lin / m_tot;
        let include = self.rotary_inertia == RotaryInertia::Include;
        // Pass 2: inertia about the cg, angular momentum, best-fit cross-covariance.
        let mut i_pts = Matrix3::zeros();
        let mut i_own = Matrix3::zeros();
        let mut h_pts = Vector3::zeros();
        let mut h_own = Vector3::zeros();
        let mut bmat = Matrix3::zeros();
        let eye = Matrix3::<T>::identity();
        for ((((((p, r), v), w), j), c), (rho0, c0)) in self
            .mass
            .points
            .iter()
            .take(count)
            .zip(self.ws_r.iter())
            .zip(self.ws_v.iter())
            .zip(self.ws_w.iter())
            .zip(self.ws_j.iter())
            .zip(self.ws_c.iter())
            .zip(self.ref_rho.iter().zip(self.ref_c.iter()))
        {
            let rho = r - cg;
            i_pts += (eye * rho.norm_squared() - rho * rho.transpose()) * p.mass_kg;
            i_own += j;
            h_pts += rho.cross(v) * p.mass_kg;
            h_own += j * w;
            bmat += rho * rho0.transpose() * p.mass_kg
                + c.transpose() * second_moment(&p.inertia_b_kg_m2) * c0;
        }
        let i_tot = i_pts + i_own;
        let h_tot = h_pts + h_own;
        let (omega_m, solve) = if include {
            solve_spd3(&i_tot, &h_tot)
        } else {
            solve_spd3(&i_pts, &h_pts)
        };
        let omega_m = if solve == SolveStatus::Ok {
            omega_m
        } else {
            status.inertia_singular = true;
            om
        };
        // Pass 3: Eq. 9 and the relative momenta.
        let mut i_dot = Matrix3::zeros();
        let mut p_rel = Vector3::zeros();
        let mut h_rel = Vector3::zeros();
        for (((p, r), v), (w, j)) in self
            .mass
            .points
            .iter()
            .take(count)
            .zip(self.ws_r.iter())
            .zip(self.ws_v.iter())
            .zip(self.ws_w.iter().zip(self.ws_j.iter()))
        {
            let rho = r - cg;
            let rho_dot = v - v_cg - omega_m.cross(&rho);
            let two = T::cast_f64(2.0);
            i_dot += (eye * (two * rho.dot(&rho_dot))
                - rho * rho_dot.transpose()
                - rho_dot * rho.transpose())
                * p.mass_kg;
            p_rel += rho_dot * p.mass_kg;
            h_rel += rho.cross(&rho_dot) * p.mass_kg;
            if include {
                let w_rel = w - omega_m;
                let wt = skew(&w_rel);
                i_dot += wt * j - j * wt;
                h_rel += j * w_rel;
            }
        }
        // Orientation: Buckens best fit (held if ill-conditioned), optionally blended with the
        // propagation by Ω_M − Ω_R.
        let q_b = best_fit_rotation(&bmat);
        if q_b.is_none() {
            status.attitude_ill_conditioned = true;
        }
        let q_b_or_prev = q_b.unwrap_or(self.out.c_rm_buckens);
        let c_rm = match self.orientation {
            OrientationMode::Buckens => q_b_or_prev,
            OrientationMode::Blended { time_constant_s } => {
                let (lo, hi) = crate::shape::DT_RANGE_S;
                let dt_ok = dt_s.is_finite_real()
                    && dt_s >= T::cast_f64(lo)
                    && dt_s <= T::cast_f64(hi)
                    && time_constant_s.is_finite_real()
                    && time_constant_s >= T::zero();
                if self.blend_initialized && dt_ok {
                    let pred = exp_so3(&((omega_m - om) * dt_s)) * self.out.c_rm;
                    let blended = match q_b {
                        Some(qb) => {
                            let alpha = dt_s / (time_constant_s + dt_s);
                            pred * exp_so3(&(log_so3(&(pred.transpose() * qb)) * alpha))
                        }
                        None => pred,
                    };
                    reorthonormalize(&blended)
                } else {
                    self.blend_initialized = q_b.is_some();
                    q_b_or_prev
                }
            }
        };
        self.out.c_rm_buckens = q_b_or_prev;
        let c_mr = c_rm.transpose();
        let c_mi = c_mr * root.c_ri;
        let (euler, est) = euler_312_from_dcm_with_psi(&c_mi, self.out.euler_ma.psi_rad);
        status.euler = est;
        let c_ir = root.c_ri.transpose();
        let i_report = if include { i_tot } else { i_pts };
        let o = &mut self.out;
        o.mass_kg = m_tot;
        o.cg_r_m = cg;
        o.inertia_cg_r_kg_m2 = i_tot;
        o.inertia_points_cg_r_kg_m2 = i_pts;
        o.inertia_cg_dot_r_kg_m2_s = i_dot;
        o.momentum_r_kg_m_s = p_lin;
        o.angular_momentum_cg_r_kg_m2_s = h_tot;
        o.velocity_cg_r_m_s = v_cg;
        o.omega_ma_r_rad_s = omega_m;
        o.relative_momentum_r_kg_m_s = p_rel;
        o.relative_angular_momentum_r_kg_m2_s = h_rel;
        o.c_rm = c_rm;
        o.c_mi = c_mi;
        o.euler_ma = euler;
        let (rates, rate_status) = euler_rates_from_omega(&euler, &(c_mr * omega_m));
        o.euler_rates_ma = rates;
        if rate_status == EulerStatus::GimbalLock {
            status.euler = EulerStatus::GimbalLock;
        }
        o.position_cg_i_m = root.position_i_m + c_ir * cg;
        o.velocity_cg_i_m_s = c_ir * v_cg;
        o.velocity_cg_ma_m_s = c_mr * v_cg;
        o.omega_ma_ma_rad_s = c_mr * omega_m;
        o.inertia_cg_ma_kg_m2 = c_mr * i_report * c_rm;
        o.inertia_cg_dot_ma_kg_m2_s = c_mr * i_dot * c_rm;
        o.angular_momentum_cg_ma_kg_m2_s = c_mr * h_tot;
        o.velocity_root_r_m_s = v_root_r;
        o.omega_root_r_rad_s = om;
        self.status = status;
        status
    }
}

/// Shape reconstruction plus mean axes in one preallocated struct: the call the controller makes
/// once per sensor frame.
#[derive(Clone, Copy, Debug)]
pub struct FlexibleStateEstimator<T, const NS: usize, const NN: usize, const NM: usize> {
    /// Shape reconstruction state.
    pub shape: ShapeEstimator<T, NS, NN>,
    /// Mean-axis state.
    pub mean_axis: MeanAxisEstimator<T, NN, NM>,
}

impl<T: Real, const NS: usize, const NN: usize, const NM: usize>
    FlexibleStateEstimator<T, NS, NN, NM>
{
    /// Combine a shape estimator and a mass model (the mean-axis reference is the shape
    /// estimator's undeformed shape).
    pub fn new(
        shape: ShapeEstimator<T, NS, NN>,
        mass: MassModel<T, NM>,
        rotary_inertia: RotaryInertia,
    ) -> Result<Self, MassModelError> {
        let mean_axis = MeanAxisEstimator::new(mass, &shape.undeformed, rotary_inertia)?;
        Ok(Self { shape, mean_axis })
    }

    /// Storage for [`Self::reset`].
    pub(crate) fn blank() -> Self {
        Self {
            shape: ShapeEstimator::blank(),
            mean_axis: MeanAxisEstimator::blank(),
        }
    }

    /// [`Self::new`] in place from the geometry: the shape estimator for `geometry`, the mean axes
    /// for `mass`. An error (from the mass model) leaves the estimator reset to `geometry` but
    /// without a usable mass model; the caller discards it.
    pub fn reset(
        &mut self,
        geometry: WingGeometry<T, NS, NN>,
        mass: MassModel<T, NM>,
        rotary_inertia: RotaryInertia,
    ) -> Result<(), MassModelError> {
        self.shape.reset(geometry);
        self.mean_axis
            .reset(mass, &self.shape.undeformed, rotary_inertia)
    }

    /// One sensor frame: curvatures (B components, 1/m) with validity, time since the previous
    /// frame, root motion. Updates everything in place.
    pub fn update(
        &mut self,
        kappa_b_per_m: &[Vector3<T>; NS],
        valid: &[bool; NS],
        dt_s: T,
        root: &RootMotion<T>,
    ) -> (ShapeStatus, MeanAxisStatus) {
        let s = self.shape.update(kappa_b_per_m, valid, dt_s);
        let m = self.mean_axis.update_with_dt(
            &self.shape.shape,
            &self.shape.velocity_rel_r_m_s,
            &self.shape.omega_rel_r_rad_s,
            root,
            dt_s,
        );
        (s, m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;
    use nalgebra::{Matrix4, SymmetricEigen};

    /// The nalgebra-based solve this module used before the Jacobi solver, kept as the
    /// reference: (rotation, relative gap (λ1 − λ2) / max |λ|).
    fn reference_fit<T: Real>(b: &Matrix3<T>) -> (Option<Matrix3<T>>, f64) {
        let rows = horn_matrix(b);
        let n = Matrix4::from_fn(|i, j| rows[i][j]);
        let eps = T::default_epsilon();
        let eig = SymmetricEigen::try_new(n, eps, 1000).unwrap();
        let mut idx = [0usize, 1, 2, 3];
        idx.sort_by(|&i, &j| eig.eigenvalues[j].partial_cmp(&eig.eigenvalues[i]).unwrap());
        let scale = eig
            .eigenvalues
            .iter()
            .fold(0.0f64, |m, v| m.max(v.as_f64().abs()));
        let gap = (eig.eigenvalues[idx[0]] - eig.eigenvalues[idx[1]]).as_f64() / scale;
        if gap <= 1e3 * eps.as_f64() {
            return (None, gap);
        }
        let q = eig.eigenvectors.column(idx[0]);
        let (c, _) = crate::kinematics::dcm_from_quaternion(&[q[0], q[1], q[2], q[3]]);
        (Some(c), gap)
    }

    /// xorshift64*: a fixed, dependency-free stream of test inputs.
    struct Rng(u64);
    impl Rng {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            let r = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
            (r >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
        fn vector(&mut self) -> Vector3<f64> {
            Vector3::new(self.uniform(), self.uniform(), self.uniform())
        }
        fn rotation(&mut self, max_angle: f64) -> Matrix3<f64> {
            let axis = self.vector();
            let angle = max_angle * (0.5 * (self.uniform() + 1.0));
            exp_so3(&(axis * (angle / axis.norm().max(1e-300))))
        }
    }

    /// B = Σ w (Q a + noise) aᵀ for one of several input families, including near-degenerate
    /// ones (near-collinear points, rotations near π, arbitrary and badly scaled B).
    fn sample(rng: &mut Rng, k: usize) -> Matrix3<f64> {
        let family = k % 8;
        let q = match family {
            3 => {
                let angle = core::f64::consts::PI - 1e-4 * rng.uniform().abs();
                exp_so3(&(rng.vector().normalize() * angle))
            }
            4 => rng.rotation(1e-3),
            _ => rng.rotation(core::f64::consts::PI),
        };
        if family == 5 {
            return Matrix3::from_fn(|_, _| rng.uniform());
        }
        let count = 3 + (k / 8) % 5;
        let spread = match family {
            1 => Vector3::new(1.0, 1.0, 0.0),
            2 => Vector3::new(1.0, 10f64.powf(-3.0 - 4.0 * (rng.uniform() + 1.0)), 1e-9),
            _ => Vector3::new(1.0, 1.0, 1.0),
        };
        let noise = match family {
            4 => 1e-9,
            6 => 0.3,
            _ => 0.01 * (rng.uniform() + 1.0),
        };
        let mut b = Matrix3::zeros();
        for _ in 0..count {
            let a = rng.vector().component_mul(&spread);
            let w = 1.0 + rng.uniform();
            b += (q * a + rng.vector() * noise) * a.transpose() * w;
        }
        if family == 7 {
            b *= 10f64.powf(20.0 * rng.uniform());
        }
        b
    }

    #[test]
    fn jacobi_eigen4_is_accurate_and_bounded() {
        let mut rng = Rng(0x1234_5678_9abc_def1);
        // Half the flight cap suffices everywhere.
        let sweeps = JACOBI_MAX_SWEEPS / 2;
        let (mut worst_res64, mut worst_res32) = (0.0f64, 0.0f64);
        for k in 0..20_000 {
            let b = sample(&mut rng, k);
            let n64 = horn_matrix(&b);
            let e = symmetric_eigen4(n64, f64::EPSILON, sweeps).unwrap();
            let n32 = horn_matrix(&b.map(|x| x as f32));
            let e32 = symmetric_eigen4(n32, f32::EPSILON, sweeps).unwrap();
            // N V = V Λ and Vᵀ V = 𝕀, relative to |N| and in units of ε.
            let check = |n: [[f64; 4]; 4], vals: [f64; 4], v: [[f64; 4]; 4], eps: f64| {
                let nm = Matrix4::from_fn(|i, j| n[i][j]);
                let vm = Matrix4::from_fn(|i, j| v[i][j]);
                let lm = Matrix4::from_diagonal(&vals.into());
                let res = (nm * vm - vm * lm).norm() / nm.norm().max(1e-300);
                let orth = (vm.transpose() * vm - Matrix4::identity()).norm();
                res.max(orth) / eps
            };
            worst_res64 = worst_res64.max(check(n64, e.values, e.vectors, f64::EPSILON));
            let up = |a: [[f32; 4]; 4]| a.map(|r| r.map(f64::from));
            worst_res32 = worst_res32.max(check(
                up(n32),
                e32.values.map(f64::from),
                up(e32.vectors),
                f64::from(f32::EPSILON),
            ));
        }
        std::println!(
            "Jacobi 4x4 within {sweeps} sweeps; worst residual f64 {worst_res64:.1} eps, \
             f32 {worst_res32:.1} eps"
        );
        assert!(worst_res64 < 20.0 && worst_res32 < 20.0);
    }

    #[test]
    fn jacobi_fit_agrees_with_the_nalgebra_reference() {
        let mut rng = Rng(0x0ddb_a11c_afe0_1234);
        // Worst |ΔR|_F · gap / ε over the agreeing cases (a rotation's error from an
        // eigenvector error scales as ε / relative gap).
        let (mut worst64, mut worst32_vs64, mut worst32_vs32) = (0.0f64, 0.0f64, 0.0f64);
        let (mut cases, mut rejected, mut disagree_near_threshold) = (0, 0, 0);
        for k in 0..20_000 {
            let b = sample(&mut rng, k);
            let b32 = b.map(|x| x as f32);
            let (ref64, gap) = reference_fit(&b);
            let (ref32, gap32) = reference_fit(&b32);
            let new64 = best_fit_rotation(&b);
            let new32 = best_fit_rotation(&b32);
            cases += 1;
            let eps32 = f64::from(f32::EPSILON);
            match (ref64, new64) {
                (Some(r), Some(n)) => worst64 = worst64.max((r - n).norm() * gap / f64::EPSILON),
                (None, None) => rejected += 1,
                _ => {
                    // Only a case at the uniqueness threshold itself may go either way.
                    assert!(gap < 2e3 * f64::EPSILON, "k {k}: gap {gap:e}");
                    disagree_near_threshold += 1;
                }
            }
            match (ref64, new32) {
                (Some(r), Some(n)) if gap > 1e4 * eps32 => {
                    let d = (r - n.map(f64::from)).norm();
                    worst32_vs64 = worst32_vs64.max(d * gap / eps32);
                }
                (Some(_), None) => assert!(gap < 1e4 * eps32, "k {k}: gap {gap:e}"),
                _ => {}
            }
            match (ref32, new32) {
                (Some(r), Some(n)) => {
                    let d = (r - n).norm() as f64;
                    worst32_vs32 = worst32_vs32.max(d * gap32.max(gap) / eps32);
                }
                (None, None) => {}
                _ => assert!(gap32 < 2e3 * eps32 || gap < 2e3 * eps32, "k {k}: {gap32:e}"),
            }
        }
        std::println!(
            "{cases} cases, {rejected} rejected by both, {disagree_near_threshold} at the threshold; \
             worst |dR| gap/eps: f64 vs nalgebra f64 {worst64:.2}, f32 vs nalgebra f64 \
             {worst32_vs64:.2}, f32 vs nalgebra f32 {worst32_vs32:.2}"
        );
        assert!(worst64 < 50.0 && worst32_vs64 < 50.0 && worst32_vs32 < 50.0);
    }
}
