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

mod altitude;
mod config;
mod l1;
mod output;
mod path;

pub use altitude::{altitude_command, altitude_inputs_valid};
pub use config::{GuidanceConfig, MAX_ABS_POSITION_M, MAX_ABS_VELOCITY_M_S, MAX_LOOKAHEAD_M};
pub use l1::{L1Guidance, WrongWayMonitor, guide_circle, guide_line};
pub use output::{GuidanceOutput, GuidanceStatus};
pub use path::{Circle, Line, Path, PathError, Polyline};

/// Sense of travel around a [`Circle`], seen from above (Z up): the message contract's type
/// (`hal::TurnDirection`), re-exported. `Clockwise` = right turns, centre on the vehicle's right
/// (a circle centred at `(R, 0)` entered at the origin flying `+Y`); `CounterClockwise` = left.
pub use hal::TurnDirection;

use nalgebra::{Vector2, Vector3};

use crate::FNorm;
use crate::Real;

// Plane geometry and input checks shared by the submodules.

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
