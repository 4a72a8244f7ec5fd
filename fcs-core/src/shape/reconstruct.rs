//! Integration of the beam kinematics from the root outward on both halves: the node shape
//! from a curvature profile.

use super::{
    CurvatureProfile, Interpolation, MAX_KINKS_PER_HALF, MAX_SUBSTEPS, NodeShape, WingGeometry,
};
use crate::Real;
use crate::kinematics::{c2, exp_so3, left_jacobian_so3};
use nalgebra::{Matrix3, Vector3};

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
