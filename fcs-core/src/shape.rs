//! Deformed reference-line reconstruction from strain-sensor curvatures.
//!
//! The wing reference line is parametrised by the signed arc length s (m) of the UNDEFORMED line,
//! 0 at the root (wing centre), positive toward the right tip. The root frame R is the local beam
//! frame at s = 0 (axis 1 spanwise to the right, 2 forward, 3 up), so the reconstruction is
//! relative to R: it gives the position `r(s)` (R components) and the rotation C^{B(s) R} of the
//! local beam frame. Both follow from the beam kinematics (reference §4; the reference line is
//! inextensible, γ ≈ 0):
//!
//! ```text
//!   C' = -K~ C,   r' = C^T e1,   K = k (initial curvature/twist) + κ (measured elastic curvature)
//! ```
//!
//! integrated from s = 0 outward on BOTH halves (rightward in +s; leftward the same equations in
//! −s). Method (see `docs/theory/controller.md, Part A`):
//! - Breakpoints: nodes, valid sensor stations and kinks. Between breakpoints K(s) is smooth (the
//!   measured curvature is interpolated linearly — or by cubic Hermite, [`Interpolation`] —
//!   between valid stations; k is constant per straight segment), so the interval is split into
//!   `substeps` equal sub-steps with K frozen at the sub-step midpoint and the EXACT solution for
//!   constant K is used per sub-step:
//!   C ← exp(−K~ h) C, r ← r + C^T h J(K h) e1 (J = SO(3) left Jacobian). Constant K is therefore
//!   reproduced exactly (a circular arc or helix to round-off); a varying K gives a second-order
//!   (midpoint/Magnus) error in the sub-step length.
//! - Kinks (dihedral Γ, positive raising the outboard part): C ← C2(−Γ) C on the right half,
//!   C2(+Γ) C on the left half (frame rotation about the local forward axis 2).
//! - Invalid stations (flag false, non-finite or implausible curvature) are dropped: the curvature
//!   is interpolated between the nearest valid neighbours (bridged).
//! - Beyond the outermost valid station of a half: [`Extrapolation::TaperToTip`] (default) ramps
//!   the curvature linearly to zero at the tip (a free tip carries no bending or torsion moment,
//!   so κ = M/EI vanishes there); [`Extrapolation::Hold`] keeps the outermost value. Between the
//!   innermost valid stations of the two halves the interpolation runs straight across the root
//!   (the moment is continuous there). With no valid station at all the previous shape is held
//!   (the undeformed shape before the first valid frame) and the status says so.
//! - Deformation rates: successive reconstructions are differenced, (r_n(t) − r_n(t−dt))/dt and
//!   −log(C_n(t) C_n(t−dt)^T)/dt, and passed through a first-order low-pass
//!   y ← y + dt/(τ + dt) (x − y) (backward-Euler discretisation of τ y' + y = x). The results
//!   are velocities and angular velocities of the node frames RELATIVE to R, in R components.
//!
//! Capacities are fixed at compile time (`NS` stations, `NN` nodes, at most
//! [`MAX_KINKS_PER_HALF`] kinks per half) and the counts in use come with the geometry
//! ([`WingGeometry::station_count`], [`WingGeometry::node_count`]), so one build serves wings of
//! different discretisations; every loop is bounded by the capacities; no allocation. [`ShapeEstimator`] holds geometry,
//! workspace and state and updates in place once per sensor frame.

use crate::Real;
use crate::kinematics::{c2, exp_so3, left_jacobian_so3, log_so3};
use nalgebra::{Matrix3, Vector3};

/// Capacity of the kink list of each half wing.
pub const MAX_KINKS_PER_HALF: usize = 8;
/// Upper bound of [`WingGeometry::substeps`] (sub-steps per breakpoint interval).
pub const MAX_SUBSTEPS: usize = 256;
/// Upper bound for the node and station counts accepted by [`WingGeometry::new`].
pub const MAX_POINTS: usize = 64;
/// Plausibility limit of a measured curvature component (1/m): a station reporting a bending
/// radius below 1 mm is treated as failed (invalid).
pub const MAX_ABS_CURVATURE_PER_M: f64 = 1.0e3;
/// Accepted range of the frame interval for the rate estimate (s); outside it the rates are held.
pub const DT_RANGE_S: (f64, f64) = (1.0e-6, 10.0);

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
    fn active_kinks(&self) -> &[Kink<T>] {
        self.kinks.get(..self.kink_count).unwrap_or(&[])
    }

    /// Initial curvature of segment `i` (zero if out of range).
    fn k0(&self, segment: usize) -> Vector3<T> {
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
    pub(crate) fn zeroed() -> Self
    where
        T: Real,
    {
        Self {
            node_count: 0,
            position_r_m: [Vector3::zeros(); NN],
            c_br: [Matrix3::zeros(); NN],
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

/// Valid stations compacted and sorted (workspace of the reconstruction).
#[derive(Clone, Copy, Debug)]
pub struct CurvatureProfile<T, const NS: usize> {
    count: usize,
    s_m: [T; NS],
    kappa_b_per_m: [Vector3<T>; NS],
    slope_b_per_m2: [Vector3<T>; NS],
    extrapolation: Extrapolation,
    interpolation: Interpolation,
    tip_right_m: T,
    tip_left_m: T,
}

/// Derivative at `x` of the quadratic through (x0, y0), (x1, y1), (x2, y2) (distinct abscissae).
fn quadratic_slope<T: Real>(
    x: T,
    (x0, x1, x2): (T, T, T),
    (y0, y1, y2): (Vector3<T>, Vector3<T>, Vector3<T>),
) -> Vector3<T> {
    let two = T::cast_f64(2.0);
    y0 * ((two * x - x1 - x2) / ((x0 - x1) * (x0 - x2)))
        + y1 * ((two * x - x0 - x2) / ((x1 - x0) * (x1 - x2)))
        + y2 * ((two * x - x0 - x1) / ((x2 - x0) * (x2 - x1)))
}

impl<T: Real, const NS: usize> Default for CurvatureProfile<T, NS> {
    fn default() -> Self {
        Self {
            count: 0,
            s_m: [T::zero(); NS],
            kappa_b_per_m: [Vector3::zeros(); NS],
            slope_b_per_m2: [Vector3::zeros(); NS],
            extrapolation: Extrapolation::TaperToTip,
            interpolation: Interpolation::Linear,
            tip_right_m: T::one(),
            tip_left_m: -T::one(),
        }
    }
}

impl<T: Real, const NS: usize> CurvatureProfile<T, NS> {
    /// Rebuild from one frame of measurements: station j is used if `valid[j]` and all three
    /// components of `kappa_b_per_m[j]` are finite and within ±[`MAX_ABS_CURVATURE_PER_M`].
    /// Returns the number of valid stations.
    pub fn build<const NN: usize>(
        &mut self,
        geometry: &WingGeometry<T, NS, NN>,
        kappa_b_per_m: &[Vector3<T>; NS],
        valid: &[bool; NS],
    ) -> usize {
        self.extrapolation = geometry.extrapolation;
        self.tip_right_m = geometry.right.tip_abs_arc_length_m;
        self.tip_left_m = -geometry.left.tip_abs_arc_length_m;
        let mut n = 0;
        for ((s, k), ok) in geometry
            .stations()
            .iter()
            .zip(kappa_b_per_m.iter())
            .zip(valid.iter())
        {
            if *ok
                && k.iter()
                    .all(|x| x.is_finite_real() && x.abs() <= T::cast_f64(MAX_ABS_CURVATURE_PER_M))
                && let (Some(ds), Some(dk)) = (self.s_m.get_mut(n), self.kappa_b_per_m.get_mut(n))
            {
                *ds = *s;
                *dk = *k;
                n += 1;
            }
        }
        self.count = n;
        self.interpolation = geometry.interpolation;
        if self.interpolation == Interpolation::CubicHermite {
            self.compute_slopes();
        }
        n
    }

    /// Station slopes for the cubic Hermite interpolation (zero with fewer than two stations,
    /// the secant with two).
    fn compute_slopes(&mut self) {
        let n = self.count;
        let mut slopes = [Vector3::zeros(); NS];
        let pt = |i: usize| -> Option<(T, Vector3<T>)> {
            Some((*self.s_m.get(i)?, *self.kappa_b_per_m.get(i)?))
        };
        for (j, m) in slopes.iter_mut().enumerate().take(n) {
            // Stencil: j−1, j, j+1 inside; one-sided at the ends.
            let first = if j == 0 {
                0
            } else if j + 1 >= n {
                n.saturating_sub(3)
            } else {
                j - 1
            };
            *m = match (pt(first), pt(first + 1), pt(first + 2), pt(j)) {
                (Some((x0, y0)), Some((x1, y1)), Some((x2, y2)), Some((x, _))) if n >= 3 => {
                    quadratic_slope(x, (x0, x1, x2), (y0, y1, y2))
                }
                (Some((x0, y0)), Some((x1, y1)), _, _) if n == 2 => (y1 - y0) / (x1 - x0),
                _ => Vector3::zeros(),
            };
        }
        self.slope_b_per_m2 = slopes;
    }

    /// Number of valid stations.
    pub fn valid_count(&self) -> usize {
        self.count
    }

    /// Interpolated elastic curvature at signed arc length `s` (B components, 1/m).
    pub fn at(&self, s: T) -> Vector3<T> {
        let s_list = self.s_m.get(..self.count).unwrap_or(&[]);
        let k_list = self.kappa_b_per_m.get(..self.count).unwrap_or(&[]);
        let (Some(&s_first), Some(&s_last), Some(&k_first), Some(&k_last)) =
            (s_list.first(), s_list.last(), k_list.first(), k_list.last())
        else {
            return Vector3::zeros();
        };
        if s <= s_first {
            return self.extrapolate(s, s_first, k_first, self.tip_left_m);
        }
        if s >= s_last {
            return self.extrapolate(s, s_last, k_last, self.tip_right_m);
        }
        let m_list = self.slope_b_per_m2.get(..self.count).unwrap_or(&[]);
        for ((sw, kw), mw) in s_list
            .windows(2)
            .zip(k_list.windows(2))
            .zip(m_list.windows(2))
        {
            if let ([sa, sb], [ka, kb], [ma, mb]) = (sw, kw, mw)
                && s <= *sb
            {
                let h = *sb - *sa;
                let t = (s - *sa) / h;
                return match self.interpolation {
                    Interpolation::Linear => ka + (kb - ka) * t,
                    Interpolation::CubicHermite => {
                        let (one, two, three) = (T::one(), T::cast_f64(2.0), T::cast_f64(3.0));
                        let t2 = t * t;
                        let t3 = t2 * t;
                        ka * (two * t3 - three * t2 + one)
                            + ma * ((t3 - two * t2 + t) * h)
                            + kb * (three * t2 - two * t3)
                            + mb * ((t3 - t2) * h)
                    }
                };
            }
        }
        k_last
    }

    fn extrapolate(&self, s: T, s_end: T, k_end: Vector3<T>, tip: T) -> Vector3<T> {
        match self.extrapolation {
            Extrapolation::Hold => k_end,
            Extrapolation::TaperToTip => {
                let span = tip - s_end;
                if span.abs() <= T::zero() {
                    return k_end;
                }
                let w = ((tip - s) / span).clamp(T::zero(), T::one());
                k_end * w
            }
        }
    }
}

/// Which half wing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    Right,
    Left,
}

impl Side {
    fn sign<T: Real>(self) -> T {
        match self {
            Side::Right => T::one(),
            Side::Left => -T::one(),
        }
    }
}

/// Integrate C' = −K~C, r' = C^T e1 over [s_a, s_b] (signed, either direction) with the
/// curvature `k_at(s)`, using `n` exact-exponential sub-steps with K frozen at each sub-step's
/// midpoint.
fn integrate_interval<T: Real>(
    c: &mut Matrix3<T>,
    r: &mut Vector3<T>,
    s_a: T,
    s_b: T,
    k_at: impl Fn(T) -> Vector3<T>,
    n: usize,
) {
    let n = n.clamp(1, MAX_SUBSTEPS);
    let nf = T::cast_f64(n as f64);
    let h = (s_b - s_a) / nf;
    if h == T::zero() {
        return;
    }
    for i in 0..n {
        let k = k_at(s_a + h * (T::cast_f64(i as f64) + T::cast_f64(0.5)));
        let phi = k * h;
        *r += c.transpose() * (left_jacobian_so3(&phi) * Vector3::new(h, T::zero(), T::zero()));
        *c = exp_so3(&(-phi)) * *c;
    }
}

/// Reconstruct the node shape from a prepared curvature profile (pure function of geometry and
/// profile; the physics of the estimator).
pub fn reconstruct<T: Real, const NS: usize, const NN: usize>(
    geometry: &WingGeometry<T, NS, NN>,
    profile: &CurvatureProfile<T, NS>,
    out: &mut NodeShape<T, NN>,
) {
    out.node_count = geometry.node_count.min(NN);
    // Nodes at the root itself.
    for ((s, r), c) in geometry
        .nodes()
        .iter()
        .zip(out.position_r_m.iter_mut())
        .zip(out.c_br.iter_mut())
    {
        if *s == T::zero() {
            *r = Vector3::zeros();
            *c = Matrix3::identity();
        }
    }
    half_pass(geometry, profile, out, Side::Right);
    half_pass(geometry, profile, out, Side::Left);
}

/// Outward distance of the `k`-th valid station (outward order) of `side`, if any.
fn station_u<T: Real, const NS: usize>(
    profile: &CurvatureProfile<T, NS>,
    side: Side,
    k: usize,
) -> Option<T> {
    let s = profile.s_m.get(..profile.count)?;
    match side {
        Side::Right => s.iter().filter(|&&x| x > T::zero()).nth(k).copied(),
        Side::Left => s
            .iter()
            .rev()
            .filter(|&&x| x < T::zero())
            .nth(k)
            .map(|&x| -x),
    }
}

fn half_pass<T: Real, const NS: usize, const NN: usize>(
    geometry: &WingGeometry<T, NS, NN>,
    profile: &CurvatureProfile<T, NS>,
    out: &mut NodeShape<T, NN>,
    side: Side,
) {
    let half = match side {
        Side::Right => &geometry.right,
        Side::Left => &geometry.left,
    };
    let sigma: T = side.sign();
    let kinks = half.active_kinks();
    let mut c = Matrix3::<T>::identity();
    let mut r = Vector3::<T>::zeros();
    let mut u = T::zero();
    let mut kink_i = 0usize;
    let mut station_i = 0usize;
    // Kinks at the root itself apply before anything else.
    for k in kinks {
        if k.abs_arc_length_m <= T::zero() {
            c = c2(-sigma * k.dihedral_rad) * c;
            kink_i += 1;
        }
    }
    let mut next_station = station_u(profile, side, station_i);
    let nodes = geometry
        .nodes()
        .iter()
        .zip(out.position_r_m.iter_mut().zip(out.c_br.iter_mut()));
    // Visit this half's nodes in outward order.
    let mut visit = |s_node: T, r_out: &mut Vector3<T>, c_out: &mut Matrix3<T>| {
        let u_node = s_node * sigma;
        // Bounded: every pass either finishes the node or consumes a station or a kink.
        for _ in 0..(NS + MAX_KINKS_PER_HALF + 2) {
            let u_kink = kinks.get(kink_i).map(|k| k.abs_arc_length_m);
            let mut target = u_node;
            if let Some(uk) = u_kink
                && uk < target
            {
                target = uk;
            }
            if let Some(us) = next_station
                && us < target
            {
                target = us;
            }
            if target > u {
                let k0 = half.k0(kink_i);
                let (s_a, s_b) = (u * sigma, target * sigma);
                match profile.interpolation {
                    Interpolation::Linear => {
                        // K is linear on the interval: interpolate its end values.
                        let k_a = k0 + profile.at(s_a);
                        let k_b = k0 + profile.at(s_b);
                        let k_at = |s: T| k_a + (k_b - k_a) * ((s - s_a) / (s_b - s_a));
                        integrate_interval(&mut c, &mut r, s_a, s_b, k_at, geometry.substeps);
                    }
                    Interpolation::CubicHermite => {
                        let k_at = |s: T| k0 + profile.at(s);
                        integrate_interval(&mut c, &mut r, s_a, s_b, k_at, geometry.substeps);
                    }
                }
                u = target;
            }
            if let Some(us) = next_station
                && us <= u
            {
                station_i += 1;
                next_station = station_u(profile, side, station_i);
            }
            if let (Some(uk), Some(k)) = (u_kink, kinks.get(kink_i))
                && uk <= u
                && uk < u_node
            {
                c = c2(-sigma * k.dihedral_rad) * c;
                kink_i += 1;
                continue;
            }
            if u >= u_node {
                break;
            }
        }
        *r_out = r;
        *c_out = c;
    };
    match side {
        Side::Right => {
            for (s, (r_out, c_out)) in nodes {
                if *s > T::zero() {
                    visit(*s, r_out, c_out);
                }
            }
        }
        Side::Left => {
            for (s, (r_out, c_out)) in nodes.rev() {
                if *s < T::zero() {
                    visit(*s, r_out, c_out);
                }
            }
        }
    }
}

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
    pub(crate) fn blank() -> Self {
        let half = HalfWing::straight_with_kinks(T::one(), &[]);
        Self {
            geometry: WingGeometry {
                right: half,
                left: half,
                node_count: 0,
                station_count: 0,
                node_arc_length_m: [T::zero(); NN],
                station_arc_length_m: [T::zero(); NS],
                extrapolation: Extrapolation::TaperToTip,
                interpolation: Interpolation::Linear,
                substeps: 1,
                rate_filter_time_constant_s: T::zero(),
            },
            profile: CurvatureProfile::default(),
            shape: NodeShape::zeroed(),
            previous: NodeShape::zeroed(),
            undeformed: NodeShape::zeroed(),
            velocity_rel_r_m_s: [Vector3::zeros(); NN],
            omega_rel_r_rad_s: [Vector3::zeros(); NN],
            updates: 0,
            status: ShapeStatus::default(),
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

/// Why a [`hal::StrainArray`] could not be mapped onto a geometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StrainMappingError {
    /// `station_count` differs from the geometry's.
    CountMismatch,
    /// A station's arc length differs from the geometry's by more than 1 mm.
    ArcLengthMismatch,
}

/// Map one [`hal::StrainArray`] (f32 wire data) onto the stations of a geometry: fills the
/// curvatures and validity flags of the stations in use (`station_valid` bit j; a station is also invalid if the
/// frame-level `strain_channel_valid` is false). The station layout must match the geometry (count
/// and arc lengths within 1 mm); otherwise every station is marked invalid and the mismatch is
/// returned, so [`ShapeEstimator::update`] then holds the previous shape.
pub fn stations_from_hal<T: Real, const NS: usize, const NN: usize>(
    geometry: &WingGeometry<T, NS, NN>,
    strain: &hal::StrainArray,
    strain_channel_valid: bool,
    kappa_b_per_m: &mut [Vector3<T>; NS],
    valid: &mut [bool; NS],
) -> Result<(), StrainMappingError> {
    *valid = [false; NS];
    let n = geometry.station_count;
    if usize::try_from(strain.station_count).ok() != Some(n) || n > hal::MAX_STRAIN_STATIONS {
        return Err(StrainMappingError::CountMismatch);
    }
    let tol = T::cast_f64(1.0e-3);
    if geometry
        .stations()
        .iter()
        .zip(strain.arc_length_m.iter())
        .any(|(g, h)| (*g - T::cast_f32(*h)).abs() > tol)
    {
        return Err(StrainMappingError::ArcLengthMismatch);
    }
    for (j, ((k, v), src)) in kappa_b_per_m
        .iter_mut()
        .zip(valid.iter_mut())
        .zip(strain.curvature_b_per_m.iter())
        .take(n)
        .enumerate()
    {
        let [a, b, c] = *src;
        *k = Vector3::new(T::cast_f32(a), T::cast_f32(b), T::cast_f32(c));
        let bit = u32::try_from(j)
            .ok()
            .and_then(|j| 1u64.checked_shl(j))
            .unwrap_or(0);
        *v = strain_channel_valid && (strain.station_valid & bit) != 0;
    }
    Ok(())
}
