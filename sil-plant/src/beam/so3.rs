//! Rotation-group helpers on plain 3x3 matrices (no rotation parameters are stored anywhere).
//!
//! Conventions (docs/theory/beam.md §2): `skew(a) b = a x b`; a frame matrix `c_bi` maps inertial
//! components to local ones; spanwise kinematics `C(s) = exp(-K~ s) C(0)` (Hodges 2003, C' = -K~C).

use nalgebra::{Matrix3, Vector3};

/// Cross-product (skew) matrix: `skew(a) * b == a.cross(&b)`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Axial vector of the skew-symmetric part of `m` (inverse of [`skew`] on skew matrices).
#[inline]
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// Exponential map `exp(skew(phi))` (Rodrigues), with Taylor series near zero.
pub fn exp(phi: &Vector3<f64>) -> Matrix3<f64> {
    let t2 = phi.norm_squared();
    let (a, b) = if t2 < 1e-8 {
        (
            1.0 - t2 / 6.0 + t2 * t2 / 120.0,
            0.5 - t2 / 24.0 + t2 * t2 / 720.0,
        )
    } else {
        let t = t2.sqrt();
        (t.sin() / t, (1.0 - t.cos()) / t2)
    };
    let k = skew(phi);
    Matrix3::identity() + k * a + k * k * b
}

/// `T(phi) = integral_0^1 exp(skew(phi) t) dt = I + (1-cos t)/t^2 phi~ + (t - sin t)/t^3 phi~^2`.
///
/// Used for the exact position integral over a constant-curvature element.
pub fn texp(phi: &Vector3<f64>) -> Matrix3<f64> {
    let t2 = phi.norm_squared();
    let (b, c) = if t2 < 1e-6 {
        (
            0.5 - t2 / 24.0 + t2 * t2 / 720.0,
            1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0,
        )
    } else {
        let t = t2.sqrt();
        ((1.0 - t.cos()) / t2, (t - t.sin()) / (t2 * t))
    };
    let k = skew(phi);
    Matrix3::identity() + k * b + k * k * c
}

/// Logarithm of a rotation matrix as a rotation vector `phi` with `exp(phi) == r`, `|phi| <= pi`.
///
/// Robust at zero (series) and near pi (axis from the symmetric part).
pub fn log(r: &Matrix3<f64>) -> Vector3<f64> {
    let cos_t = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let w = vee(r); // = sin(t) * axis
    let s = w.norm();
    if cos_t > 0.0 {
        // t < pi/2: asin is well conditioned.
        let t = s.min(1.0).asin();
        let f = if s < 1e-8 { 1.0 + s * s / 6.0 } else { t / s };
        return w * f;
    }
    let t = cos_t.acos();
    if s > 1e-6 {
        return w * (t / s);
    }
    // Near pi: r ~ 2 n n^T - I  ->  n n^T = (r + I)/2; pick the best-conditioned column.
    let b = (r + Matrix3::identity()) * 0.5;
    let mut k = 0;
    for i in 1..3 {
        if b[(i, i)] > b[(k, k)] {
            k = i;
        }
    }
    let mut n: Vector3<f64> = b.column(k).into();
    n /= n.norm();
    if n.dot(&w) < 0.0 {
        n = -n;
    }
    n * t
}

/// Coefficient c(t) = 1/t² − (1 + cos t)/(2 t sin t) of the inverse SO(3) Jacobian and c'(t)/t.
#[inline]
fn jinv_coeff(t: f64) -> (f64, f64) {
    if t < 1e-2 {
        let t2 = t * t;
        (
            1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0,
            1.0 / 360.0 + t2 / 7560.0,
        )
    } else {
        let half = 0.5 * t;
        let cot = half.cos() / half.sin();
        let csc2 = 1.0 / (half.sin() * half.sin());
        let g = cot / (2.0 * t);
        let dg = (-t * csc2 - 2.0 * cot) / (4.0 * t * t);
        (1.0 / (t * t) - g, (-2.0 / (t * t * t) - dg) / t)
    }
}

/// `A(φ) = texp(−φ)⁻¹ = I + ½ φ~ + c φ~²` (inverse right Jacobian of SO(3)) and the derivative
/// `D = ∂(A(φ) u)/∂φ` for a fixed vector `u` (used by the variational element, physics.rs).
pub fn inv_texp_neg_and_derivative(
    phi: &Vector3<f64>,
    u: &Vector3<f64>,
) -> (Matrix3<f64>, Matrix3<f64>) {
    let t = phi.norm();
    let (c, dc_over_t) = jinv_coeff(t);
    let k = skew(phi);
    let k2 = k * k;
    let a = Matrix3::identity() + k * 0.5 + k2 * c;
    let k2u = k2 * u;
    let d = -skew(u) * 0.5
        + k2u * phi.transpose() * dc_over_t
        + (Matrix3::identity() * phi.dot(u) + phi * u.transpose() - u * phi.transpose() * 2.0) * c;
    (a, d)
}

/// Re-orthonormalise a nearly orthogonal matrix (polar-type Gram–Schmidt on rows); used only on
/// user input, never inside the solvers.
pub fn orthonormalize(c: &Matrix3<f64>) -> Matrix3<f64> {
    let r0: Vector3<f64> = c.row(0).transpose().normalize();
    let mut r1: Vector3<f64> = c.row(1).transpose();
    r1 -= r0 * r0.dot(&r1);
    let r1 = r1.normalize();
    let r2 = r0.cross(&r1);
    Matrix3::from_rows(&[r0.transpose(), r1.transpose(), r2.transpose()])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_log_roundtrip_including_near_pi() {
        for phi in [
            Vector3::new(0.1, -0.2, 0.3),
            Vector3::new(1e-9, 0.0, 2e-9),
            Vector3::new(0.0, 0.0, std::f64::consts::PI - 1e-9),
            Vector3::new(2.0, 1.0, -0.5),
        ] {
            let back = log(&exp(&phi));
            assert!((back - phi).norm() < 1e-7, "{phi:?} -> {back:?}");
        }
    }

    #[test]
    fn inverse_jacobian_and_its_derivative() {
        let u = Vector3::new(0.3, -0.7, 1.1);
        for phi in [
            Vector3::new(0.7, -1.1, 0.4),
            Vector3::new(1e-3, 2e-3, -1e-3),
        ] {
            let (a, d) = inv_texp_neg_and_derivative(&phi, &u);
            assert!((a * texp(&(-phi)) - Matrix3::identity()).norm() < 1e-12);
            for i in 0..3 {
                let mut e = Vector3::zeros();
                e[i] = 1e-6;
                let (ap, _) = inv_texp_neg_and_derivative(&(phi + e), &u);
                let (am, _) = inv_texp_neg_and_derivative(&(phi - e), &u);
                let fd = (ap - am) * u / 2e-6;
                assert!(
                    (fd - d.column(i)).norm() < 1e-8,
                    "{fd:?} vs {:?}",
                    d.column(i)
                );
            }
        }
    }

    #[test]
    fn texp_matches_quadrature() {
        let phi = Vector3::new(0.7, -1.1, 0.4);
        let n = 2000;
        let mut acc = Matrix3::zeros();
        for i in 0..n {
            let t = (i as f64 + 0.5) / n as f64;
            acc += exp(&(phi * t)) / n as f64;
        }
        assert!((acc - texp(&phi)).norm() < 1e-6);
    }
}
