//! Inputs and results of a mean-axis update: the root motion, the status and the outputs.

use crate::Real;
use crate::kinematics::{Euler312, Euler312Rates, EulerStatus};
use crate::real::{zero_matrix3, zero_vector3};
use nalgebra::{Matrix3, Vector3};

// Named only in documentation.
#[cfg(doc)]
use super::{INPUT_LIMIT, OrientationMode};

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
    /// Every output computed normally (the default), in `const` contexts.
    pub const BLANK: Self = Self {
        no_mass: false,
        non_finite_input: false,
        inertia_singular: false,
        attitude_ill_conditioned: false,
        euler: EulerStatus::Regular,
    };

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
    pub c_r_ma: Matrix3<T>,
    /// The Buckens best fit Q of this update (equal to `c_r_ma` in `Buckens` mode).
    pub c_r_ma_buckens: Matrix3<T>,
    /// C^{MI}: maps inertial components to mean-axis components.
    pub c_ma_i: Matrix3<T>,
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
    /// Every output zero (frames included, unlike the default's identity): storage built at
    /// compile time, to be overwritten.
    pub(crate) const fn blank() -> Self {
        let z = zero_vector3();
        let zm = zero_matrix3();
        Self {
            mass_kg: T::ZERO,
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
            c_r_ma: zm,
            c_r_ma_buckens: zm,
            c_ma_i: zm,
            euler_ma: Euler312::zero(),
            euler_rates_ma: Euler312Rates::zero(),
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

    /// Position of a point given relative to the root (R components) relative to the cg, in
    /// mean-axis components: C^{MR} (r − r_cg) (m).
    pub fn position_ma_m(&self, position_r_m: &Vector3<T>) -> Vector3<T> {
        self.c_r_ma.transpose() * (position_r_m - self.cg_r_m)
    }

    /// C^{BM} of a node frame given C^{BR}: maps mean-axis components to the node frame.
    pub fn c_bm(&self, c_br: &Matrix3<T>) -> Matrix3<T> {
        c_br * self.c_r_ma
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
        self.c_r_ma.transpose()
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
            c_r_ma: Matrix3::identity(),
            c_r_ma_buckens: Matrix3::identity(),
            c_ma_i: Matrix3::identity(),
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
