//! Undeformed wing geometry (half wings with kinks, node and station layout) and its
//! validation, and the node shape a reconstruction produces.

use super::{MAX_KINKS_PER_HALF, MAX_POINTS, MAX_SUBSTEPS};
use crate::Real;
use crate::real::{zero_matrix3, zero_vector3};
use nalgebra::{Matrix3, Vector3};

/// A kink of the undeformed reference line: the frame jumps by a rotation about the local
/// forward axis 2 (dihedral change).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kink<T> {
    /// Distance |s| from the root along the undeformed line (m), >= 0.
    pub abs_arc_length_m: T,
    /// Dihedral change (rad), positive raising the outboard part (same sign on both halves).
    pub dihedral_rad: T,
}

/// Undeformed geometry of one half wing: straight (or initially curved) segments separated by
/// kinks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfWing<T> {
    /// Number of kinks in use (`<= MAX_KINKS_PER_HALF`).
    pub kink_count: usize,
    /// Kinks, sorted by increasing `abs_arc_length_m`; entries past `kink_count` are ignored.
    pub kinks: [Kink<T>; MAX_KINKS_PER_HALF],
    /// Initial curvature/twist k (B components, 1/m) of segment i: segment 0 runs from the root to
    /// kink 0, segment i from kink i−1 to kink i, the last from the last kink to the tip. Zero for
    /// a straight untwisted wing.
    pub initial_curvature_b_per_m: [Vector3<T>; MAX_KINKS_PER_HALF + 1],
    /// Distance |s| of the tip from the root (m), > 0.
    pub tip_abs_arc_length_m: T,
}

impl<T: Real> HalfWing<T> {
    /// No kink, zero length: storage to be overwritten (built at compile time).
    pub(crate) const fn blank() -> Self {
        Self {
            kink_count: 0,
            kinks: [Kink {
                abs_arc_length_m: T::ZERO,
                dihedral_rad: T::ZERO,
            }; MAX_KINKS_PER_HALF],
            initial_curvature_b_per_m: [zero_vector3(); MAX_KINKS_PER_HALF + 1],
            tip_abs_arc_length_m: T::ZERO,
        }
    }

    /// Straight, untwisted half wing of length `tip_abs_arc_length_m` with the given kinks
    /// (`(|s| m, dihedral rad)`, at most [`MAX_KINKS_PER_HALF`]; extra entries are ignored).
    pub fn straight_with_kinks(tip_abs_arc_length_m: T, kinks: &[(T, T)]) -> Self {
        let mut k = [Kink::default(); MAX_KINKS_PER_HALF];
        let mut count = 0;
        for (slot, &(s, g)) in k.iter_mut().zip(kinks.iter()) {
            *slot = Kink {
                abs_arc_length_m: s,
                dihedral_rad: g,
            };
            count += 1;
        }
        Self {
            kink_count: count,
            kinks: k,
            initial_curvature_b_per_m: [Vector3::zeros(); MAX_KINKS_PER_HALF + 1],
            tip_abs_arc_length_m,
        }
    }

    /// The kinks in use.
    pub(super) fn active_kinks(&self) -> &[Kink<T>] {
        self.kinks.get(..self.kink_count).unwrap_or(&[])
    }

    /// Initial curvature of segment `i` (zero if out of range).
    pub(super) fn k0(&self, segment: usize) -> Vector3<T> {
        self.initial_curvature_b_per_m
            .get(segment)
            .copied()
            .unwrap_or_else(Vector3::zeros)
    }
}

/// What the measured curvature does outboard of the outermost valid station of a half.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Extrapolation {
    /// Linear ramp from the outermost valid station to zero at the tip (free tip: no moment).
    #[default]
    TaperToTip,
    /// Constant, equal to the outermost valid station's value.
    Hold,
}

/// How the measured curvature is interpolated between valid stations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Piecewise linear (default): exact for a linear field, O(h²) otherwise.
    #[default]
    Linear,
    /// Piecewise cubic Hermite with slopes from the quadratic through each station and its two
    /// neighbours (one-sided at the outermost stations): reproduces any quadratic field exactly,
    /// O(h³) otherwise (may overshoot slightly on sharp features).
    CubicHermite,
}

/// Why a [`WingGeometry`] was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GeometryError {
    /// No node or no station, more than the capacity `NN` / `NS` or than [`MAX_POINTS`].
    BadSize,
    /// A value is NaN or infinite.
    NonFinite,
    /// Node or station arc lengths are not strictly increasing.
    NotSorted,
    /// A node or station lies beyond a tip, or a tip length is not positive.
    OutsideSpan,
    /// Kinks not sorted, count too large, or beyond the tip.
    BadKinks,
    /// `substeps` is 0 or larger than [`MAX_SUBSTEPS`], or the filter constant is negative.
    BadParameter,
    /// More stations than a [`hal::SensorFrame`] carries ([`hal::MAX_STRAIN_STATIONS`]): the
    /// controller could never read them (refused by the controller, not by
    /// [`WingGeometry::new`], which serves the estimator alone too).
    StationsExceedFrame,
}

/// Onboard geometry configuration of the shape reconstruction (built by host code from the
/// vehicle file and validated by [`WingGeometry::new`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WingGeometry<T, const NS: usize, const NN: usize> {
    /// Right half (s > 0).
    pub right: HalfWing<T>,
    /// Left half (s < 0); its lengths are distances |s|.
    pub left: HalfWing<T>,
    /// Nodes in use (1..=`NN`).
    pub node_count: usize,
    /// Strain-sensor stations in use (1..=`NS`).
    pub station_count: usize,
    /// Signed arc lengths of the output nodes (m), strictly increasing; entries past
    /// `node_count` are ignored.
    pub node_arc_length_m: [T; NN],
    /// Signed arc lengths of the strain-sensor stations (m), strictly increasing; entries past
    /// `station_count` are ignored.
    pub station_arc_length_m: [T; NS],
    /// Curvature beyond the outermost valid station.
    pub extrapolation: Extrapolation,
    /// Curvature between valid stations (`new` sets [`Interpolation::Linear`]).
    pub interpolation: Interpolation,
    /// Sub-steps per breakpoint interval (1..=`MAX_SUBSTEPS`).
    pub substeps: usize,
    /// Time constant τ of the deformation-rate low-pass (s); 0 = raw differences.
    pub rate_filter_time_constant_s: T,
}

impl<T: Real, const NS: usize, const NN: usize> WingGeometry<T, NS, NN> {
    /// No node and no station: storage to be overwritten (built at compile time; not a
    /// geometry [`Self::new`] would accept).
    pub(crate) const fn blank() -> Self {
        Self {
            right: HalfWing::blank(),
            left: HalfWing::blank(),
            node_count: 0,
            station_count: 0,
            node_arc_length_m: [T::ZERO; NN],
            station_arc_length_m: [T::ZERO; NS],
            extrapolation: Extrapolation::TaperToTip,
            interpolation: Interpolation::Linear,
            substeps: 0,
            rate_filter_time_constant_s: T::ZERO,
        }
    }

    /// Validate and build a geometry from the node and station arc lengths in use (at most `NN`
    /// and `NS` of them). `substeps` = 4 and τ = 0.1 s are reasonable defaults for the
    /// reference wing (see the tests for the discretisation error they give).
    pub fn new(
        right: HalfWing<T>,
        left: HalfWing<T>,
        node_arc_length_m: &[T],
        station_arc_length_m: &[T],
        extrapolation: Extrapolation,
        substeps: usize,
        rate_filter_time_constant_s: T,
    ) -> Result<Self, GeometryError> {
        let (node_count, station_count) = (node_arc_length_m.len(), station_arc_length_m.len());
        if node_count == 0
            || station_count == 0
            || node_count > NN.min(MAX_POINTS)
            || station_count > NS.min(MAX_POINTS)
        {
            return Err(GeometryError::BadSize);
        }
        if substeps == 0
            || substeps > MAX_SUBSTEPS
            || !rate_filter_time_constant_s.is_finite_real()
            || rate_filter_time_constant_s < T::zero()
        {
            return Err(GeometryError::BadParameter);
        }
        for half in [&right, &left] {
            if !half.tip_abs_arc_length_m.is_finite_real() || half.tip_abs_arc_length_m <= T::zero()
            {
                return Err(GeometryError::OutsideSpan);
            }
            if half.kink_count > MAX_KINKS_PER_HALF {
                return Err(GeometryError::BadKinks);
            }
            let mut prev = T::zero();
            for k in half.active_kinks() {
                if !k.abs_arc_length_m.is_finite_real() || !k.dihedral_rad.is_finite_real() {
                    return Err(GeometryError::NonFinite);
                }
                if k.abs_arc_length_m < prev || k.abs_arc_length_m > half.tip_abs_arc_length_m {
                    return Err(GeometryError::BadKinks);
                }
                prev = k.abs_arc_length_m;
            }
            if half
                .initial_curvature_b_per_m
                .iter()
                .any(|v| v.iter().any(|x| !x.is_finite_real()))
            {
                return Err(GeometryError::NonFinite);
            }
        }
        for list in [node_arc_length_m, station_arc_length_m] {
            if list.iter().any(|x| !x.is_finite_real()) {
                return Err(GeometryError::NonFinite);
            }
            if list.windows(2).any(|w| match w {
                [a, b] => b <= a,
                _ => false,
            }) {
                return Err(GeometryError::NotSorted);
            }
            if list
                .iter()
                .any(|&s| s > right.tip_abs_arc_length_m || -s > left.tip_abs_arc_length_m)
            {
                return Err(GeometryError::OutsideSpan);
            }
        }
        let mut nodes = [T::zero(); NN];
        for (d, s) in nodes.iter_mut().zip(node_arc_length_m) {
            *d = *s;
        }
        let mut stations = [T::zero(); NS];
        for (d, s) in stations.iter_mut().zip(station_arc_length_m) {
            *d = *s;
        }
        Ok(Self {
            right,
            left,
            node_count,
            station_count,
            node_arc_length_m: nodes,
            station_arc_length_m: stations,
            extrapolation,
            interpolation: Interpolation::Linear,
            substeps,
            rate_filter_time_constant_s,
        })
    }

    /// Signed arc lengths of the nodes in use (m).
    pub fn nodes(&self) -> &[T] {
        self.node_arc_length_m.get(..self.node_count).unwrap_or(&[])
    }

    /// Signed arc lengths of the stations in use (m).
    pub fn stations(&self) -> &[T] {
        self.station_arc_length_m
            .get(..self.station_count)
            .unwrap_or(&[])
    }
}

/// Node positions and orientations of one reconstruction, relative to the root frame R.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeShape<T, const NN: usize> {
    /// Nodes in use (`<= NN`); entries past it are ignored.
    pub node_count: usize,
    /// Position of node n on the reference line, R components (m).
    pub position_r_m: [Vector3<T>; NN],
    /// C^{B_n R}: maps R components to the local beam frame B_n of node n. A node exactly at a
    /// kink carries the frame of the inboard segment.
    pub c_br: [Matrix3<T>; NN],
}

impl<T, const NN: usize> NodeShape<T, NN> {
    /// Positions of the nodes in use.
    pub fn positions(&self) -> &[Vector3<T>] {
        self.position_r_m.get(..self.node_count).unwrap_or(&[])
    }

    /// No node, all entries zero: storage to be overwritten (zero fills keep the code small).
    pub(crate) const fn zeroed() -> Self
    where
        T: Real,
    {
        Self {
            node_count: 0,
            position_r_m: [zero_vector3(); NN],
            c_br: [zero_matrix3(); NN],
        }
    }

    /// Frames C^{B_n R} of the nodes in use.
    pub fn frames(&self) -> &[Matrix3<T>] {
        self.c_br.get(..self.node_count).unwrap_or(&[])
    }
}

impl<T: Real, const NN: usize> Default for NodeShape<T, NN> {
    fn default() -> Self {
        Self {
            node_count: NN,
            position_r_m: [Vector3::zeros(); NN],
            c_br: [Matrix3::identity(); NN],
        }
    }
}
