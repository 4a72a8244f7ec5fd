//! The mean-axis estimator (mass properties, momenta, Ω_M, orientation) and the combined
//! shape-plus-mean-axis estimator.

use super::{
    INPUT_LIMIT, MassModel, MassModelError, MeanAxisOutputs, MeanAxisStatus, RootMotion,
    RotaryInertia, SolveStatus, best_fit_rotation, solve_spd3,
};
use crate::Real;
use crate::kinematics::{
    EulerStatus, euler_312_from_dcm_with_psi, euler_rates_from_omega, exp_so3, log_so3,
    reorthonormalize, skew,
};
use crate::real::{zero_matrix3, zero_vector3};
use crate::shape::{NodeShape, ShapeEstimator, ShapeStatus, WingGeometry};
use nalgebra::{Matrix3, Vector3};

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

/// Every body on a node of `undeformed` and physically valid.
fn check_model<T: Real, const NN: usize, const NM: usize>(
    mass: &MassModel<T, NM>,
    undeformed: &NodeShape<T, NN>,
) -> Result<(), MassModelError> {
    mass.validate(undeformed.node_count.min(NN))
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
    const fn blank() -> Self {
        Self {
            mass: MassModel::blank(),
            rotary_inertia: RotaryInertia::Include,
            orientation: OrientationMode::Buckens,
            blend_initialized: false,
            undeformed: NodeShape::zeroed(),
            ref_rho: [zero_vector3(); NM],
            ref_c: [zero_matrix3(); NM],
            ws_r: [zero_vector3(); NM],
            ws_v: [zero_vector3(); NM],
            ws_w: [zero_vector3(); NM],
            ws_j: [zero_matrix3(); NM],
            ws_c: [zero_matrix3(); NM],
            out: MeanAxisOutputs::blank(),
            status: MeanAxisStatus::BLANK,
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
        let q_b_or_prev = q_b.unwrap_or(self.out.c_r_ma_buckens);
        let c_r_ma = match self.orientation {
            OrientationMode::Buckens => q_b_or_prev,
            OrientationMode::Blended { time_constant_s } => {
                let (lo, hi) = crate::shape::DT_RANGE_S;
                let dt_ok = dt_s.is_finite_real()
                    && dt_s >= T::cast_f64(lo)
                    && dt_s <= T::cast_f64(hi)
                    && time_constant_s.is_finite_real()
                    && time_constant_s >= T::zero();
                if self.blend_initialized && dt_ok {
                    let pred = exp_so3(&((omega_m - om) * dt_s)) * self.out.c_r_ma;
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
        self.out.c_r_ma_buckens = q_b_or_prev;
        let c_ma_r = c_r_ma.transpose();
        let c_ma_i = c_ma_r * root.c_ri;
        let (euler, est) = euler_312_from_dcm_with_psi(&c_ma_i, self.out.euler_ma.psi_rad);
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
        o.c_r_ma = c_r_ma;
        o.c_ma_i = c_ma_i;
        o.euler_ma = euler;
        let (rates, rate_status) = euler_rates_from_omega(&euler, &(c_ma_r * omega_m));
        o.euler_rates_ma = rates;
        if rate_status == EulerStatus::GimbalLock {
            status.euler = EulerStatus::GimbalLock;
        }
        o.position_cg_i_m = root.position_i_m + c_ir * cg;
        o.velocity_cg_i_m_s = c_ir * v_cg;
        o.velocity_cg_ma_m_s = c_ma_r * v_cg;
        o.omega_ma_ma_rad_s = c_ma_r * omega_m;
        o.inertia_cg_ma_kg_m2 = c_ma_r * i_report * c_r_ma;
        o.inertia_cg_dot_ma_kg_m2_s = c_ma_r * i_dot * c_r_ma;
        o.angular_momentum_cg_ma_kg_m2_s = c_ma_r * h_tot;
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

    /// Storage for [`Self::reset`], built at compile time.
    pub(crate) const fn blank() -> Self {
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
