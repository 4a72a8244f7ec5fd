//! Park–Deyst–How L1 lateral guidance (paper Eq. 16) and the altitude law (Eq. 17).
//!
//! Implements the nonlinear path-following law of Park, Deyst & How (AIAA 2004-4900; JGCD 30(6),
//! 2007) as used in §III.C.1 of Raghavan & Patil (JGCD 33(1), 2010), reference §3:
//!
//! * **Reference point**: where the circle of radius `L1` around the vehicle (horizontal X-Y plane)
//!   meets the desired path *ahead* — "ahead" meaning in the direction of travel along the path.
//! * **eta**: signed angle from the ground-velocity vector to the line of sight (LOS) to that point,
//!   positive when the LOS lies to the **right** of the ground track (clockwise seen from above).
//! * **Lateral demand** (Eq. 16): `a_l^d = 2 V_g^2 sin(eta) / L1`, normal to the ground velocity,
//!   positive toward the right of the track, i.e. along axis 1 of the V frame
//!   (`C^{VI} = C3(-chi)`, axis 2 along the ground velocity, axis 3 up, axis 1 = 2 x 3). This is
//!   the paper's `^V a^d = (a_l^d, 0, 0)`. A positive demand turns the vehicle right, which
//!   increases `chi = atan2(V_X, V_Y)` at the rate `a_l^d / V_g`.
//! * **Altitude law** (Eq. 17): `gamma_c = (h_c - h) / L_h`, saturated to `±gamma_max`.
//!
//! Paths: [`Line`] (infinite, directed), [`Circle`] (clockwise or counter-clockwise seen from
//! above) and [`Polyline`] (fixed capacity `N` waypoints with leg switching). When no reference
//! point exists the output [`GuidanceStatus`] says so and a documented fallback aim point is used
//! (see `docs/theory/controller.md, Part B`):
//!
//! * farther than `L1` from the path ([`GuidanceStatus::NoReferencePointBeyondL1`]): aim at the
//!   closest point of the path;
//! * the `L1` circle encloses the whole commanded circle (near the centre of a circle with
//!   `L1/2 <= R < L1`; [`GuidanceStatus::NoReferencePointPathInsideL1`]): aim at the far point
//!   of the circle, on the line through the vehicle and the centre;
//! * circles with `R < L1/2` (the minimum radius of the law: on the path the `L1` circle would
//!   enclose them) are flown with `L1_eff = R` and reported as
//!   [`GuidanceStatus::CircleBelowMinimumRadius`] (a "far point" fallback there would leave an
//!   undamped radial oscillation about radius `L1/2`).
//!
//! Inside small circles (`R ≲ 1.1 L1`) the saturated law has a wrong-way limit cycle; the
//! stateful [`L1Guidance`] detects a net full wrong-way orbit with its [`WrongWayMonitor`] and
//! breaks it ([`GuidanceStatus::WrongWayEscape`]); the stateless [`guide_circle`] does not.
//!
//! Both fallback aim points coincide with the (double) intersection point at the boundary of
//! their region, so the demand is continuous when the reference point appears or disappears. In
//! every case `eta` is saturated to `±90°` inside `sin` (`sin` of a larger angle would *reduce*
//! the demand while the vehicle points away from the aim point and has an unstable equilibrium
//! at 180°); the output flags when this happened.
//!
//! Everything is allocation-free, panic-free, loop-bounded and generic over [`Real`]; non-finite
//! or out-of-range inputs give finite neutral outputs and [`GuidanceStatus::InvalidInput`].

use hal::{PathKind, PathSpec};
use nalgebra::{Vector2, Vector3};

use crate::FNorm;
use crate::Real;

/// Largest accepted magnitude of any position coordinate, path coordinate, radius or altitude
/// (m). Larger values (≈ 2.5 Earth circumferences) are rejected as corrupt; the bound also keeps
/// every intermediate product finite in `f32`.
pub const MAX_ABS_POSITION_M: f64 = 1.0e8;

/// Largest accepted magnitude of any velocity component (m/s); larger values are rejected as
/// corrupt.
pub const MAX_ABS_VELOCITY_M_S: f64 = 1.0e4;

/// Largest accepted `L1` and `L_h` (m).
pub const MAX_LOOKAHEAD_M: f64 = 1.0e7;

/// Tunable parameters of the guidance laws (paper §III.C.1 and §IV.B; seed values in
/// [`GuidanceConfig::seed`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceConfig<T: Real> {
    /// Lateral look-ahead distance `L1` (m), Eq. 16; must be in `(0, MAX_LOOKAHEAD_M]`. Sets the
    /// straight-line natural frequency `omega_n = sqrt(2) V / L1` and the smallest trackable
    /// circle radius `L1 / 2`.
    pub l1_m: T,
    /// Vertical look-ahead distance `L_h` (m), Eq. 17; must be in `(0, MAX_LOOKAHEAD_M]`. The
    /// altitude response is first order with time constant `L_h / V`.
    pub lh_m: T,
    /// Saturation of the commanded flight-path angle, `|gamma_c| <= gamma_max_rad`; must be in
    /// `(0, pi/2]`. Keeps the climb demand within what thrust can deliver for large altitude
    /// steps (Eq. 17 itself is unbounded).
    pub gamma_max_rad: T,
    /// Ground speed (m/s) below which the track direction `chi` and therefore `eta` are
    /// considered undefined: the lateral demand is set to zero and the status is
    /// [`GuidanceStatus::LowGroundSpeed`]. Must be finite and `>= 0`.
    pub min_ground_speed_m_s: T,
}

impl<T: Real> GuidanceConfig<T> {
    /// The seed paper's values: `L1 = L_h = 1219 m` (100-s time scales at `V = 12.19 m/s`),
    /// with `gamma_max = 0.2 rad` and `min_ground_speed = 1 m/s` (project choices; the seed never
    /// commands more than 0.01 rad and flies at 12.19 m/s).
    pub fn seed() -> Self {
        Self {
            l1_m: T::cast_f64(1219.0),
            lh_m: T::cast_f64(1219.0),
            gamma_max_rad: T::cast_f64(0.2),
            min_ground_speed_m_s: T::cast_f64(1.0),
        }
    }

    /// True if every field is finite and within its documented range.
    pub fn is_valid(&self) -> bool {
        let max_l = T::cast_f64(MAX_LOOKAHEAD_M);
        let zero = T::zero();
        self.l1_m.is_finite_real()
            && self.lh_m.is_finite_real()
            && self.gamma_max_rad.is_finite_real()
            && self.min_ground_speed_m_s.is_finite_real()
            && self.l1_m > zero
            && self.l1_m <= max_l
            && self.lh_m > zero
            && self.lh_m <= max_l
            && self.gamma_max_rad > zero
            && self.gamma_max_rad <= T::frac_pi_2()
            && self.min_ground_speed_m_s >= zero
    }
}

/// Why a path could not be constructed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathError {
    /// A coordinate, direction or radius is NaN, infinite, or larger than [`MAX_ABS_POSITION_M`].
    NonFinite,
    /// A line direction is (numerically) zero, or two consecutive points coincide.
    DegenerateDirection,
    /// A circle radius is not strictly positive.
    NonPositiveRadius,
    /// A polyline needs at least 2 points (3 if closed) and at most `N`.
    BadPointCount,
}

/// Sense of travel around a [`Circle`], seen from above (Z up): the message contract's type
/// (`hal::TurnDirection`), re-exported. `Clockwise` = right turns, centre on the vehicle's right
/// (a circle centred at `(R, 0)` entered at the origin flying `+Y`); `CounterClockwise` = left.
pub use hal::TurnDirection;

/// An infinite straight ground path through a point with a unit direction (X-Y plane).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line<T: Real> {
    point_i_m: Vector2<T>,
    direction_i: Vector2<T>,
}

impl<T: Real> Line<T> {
    /// Line through `point_i_m` (X, Y in m) travelled along `direction_i` (any length > 0; it is
    /// normalised). Errors on non-finite/huge input or a zero direction.
    pub fn through_point(
        point_i_m: Vector2<T>,
        direction_i: Vector2<T>,
    ) -> Result<Self, PathError> {
        if !finite_in_range2(&point_i_m, T::cast_f64(MAX_ABS_POSITION_M))
            || !finite_in_range2(&direction_i, T::cast_f64(MAX_ABS_POSITION_M))
        {
            return Err(PathError::NonFinite);
        }
        let u = unit_or_none(direction_i).ok_or(PathError::DegenerateDirection)?;
        Ok(Self {
            point_i_m,
            direction_i: u,
        })
    }

    /// Infinite line through `from_i_m` and `to_i_m`, travelled from the first toward the second.
    pub fn through_points(from_i_m: Vector2<T>, to_i_m: Vector2<T>) -> Result<Self, PathError> {
        if !finite_in_range2(&from_i_m, T::cast_f64(MAX_ABS_POSITION_M))
            || !finite_in_range2(&to_i_m, T::cast_f64(MAX_ABS_POSITION_M))
        {
            return Err(PathError::NonFinite);
        }
        Self::through_point(from_i_m, to_i_m - from_i_m)
    }

    /// A point on the line (m).
    pub fn point_i_m(&self) -> Vector2<T> {
        self.point_i_m
    }

    /// Unit direction of travel.
    pub fn direction_i(&self) -> Vector2<T> {
        self.direction_i
    }
}

/// A circular ground path (X-Y plane).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle<T: Real> {
    centre_i_m: Vector2<T>,
    radius_m: T,
    turn: TurnDirection,
}

impl<T: Real> Circle<T> {
    /// Circle of `radius_m > 0` around `centre_i_m`, travelled in the sense `turn`.
    pub fn new(
        centre_i_m: Vector2<T>,
        radius_m: T,
        turn: TurnDirection,
    ) -> Result<Self, PathError> {
        let max = T::cast_f64(MAX_ABS_POSITION_M);
        if !finite_in_range2(&centre_i_m, max) || !radius_m.is_finite_real() || radius_m > max {
            return Err(PathError::NonFinite);
        }
        if radius_m <= T::zero() {
            return Err(PathError::NonPositiveRadius);
        }
        Ok(Self {
            centre_i_m,
            radius_m,
            turn,
        })
    }

    /// Centre (m).
    pub fn centre_i_m(&self) -> Vector2<T> {
        self.centre_i_m
    }

    /// Radius `R_c` (m).
    pub fn radius_m(&self) -> T {
        self.radius_m
    }

    /// Sense of travel.
    pub fn turn(&self) -> TurnDirection {
        self.turn
    }
}

/// A waypoint polyline of at most `N` points, with the active-leg state for switching.
///
/// Leg `k` runs from point `k` to point `k + 1` (and, if `closed`, the last leg from the last
/// point back to point 0; the leg index then wraps). Each leg is guided as the infinite [`Line`]
/// through its start point along the leg direction.
///
/// **Switching rule** (checked before guiding, at most `N` switches per update): leave leg `k`
/// for leg `k + 1` when either
/// 1. the vehicle is within `L1` of the leg's end waypoint `w`: the forward intersection of the
///    `L1` circle with leg `k` has passed `w`, and the forward intersection with the next leg
///    then exists and lies on that leg (between `w` and beyond), so the reference point moves
///    continuously from one leg to the next and the corner is cut smoothly; or
/// 2. the vehicle has crossed the bisector plane at `w`: `(p - w) . (u_k + u_{k+1}) > 0`
///    (`u` unit leg directions; `u_k` alone for a 180° reversal). This catches a vehicle that
///    passes a waypoint farther than `L1` away (e.g. while still capturing the path).
///
/// On the last leg of an open polyline there is no switching: the vehicle keeps following the
/// infinite extension of the last leg. Legs shorter than `L1` may be activated and left in the
/// same update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polyline<T: Real, const N: usize> {
    points_i_m: [Vector2<T>; N],
    len: usize,
    closed: bool,
    active_leg: usize,
}

impl<T: Real, const N: usize> Polyline<T, N> {
    /// Polyline through `points_i_m` (2..=N points, 3..=N if `closed`; consecutive points,
    /// including last-to-first when closed, must differ). The active leg starts at 0.
    pub fn new(points_i_m: &[Vector2<T>], closed: bool) -> Result<Self, PathError> {
        let n = points_i_m.len();
        let min = if closed { 3 } else { 2 };
        if n < min || n > N {
            return Err(PathError::BadPointCount);
        }
        let max = T::cast_f64(MAX_ABS_POSITION_M);
        let mut storage = [Vector2::zeros(); N];
        for (dst, src) in storage.iter_mut().zip(points_i_m.iter()) {
            if !finite_in_range2(src, max) {
                return Err(PathError::NonFinite);
            }
            *dst = *src;
        }
        let out = Self {
            points_i_m: storage,
            len: n,
            closed,
            active_leg: 0,
        };
        for k in 0..out.leg_count() {
            let (a, b) = out.leg_ends(k);
            unit_or_none(b - a).ok_or(PathError::DegenerateDirection)?;
        }
        Ok(out)
    }

    /// Number of stored points.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True if the polyline has no points (never true for a constructed polyline).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of legs: `len - 1` if open, `len` if closed.
    pub fn leg_count(&self) -> usize {
        if self.closed {
            self.len
        } else {
            self.len.saturating_sub(1)
        }
    }

    /// Index of the active leg (0-based).
    pub fn active_leg(&self) -> usize {
        self.active_leg
    }

    /// Force the active leg (clamped to the last leg).
    pub fn set_active_leg(&mut self, leg: usize) {
        self.active_leg = leg.min(self.leg_count().saturating_sub(1));
    }

    /// True if the active leg is the last leg of an open polyline (no further switching).
    pub fn on_last_leg(&self) -> bool {
        !self.closed && self.active_leg + 1 >= self.leg_count()
    }

    /// Start and end waypoint of leg `k` (m).
    fn leg_ends(&self, k: usize) -> (Vector2<T>, Vector2<T>) {
        let a = self.point(k);
        let j = if k + 1 >= self.len { 0 } else { k + 1 };
        (a, self.point(j))
    }

    fn point(&self, k: usize) -> Vector2<T> {
        self.points_i_m
            .get(k)
            .copied()
            .unwrap_or_else(Vector2::zeros)
    }

    fn next_leg(&self, k: usize) -> usize {
        if k + 1 >= self.leg_count() { 0 } else { k + 1 }
    }

    /// The active leg as an infinite directed line (construction guarantees it is valid).
    fn active_line(&self) -> Line<T> {
        let (a, b) = self.leg_ends(self.active_leg);
        Line {
            point_i_m: a,
            direction_i: unit_or_none(b - a).unwrap_or_else(|| Vector2::new(T::zero(), T::one())),
        }
    }

    /// Apply the switching rule (type doc) for a vehicle at horizontal position `p`.
    fn advance(&mut self, p: &Vector2<T>, l1: T) {
        for _ in 0..N {
            if self.on_last_leg() {
                return;
            }
            let k = self.active_leg;
            let (a, w) = self.leg_ends(k);
            let (_, c) = self.leg_ends(self.next_leg(k));
            let u_k = unit_or_none(w - a).unwrap_or_else(|| Vector2::new(T::zero(), T::one()));
            let u_n = unit_or_none(c - w).unwrap_or(u_k);
            let normal = unit_or_none(u_k + u_n).unwrap_or(u_k);
            let rel = p - w;
            let within_l1 = rel.fnorm() <= l1;
            let past_bisector = rel.dot(&normal) > T::zero();
            if within_l1 || past_bisector {
                self.active_leg = self.next_leg(k);
            } else {
                return;
            }
        }
    }

    /// Switch legs if due (rule in the type doc), then guide along the active leg; the output's
    /// `leg_index` is the active leg after switching.
    pub fn guide(
        &mut self,
        config: &GuidanceConfig<T>,
        position_i_m: &Vector3<T>,
        velocity_i_m_s: &Vector3<T>,
        h_c_m: T,
    ) -> GuidanceOutput<T> {
        if inputs_valid(config, position_i_m, velocity_i_m_s) {
            self.advance(&horizontal(position_i_m), config.l1_m);
        }
        let line = self.active_line();
        let mut out = guide_line(config, &line, position_i_m, velocity_i_m_s, h_c_m);
        out.leg_index = self.active_leg;
        out
    }
}

/// Any of the supported paths; `N` is the polyline capacity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Path<T: Real, const N: usize> {
    /// Infinite directed straight line.
    Line(Line<T>),
    /// Circle with a sense of travel.
    Circle(Circle<T>),
    /// Waypoint polyline with switching state.
    Polyline(Polyline<T, N>),
}

impl<T: Real, const N: usize> Path<T, N> {
    /// Build a path from the message contract's [`PathSpec`] (`hal::messages`): `Line` through
    /// `points_i_m[0]` toward `points_i_m[1]`; `Circle` centred at `points_i_m[0]` with
    /// `radius_m` and `turn`; `Waypoints` as an open [`Polyline`] of `point_count` points
    /// (active leg 0). Errors as the constructors, plus [`PathError::BadPointCount`] if
    /// `point_count` is too small, larger than the message array or than `N`.
    pub fn from_spec(spec: &PathSpec) -> Result<Self, PathError> {
        let pt = |k: usize| -> Result<Vector2<T>, PathError> {
            let [x, y] = spec
                .points_i_m
                .get(k)
                .copied()
                .ok_or(PathError::BadPointCount)?;
            Ok(Vector2::new(T::cast_f64(x), T::cast_f64(y)))
        };
        let count = usize::try_from(spec.point_count).map_err(|_| PathError::BadPointCount)?;
        match spec.kind {
            PathKind::Line => Ok(Self::Line(Line::through_points(pt(0)?, pt(1)?)?)),
            PathKind::Circle => Ok(Self::Circle(Circle::new(
                pt(0)?,
                T::cast_f64(spec.radius_m),
                spec.turn,
            )?)),
            PathKind::Waypoints => {
                if count < 2 || count > N || count > spec.points_i_m.len() {
                    return Err(PathError::BadPointCount);
                }
                let mut pts = [Vector2::zeros(); N];
                for (k, dst) in pts.iter_mut().enumerate().take(count) {
                    *dst = pt(k)?;
                }
                let used = pts.get(..count).ok_or(PathError::BadPointCount)?;
                Ok(Self::Polyline(Polyline::new(used, false)?))
            }
        }
    }
}

/// Outcome of one guidance evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GuidanceStatus {
    /// The `L1` circle meets the path ahead; Eq. 16 applied as published.
    Tracking,
    /// No reference point: the vehicle is farther than `L1` from the path. Fallback: aim at the
    /// closest point of the path (eta saturated at ±90°), which turns the vehicle toward the path
    /// and flies it in perpendicularly until the reference point reappears.
    NoReferencePointBeyondL1,
    /// No reference point: the `L1` circle encloses the whole commanded circle
    /// (`distance to centre + R < L1`, possible only near the centre of a circle with
    /// `L1/2 <= R < L1`). Fallback: aim at the circle point beyond the centre, on the line
    /// through the vehicle and the centre (the limit of the reference point at the region's
    /// boundary); the vehicle crosses the centre region and the reference point reappears.
    NoReferencePointPathInsideL1,
    /// The commanded circle is below the law's minimum radius (`R < L1/2`): with the configured
    /// `L1` no reference point would exist on the path (the `L1` circle would enclose it).
    /// Fallback: the circle is flown with the reduced look-ahead `L1_eff = R` (reference point
    /// 60° ahead on the circle, well damped; `l1_used_m` says so). On the path the demand is
    /// still exactly `V^2/R`; whether the airframe can fly it is for the inner loops to decide.
    CircleBelowMinimumRadius,
    /// Circles through [`L1Guidance`] only: the vehicle made a net full orbit against the
    /// commanded sense (the saturated law's wrong-way limit cycle); a maximum-rate turn away
    /// from the centre is commanded until it heads the commanded way ([`WrongWayMonitor`]).
    WrongWayEscape,
    /// Ground speed below `min_ground_speed_m_s`: `chi`/`eta` undefined, lateral demand 0.
    /// Geometry (reference point, cross-track, ΔR) and `gamma_c` are still valid.
    LowGroundSpeed,
    /// Invalid configuration (see [`GuidanceConfig::is_valid`]); all outputs zero.
    InvalidConfig,
    /// Non-finite or out-of-range input ([`MAX_ABS_POSITION_M`], [`MAX_ABS_VELOCITY_M_S`]). The
    /// affected part of the output is neutral (lateral: zero demand; altitude: `gamma_c = 0`);
    /// the caller should hold its previous command or enter a failsafe.
    InvalidInput,
}

impl GuidanceStatus {
    /// True when a reference point on the path exists (Eq. 16 as published).
    pub fn has_reference_point(self) -> bool {
        matches!(
            self,
            Self::Tracking | Self::LowGroundSpeed | Self::CircleBelowMinimumRadius
        )
    }

    /// True for [`Self::InvalidConfig`] and [`Self::InvalidInput`].
    pub fn is_error(self) -> bool {
        matches!(self, Self::InvalidConfig | Self::InvalidInput)
    }
}

/// Guidance commands and diagnostics (all finite whatever the input).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceOutput<T: Real> {
    /// Demanded lateral acceleration `a_l^d` (m/s^2), Eq. 16: along V axis 1, i.e. normal to the
    /// ground velocity, positive to the right of the track.
    pub accel_lateral_m_s2: T,
    /// Geometric `eta` (rad) in `(-pi, pi]`: angle from the ground velocity to the LOS to the aim
    /// point, positive to the right. `sin` is applied to `eta` clamped to `±pi/2`.
    pub eta_rad: T,
    /// True if `|eta| > pi/2` so the clamped value was used.
    pub eta_saturated: bool,
    /// Ground-track heading `chi = atan2(V_X, V_Y)` (rad), from +Y toward +X; `C^{VI} = C3(-chi)`.
    pub chi_rad: T,
    /// Horizontal ground speed `V_g` (m/s).
    pub ground_speed_m_s: T,
    /// Commanded flight-path angle `gamma_c` (rad), Eq. 17, saturated to `±gamma_max_rad`.
    pub gamma_c_rad: T,
    /// True if `gamma_c` was saturated.
    pub gamma_saturated: bool,
    /// Aim point (X, Y) in m: the reference point, or the fallback point (see `status`).
    pub reference_point_i_m: Vector2<T>,
    /// Signed distance from the path (m), positive when the PATH is to the right (the vehicle is
    /// left of the path, looking along the path direction), so that, flying along the path, a
    /// positive value calls for a right turn (positive `a_l^d`), as in `hal::Telemetry`.
    /// Circles: `+ΔR` clockwise, `-ΔR` counter-clockwise.
    pub cross_track_m: T,
    /// Circles: `ΔR = R(t) - R_c` (m), distance from the centre minus the radius; 0 otherwise.
    pub delta_r_m: T,
    /// Look-ahead distance actually used in Eq. 16 (m): `config.l1_m`, or the circle radius for a
    /// circle below the minimum radius ([`GuidanceStatus::CircleBelowMinimumRadius`]); 0 when
    /// the lateral output is invalid.
    pub l1_used_m: T,
    /// Active polyline leg (0 for lines and circles).
    pub leg_index: usize,
    /// What happened.
    pub status: GuidanceStatus,
}

impl<T: Real> GuidanceOutput<T> {
    fn neutral(status: GuidanceStatus) -> Self {
        Self {
            accel_lateral_m_s2: T::zero(),
            eta_rad: T::zero(),
            eta_saturated: false,
            chi_rad: T::zero(),
            ground_speed_m_s: T::zero(),
            gamma_c_rad: T::zero(),
            gamma_saturated: false,
            reference_point_i_m: Vector2::zeros(),
            cross_track_m: T::zero(),
            delta_r_m: T::zero(),
            l1_used_m: T::zero(),
            leg_index: 0,
            status,
        }
    }

    /// The demand in V-frame components, `^V a^d = (a_l^d, 0, 0)` (m/s^2), as fed to paper
    /// Eq. 19 through `C^{MV}` (Eq. 20).
    pub fn accel_v_m_s2(&self) -> Vector3<T> {
        Vector3::new(self.accel_lateral_m_s2, T::zero(), T::zero())
    }

    /// The demand in inertial components, `C^{IV} ^V a^d = a (cos chi, -sin chi, 0)` (m/s^2).
    pub fn accel_i_m_s2(&self) -> Vector3<T> {
        let (s, c) = self.chi_rad.fsin_cos();
        Vector3::new(
            self.accel_lateral_m_s2 * c,
            -self.accel_lateral_m_s2 * s,
            T::zero(),
        )
    }
}

/// Stateful guidance: configuration plus path (the polyline keeps its active leg) plus, for
/// circles, the wrong-way orbit monitor ([`WrongWayMonitor`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct L1Guidance<T: Real, const N: usize> {
    /// Laws' parameters.
    pub config: GuidanceConfig<T>,
    /// Commanded ground path. Prefer [`L1Guidance::set_path`] to change it (resets the monitor).
    pub path: Path<T, N>,
    monitor: WrongWayMonitor<T>,
}

impl<T: Real, const N: usize> L1Guidance<T, N> {
    /// Bundle a configuration and a path.
    pub fn new(config: GuidanceConfig<T>, path: Path<T, N>) -> Self {
        Self {
            config,
            path,
            monitor: WrongWayMonitor::default(),
        }
    }

    /// Replace the path (a new mission) and reset the circle monitor.
    pub fn set_path(&mut self, path: Path<T, N>) {
        self.path = path;
        self.monitor = WrongWayMonitor::default();
    }

    /// The circle monitor's state (diagnostics).
    pub fn monitor(&self) -> &WrongWayMonitor<T> {
        &self.monitor
    }

    /// One guidance step for a vehicle at `position_i_m` (X, Y, h = Z in m) with inertial (ground)
    /// velocity `velocity_i_m_s` (only X, Y used), commanded altitude `h_c_m`. Circles go through
    /// [`guide_circle`] and then the [`WrongWayMonitor`].
    pub fn update(
        &mut self,
        position_i_m: &Vector3<T>,
        velocity_i_m_s: &Vector3<T>,
        h_c_m: T,
    ) -> GuidanceOutput<T> {
        match &mut self.path {
            Path::Line(l) => guide_line(&self.config, l, position_i_m, velocity_i_m_s, h_c_m),
            Path::Circle(c) => {
                let out = guide_circle(&self.config, c, position_i_m, velocity_i_m_s, h_c_m);
                self.monitor.apply(c, position_i_m, velocity_i_m_s, out)
            }
            Path::Polyline(p) => p.guide(&self.config, position_i_m, velocity_i_m_s, h_c_m),
        }
    }
}

/// Detects and breaks the wrong-way limit cycle of the saturated L1 law on circles.
///
/// Inside a circle with `R` up to about `1.1 L1` (and, intermittently saturated, down to `L1/2`),
/// a vehicle flying against the commanded sense can circle forever: the reference point stays
/// behind it, `eta` clamps to ±90° toward the centre side, and the maximum demand `2V^2/L1` keeps
/// it on a wrong-way orbit (see `docs/theory/controller.md, Part B` §8). The monitor accumulates
/// the vehicle's bearing around the centre, signed positive in the commanded sense, as a deficit
/// `w = min(0, w + Δθ)`. When the vehicle has made a net full orbit the wrong way (`w < -2π`)
/// it commands a maximum-rate turn away from the centre (`±2V^2/L1_used`, status
/// [`GuidanceStatus::WrongWayEscape`]) until the ground velocity has a positive component along
/// the commanded tangent; then the normal law resumes and `w` restarts from 0. A vehicle flying
/// the commanded sense never accumulates a deficit, so the monitor never acts on it. Not applied
/// on invalid input, at low ground speed, or within `R sqrt(eps)` of the centre.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WrongWayMonitor<T: Real> {
    prev_bearing_rad: Option<T>,
    deficit_rad: T,
    escaping: bool,
}

impl<T: Real> WrongWayMonitor<T> {
    /// Accumulated wrong-way bearing (rad, `<= 0`).
    pub fn deficit_rad(&self) -> T {
        self.deficit_rad
    }

    /// True while the escape turn is commanded.
    pub fn escaping(&self) -> bool {
        self.escaping
    }

    /// Update with the vehicle state and possibly override the circle guidance output.
    fn apply(
        &mut self,
        circle: &Circle<T>,
        position_i_m: &Vector3<T>,
        velocity_i_m_s: &Vector3<T>,
        mut out: GuidanceOutput<T>,
    ) -> GuidanceOutput<T> {
        if out.status.is_error() {
            return out;
        }
        let rel = horizontal(position_i_m) - circle.centre_i_m;
        let dist = rel.fnorm();
        if dist <= circle.radius_m * T::default_epsilon().fsqrt() {
            self.prev_bearing_rad = None;
            return out;
        }
        let e = rel / dist;
        let bearing = e.y.fatan2(e.x);
        let sense = match circle.turn {
            TurnDirection::CounterClockwise => T::one(),
            TurnDirection::Clockwise => -T::one(),
        };
        if let Some(prev) = self.prev_bearing_rad {
            let d = bearing - prev;
            let (sd, cd) = d.fsin_cos();
            let d = sd.fatan2(cd);
            let w = self.deficit_rad + sense * d;
            self.deficit_rad = if w < T::zero() { w } else { T::zero() };
        }
        self.prev_bearing_rad = Some(bearing);
        if out.status == GuidanceStatus::LowGroundSpeed {
            return out;
        }
        if self.deficit_rad < -T::two_pi() {
            self.escaping = true;
        }
        let v = horizontal(velocity_i_m_s);
        let t_cmd = Vector2::new(-e.y, e.x) * sense;
        if self.escaping && v.dot(&t_cmd) > T::zero() {
            self.escaping = false;
            self.deficit_rad = T::zero();
        }
        if self.escaping {
            let vg = out.ground_speed_m_s;
            let n = right_normal(&(v / vg));
            let outward = if e.dot(&n) >= T::zero() {
                T::one()
            } else {
                -T::one()
            };
            out.accel_lateral_m_s2 = outward * T::cast_f64(2.0) * vg * vg / out.l1_used_m;
            out.status = GuidanceStatus::WrongWayEscape;
        }
        out
    }
}

/// Altitude law, paper Eq. 17: `gamma_c = (h_c - h) / L_h` clamped to `±gamma_max`.
/// Returns `(gamma_c, saturated)`. With `h_dot = V sin(gamma_c)` and small angles the altitude
/// error decays as `exp(-V t / L_h)`. Non-finite or out-of-range altitudes or an invalid config
/// give `(0, false)`; use [`altitude_inputs_valid`] to tell.
pub fn altitude_command<T: Real>(config: &GuidanceConfig<T>, h_c_m: T, h_m: T) -> (T, bool) {
    if !config.is_valid() || !altitude_inputs_valid(h_c_m, h_m) {
        return (T::zero(), false);
    }
    let gamma = (h_c_m - h_m) / config.lh_m;
    let g = clamp(gamma, -config.gamma_max_rad, config.gamma_max_rad);
    (g, g != gamma)
}

/// True if both altitudes are finite and within `±MAX_ABS_POSITION_M`.
pub fn altitude_inputs_valid<T: Real>(h_c_m: T, h_m: T) -> bool {
    let max = T::cast_f64(MAX_ABS_POSITION_M);
    h_c_m.is_finite_real() && h_m.is_finite_real() && h_c_m.abs() <= max && h_m.abs() <= max
}

/// L1 guidance along an infinite directed line (stateless), plus the altitude law.
///
/// With `d` the vehicle's signed offset (positive right of the path; `cross_track_m = -d`) and
/// `s` the vehicle's
/// along-track coordinate, the reference point is at along-track `s + sqrt(L1^2 - d^2)` when
/// `|d| <= L1`; otherwise the fallback aims at the foot of the perpendicular (`s`), which is the
/// limit of the reference point at `|d| = L1`.
pub fn guide_line<T: Real>(
    config: &GuidanceConfig<T>,
    line: &Line<T>,
    position_i_m: &Vector3<T>,
    velocity_i_m_s: &Vector3<T>,
    h_c_m: T,
) -> GuidanceOutput<T> {
    if !config.is_valid() {
        return GuidanceOutput::neutral(GuidanceStatus::InvalidConfig);
    }
    if !inputs_valid(config, position_i_m, velocity_i_m_s) {
        return with_altitude(config, invalid_lateral(), position_i_m, h_c_m);
    }
    let p = horizontal(position_i_m);
    let u = line.direction_i;
    let n = right_normal(&u);
    let rel = p - line.point_i_m;
    let d = rel.dot(&n);
    let l1 = config.l1_m;
    let ad = d.abs();
    // LOS in relative coordinates (precision far from `point_i_m`): p = p0 + s u + d n.
    let (los, found) = if ad <= l1 {
        let ahead = ((l1 - ad) * (l1 + ad)).fsqrt();
        (u * ahead - n * d, GuidanceStatus::Tracking)
    } else {
        (-n * d, GuidanceStatus::NoReferencePointBeyondL1)
    };
    let geom = Geometry {
        los,
        found,
        cross_track_m: -d,
        delta_r_m: T::zero(),
        l1_m: l1,
    };
    finish(config, &geom, position_i_m, velocity_i_m_s, h_c_m)
}

/// L1 guidance along a circle (stateless), plus the altitude law.
///
/// With `D` the vehicle's distance from the centre, `ΔR = D - R` and the radial unit vector `e`
/// (centre to vehicle), the `L1` circle meets the path iff `|ΔR| <= L1` and `D + R >= L1`; the
/// two intersections are `c + a e ± h t` with `t` the counter-clockwise tangent,
/// `a = (D^2 + R^2 - L1^2) / (2D)` and the half chord
/// `h = sqrt((L1^2 - ΔR^2) ((D + R)^2 - L1^2)) / (2D)` (factored for precision); "ahead" is `+h`
/// counter-clockwise and `-h` clockwise. Fallbacks: see [`GuidanceStatus`]; for `R < L1/2`
/// every formula uses `L1_eff = R` instead of `L1`. At the centre
/// (`D < R sqrt(eps)`) `e` is taken along the ground velocity so that the aim point is
/// straight ahead.
pub fn guide_circle<T: Real>(
    config: &GuidanceConfig<T>,
    circle: &Circle<T>,
    position_i_m: &Vector3<T>,
    velocity_i_m_s: &Vector3<T>,
    h_c_m: T,
) -> GuidanceOutput<T> {
    if !config.is_valid() {
        return GuidanceOutput::neutral(GuidanceStatus::InvalidConfig);
    }
    if !inputs_valid(config, position_i_m, velocity_i_m_s) {
        return with_altitude(config, invalid_lateral(), position_i_m, h_c_m);
    }
    let p = horizontal(position_i_m);
    let rel = p - circle.centre_i_m;
    let dist = rel.fnorm();
    let r = circle.radius_m;
    // Circles below the law's minimum radius L1/2 (reference §3) are flown with L1_eff = R.
    let reduced = r * T::cast_f64(2.0) < config.l1_m;
    let l1 = if reduced { r } else { config.l1_m };
    let delta_r = dist - r;
    let two = T::cast_f64(2.0);
    let t_vel = unit_or_none(horizontal(velocity_i_m_s))
        .unwrap_or_else(|| Vector2::new(T::zero(), T::one()));
    let at_centre = dist <= r * T::default_epsilon().fsqrt();
    let inside_l1 = dist + r < l1;
    let beyond_l1 = delta_r.abs() > l1;
    // Sign of the "ahead" tangent: +1 counter-clockwise, -1 clockwise.
    let sense = match circle.turn {
        TurnDirection::CounterClockwise => T::one(),
        TurnDirection::Clockwise => -T::one(),
    };
    let (los, found) = if inside_l1 {
        // Far point c - R e; at the centre choose e = -t_vel (aim straight ahead).
        let e = if at_centre { -t_vel } else { rel / dist };
        (
            -e * (dist + r),
            GuidanceStatus::NoReferencePointPathInsideL1,
        )
    } else if beyond_l1 {
        // Closest point c + R e; at the centre choose e = t_vel.
        let e = if at_centre { t_vel } else { rel / dist };
        (-e * delta_r, GuidanceStatus::NoReferencePointBeyondL1)
    } else if at_centre {
        // Only reachable with R ≈ L1: every circle point is at distance L1; aim ahead.
        (t_vel * r - rel, GuidanceStatus::Tracking)
    } else {
        let e = rel / dist;
        let t_ccw = Vector2::new(-e.y, e.x);
        let q1 = (l1 - delta_r.abs()) * (l1 + delta_r.abs());
        let q2 = (dist + r - l1) * (dist + r + l1);
        let zero = T::zero();
        let half_chord = q1.max(zero).fsqrt() * q2.max(zero).fsqrt() / (two * dist);
        // a - D = ((R - D)(R + D) - L1^2) / (2D), again factored for precision.
        let radial = (-delta_r * (r + dist) - l1 * l1) / (two * dist);
        (
            e * radial + t_ccw * (half_chord * sense),
            GuidanceStatus::Tracking,
        )
    };
    let found = if reduced && found == GuidanceStatus::Tracking {
        GuidanceStatus::CircleBelowMinimumRadius
    } else {
        found
    };
    let geom = Geometry {
        los,
        found,
        cross_track_m: -delta_r * sense,
        delta_r_m: delta_r,
        l1_m: l1,
    };
    finish(config, &geom, position_i_m, velocity_i_m_s, h_c_m)
}

/// Geometric result of a path: LOS from the vehicle to the aim point and distances.
struct Geometry<T: Real> {
    los: Vector2<T>,
    found: GuidanceStatus,
    cross_track_m: T,
    delta_r_m: T,
    /// Look-ahead used (m): `config.l1_m`, or `R` for circles below the minimum radius.
    l1_m: T,
}

/// Common tail: eta, Eq. 16, chi, V_g, Eq. 17 and the final finiteness check.
fn finish<T: Real>(
    config: &GuidanceConfig<T>,
    geom: &Geometry<T>,
    position_i_m: &Vector3<T>,
    velocity_i_m_s: &Vector3<T>,
    h_c_m: T,
) -> GuidanceOutput<T> {
    let p = horizontal(position_i_m);
    let v = horizontal(velocity_i_m_s);
    let vg = v.fnorm();
    let chi = v.x.fatan2(v.y);
    let mut out = GuidanceOutput::neutral(geom.found);
    out.chi_rad = chi;
    out.ground_speed_m_s = vg;
    out.reference_point_i_m = p + geom.los;
    out.cross_track_m = geom.cross_track_m;
    out.delta_r_m = geom.delta_r_m;
    out.l1_used_m = geom.l1_m;
    if vg < config.min_ground_speed_m_s || vg <= T::zero() {
        out.status = GuidanceStatus::LowGroundSpeed;
    } else {
        let t = v / vg;
        let n = right_normal(&t);
        let eta = geom.los.dot(&n).fatan2(geom.los.dot(&t));
        let half_pi = T::frac_pi_2();
        let eta_c = clamp(eta, -half_pi, half_pi);
        out.eta_rad = eta;
        out.eta_saturated = eta_c != eta;
        out.accel_lateral_m_s2 = T::cast_f64(2.0) * vg * vg * eta_c.fsin() / geom.l1_m;
    }
    let lateral_ok = out.accel_lateral_m_s2.is_finite_real()
        && out.eta_rad.is_finite_real()
        && out.chi_rad.is_finite_real()
        && out.reference_point_i_m.x.is_finite_real()
        && out.reference_point_i_m.y.is_finite_real()
        && out.cross_track_m.is_finite_real()
        && out.delta_r_m.is_finite_real();
    let lateral = if lateral_ok { out } else { invalid_lateral() };
    with_altitude(config, lateral, position_i_m, h_c_m)
}

/// Neutral lateral output flagged invalid.
fn invalid_lateral<T: Real>() -> GuidanceOutput<T> {
    GuidanceOutput::neutral(GuidanceStatus::InvalidInput)
}

/// Fill in the altitude law; an invalid altitude input turns the status into `InvalidInput`.
fn with_altitude<T: Real>(
    config: &GuidanceConfig<T>,
    mut out: GuidanceOutput<T>,
    position_i_m: &Vector3<T>,
    h_c_m: T,
) -> GuidanceOutput<T> {
    let h = position_i_m.z;
    if altitude_inputs_valid(h_c_m, h) {
        let (g, sat) = altitude_command(config, h_c_m, h);
        out.gamma_c_rad = g;
        out.gamma_saturated = sat;
    } else {
        out.gamma_c_rad = T::zero();
        out.gamma_saturated = false;
        out.status = GuidanceStatus::InvalidInput;
    }
    out
}

/// Horizontal position/velocity inputs finite and in range (altitude checked separately).
fn inputs_valid<T: Real>(
    config: &GuidanceConfig<T>,
    position_i_m: &Vector3<T>,
    velocity_i_m_s: &Vector3<T>,
) -> bool {
    config.is_valid()
        && finite_in_range2(&horizontal(position_i_m), T::cast_f64(MAX_ABS_POSITION_M))
        && finite_in_range2(
            &horizontal(velocity_i_m_s),
            T::cast_f64(MAX_ABS_VELOCITY_M_S),
        )
}

fn horizontal<T: Real>(v: &Vector3<T>) -> Vector2<T> {
    Vector2::new(v.x, v.y)
}

/// Unit vector to the right of the horizontal direction `u` (Z up): `(u_y, -u_x)`; for the
/// ground-velocity direction this is V-frame axis 1 in inertial components.
fn right_normal<T: Real>(u: &Vector2<T>) -> Vector2<T> {
    Vector2::new(u.y, -u.x)
}

fn finite_in_range2<T: Real>(v: &Vector2<T>, max: T) -> bool {
    v.x.is_finite_real() && v.y.is_finite_real() && v.x.abs() <= max && v.y.abs() <= max
}

/// Normalised `v`, or `None` if its norm is below 1e-9 (m or unitless; "zero" for every path
/// and velocity this module handles) or non-finite.
fn unit_or_none<T: Real>(v: Vector2<T>) -> Option<Vector2<T>> {
    let n = v.fnorm();
    if n.is_finite_real() && n > T::cast_f64(1.0e-9) {
        let u = v / n;
        if u.x.is_finite_real() && u.y.is_finite_real() {
            return Some(u);
        }
    }
    None
}

/// `x` limited to `[lo, hi]` (no panic for any input, unlike `f64::clamp`).
fn clamp<T: Real>(x: T, lo: T, hi: T) -> T {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}
