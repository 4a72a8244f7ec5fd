//! The stateful shape estimator: reconstruction once per sensor frame and the low-passed
//! deformation rates.

use super::{CurvatureProfile, DT_RANGE_S, NodeShape, WingGeometry, reconstruct};
use crate::Real;
use crate::kinematics::log_so3;
use crate::real::zero_vector3;
use nalgebra::Vector3;

/// Outcome of one [`ShapeEstimator::update`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct ShapeStatus {
    /// Stations used this frame.
    pub valid_station_count: usize,
    /// No valid station: the previous shape was held (the undeformed shape before the first
    /// valid frame); the rates then decay through the low-pass.
    pub no_valid_stations: bool,
    /// Rates are defined (at least two reconstructions with a positive finite dt).
    pub rates_valid: bool,
    /// `dt_s` was outside [`DT_RANGE_S`] (or non-finite): rates were held, not updated.
    pub bad_dt: bool,
}

impl ShapeStatus {
    /// No update yet (the default), in `const` contexts.
    pub const BLANK: Self = Self {
        valid_station_count: 0,
        no_valid_stations: false,
        rates_valid: false,
        bad_dt: false,
    };
}

/// Preallocated shape estimator: geometry, curvature workspace, current and previous shapes and
/// the filtered deformation rates. Call [`ShapeEstimator::update`] once per sensor frame.
#[derive(Clone, Copy, Debug)]
pub struct ShapeEstimator<T, const NS: usize, const NN: usize> {
    /// Geometry configuration.
    pub geometry: WingGeometry<T, NS, NN>,
    profile: CurvatureProfile<T, NS>,
    /// Current reconstruction (R frame).
    pub shape: NodeShape<T, NN>,
    previous: NodeShape<T, NN>,
    /// Undeformed reference shape (zero elastic curvature), computed once.
    pub undeformed: NodeShape<T, NN>,
    /// Low-passed node velocities relative to R, R components (m/s).
    pub velocity_rel_r_m_s: [Vector3<T>; NN],
    /// Low-passed angular velocities of the node frames relative to R, R components (rad/s).
    pub omega_rel_r_rad_s: [Vector3<T>; NN],
    updates: u32,
    /// Status of the last update.
    pub status: ShapeStatus,
}

impl<T: Real, const NS: usize, const NN: usize> ShapeEstimator<T, NS, NN> {
    /// New estimator; the current shape starts as the undeformed shape with zero rates.
    pub fn new(geometry: WingGeometry<T, NS, NN>) -> Self {
        let mut profile = CurvatureProfile::default();
        profile.build(&geometry, &[Vector3::zeros(); NS], &[false; NS]);
        let mut undeformed = NodeShape::default();
        reconstruct(&geometry, &profile, &mut undeformed);
        Self {
            geometry,
            profile,
            shape: undeformed,
            previous: undeformed,
            undeformed,
            velocity_rel_r_m_s: [Vector3::zeros(); NN],
            omega_rel_r_rad_s: [Vector3::zeros(); NN],
            updates: 0,
            status: ShapeStatus::default(),
        }
    }

    /// [`Self::new`] in place (the controller's estimator is too large to build on the stack of
    /// a small flight computer).
    pub fn reset(&mut self, geometry: WingGeometry<T, NS, NN>) {
        self.geometry = geometry;
        self.profile = CurvatureProfile::default();
        self.profile
            .build(&self.geometry, &[Vector3::zeros(); NS], &[false; NS]);
        // Every node in use is written by the reconstruction; the rest is ignored.
        self.undeformed = NodeShape::zeroed();
        reconstruct(&self.geometry, &self.profile, &mut self.undeformed);
        self.shape = self.undeformed;
        self.previous = self.undeformed;
        self.velocity_rel_r_m_s = [Vector3::zeros(); NN];
        self.omega_rel_r_rad_s = [Vector3::zeros(); NN];
        self.updates = 0;
        self.status = ShapeStatus::default();
    }

    /// Storage for [`Self::reset`]: no station, the nodes at the root.
    pub(crate) const fn blank() -> Self {
        Self {
            geometry: WingGeometry::blank(),
            profile: CurvatureProfile::blank(),
            shape: NodeShape::zeroed(),
            previous: NodeShape::zeroed(),
            undeformed: NodeShape::zeroed(),
            velocity_rel_r_m_s: [zero_vector3(); NN],
            omega_rel_r_rad_s: [zero_vector3(); NN],
            updates: 0,
            status: ShapeStatus::BLANK,
        }
    }

    /// Curvature profile of the last update (for logging / the model code).
    pub fn profile(&self) -> &CurvatureProfile<T, NS> {
        &self.profile
    }

    /// Reconstruct from one sensor frame: elastic curvatures κ_j (B components, 1/m) with their
    /// validity flags, `dt_s` since the previous frame. Updates shape and rates in place.
    /// Cost: one SO(3) exponential and left Jacobian per sub-step, (nodes + stations + kinks) ×
    /// substeps sub-steps at most. Entries past the geometry's station count are ignored.
    pub fn update(
        &mut self,
        kappa_b_per_m: &[Vector3<T>; NS],
        valid: &[bool; NS],
        dt_s: T,
    ) -> ShapeStatus {
        let n = self.profile.build(&self.geometry, kappa_b_per_m, valid);
        self.previous = self.shape;
        if n > 0 {
            reconstruct(&self.geometry, &self.profile, &mut self.shape);
        }
        let dt_ok = dt_s.is_finite_real()
            && dt_s >= T::cast_f64(DT_RANGE_S.0)
            && dt_s <= T::cast_f64(DT_RANGE_S.1);
        if dt_ok && self.updates > 0 {
            let tau = self.geometry.rate_filter_time_constant_s;
            let alpha = dt_s / (tau + dt_s);
            let inv_dt = T::one() / dt_s;
            let first = self.updates == 1;
            for ((((v, w), (r1, c1m)), r0), c0) in self
                .velocity_rel_r_m_s
                .iter_mut()
                .zip(self.omega_rel_r_rad_s.iter_mut())
                .zip(self.shape.position_r_m.iter().zip(self.shape.c_br.iter()))
                .zip(self.previous.position_r_m.iter())
                .zip(self.previous.c_br.iter())
                .take(self.geometry.node_count)
            {
                let v_raw = (r1 - r0) * inv_dt;
                // exp(−ω_b~ dt) = C1 C0^T with ω_b in B components; R components: C1^T ω_b.
                let w_b = -log_so3(&(c1m * c0.transpose())) * inv_dt;
                let w_raw = c1m.transpose() * w_b;
                if first {
                    // Initialise the filter with the first difference (no start-up transient).
                    *v = v_raw;
                    *w = w_raw;
                } else {
                    *v += (v_raw - *v) * alpha;
                    *w += (w_raw - *w) * alpha;
                }
            }
        }
        if dt_ok {
            self.updates = self.updates.saturating_add(1);
        }
        self.status = ShapeStatus {
            valid_station_count: n,
            no_valid_stations: n == 0,
            rates_valid: self.updates >= 2,
            bad_dt: !dt_ok,
        };
        self.status
    }
}
