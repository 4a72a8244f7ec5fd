//! Rotations, 3-1-2 Euler angles and the Euler-rate relation of paper Eq. 18.
//!
//! Conventions (project-wide, see `docs/theory/controller.md, Part A`):
//! - `c_ab` (paper C^{AB}) maps components in frame B to components in frame A: `v_a = c_ab v_b`.
//! - Elementary frame rotations (component transforms of a frame rotated by +a about axis k):
//!   `C1(a) = [[1,0,0],[0,c,s],[0,-s,c]]`, `C2(a) = [[c,0,-s],[0,1,0],[s,0,c]]`,
//!   `C3(a) = [[c,s,0],[-s,c,0],[0,0,1]]`.
//! - Attitude of a body-type frame M (mean axis or root) relative to I: 3-1-2 sequence,
//!   C^{MI} = C2(phi) C1(theta) C3(psi); psi about 3 (yaw), theta about 1 (pitch), phi about 2
//!   (roll).
//! - A frame whose angular velocity relative to A is omega (components in the frame itself)
//!   obeys d/dt C^{BA} = -omega~ C^{BA}; along a beam, C' = -K~ C with the curvature K (B
//!   components). The exact solution over a step with constant rate is C(s+h) = exp(-K~ h) C(s).
//!
//! All functions are total: finite inputs give finite outputs; degenerate cases (gimbal lock,
//! zero quaternion) are reported by a status value, never by a panic.

use crate::FNorm;
use crate::Real;
use nalgebra::{Matrix3, Vector3};

/// Below this rotation angle (rad) the trigonometric coefficients of the SO(3) exponential are
/// evaluated by their Taylor series: the closed forms lose relative accuracy there.
const SERIES_ANGLE_RAD: f64 = 1.0e-2;

/// Skew-symmetric ("tilde") matrix: `skew(a) * b == a.cross(&b)`.
pub fn skew<T: Real>(a: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -a.z, a.y, a.z, z, -a.x, -a.y, a.x, z)
}

/// Axial vector of the skew-symmetric part of `m`: `unskew(skew(a)) == a`.
pub fn unskew<T: Real>(m: &Matrix3<T>) -> Vector3<T> {
    let h = T::cast_f64(0.5);
    Vector3::new(
        (m.m32 - m.m23) * h,
        (m.m13 - m.m31) * h,
        (m.m21 - m.m12) * h,
    )
}

/// Decomposition used by the SO(3) functions: either the small-angle case (series in `phi`
/// itself) or the angle t = |phi| with the unit axis. The norm is computed with the largest
/// component factored out so that no finite `phi` overflows.
enum So3Split<T> {
    /// |phi| below [`SERIES_ANGLE_RAD`] (including 0): t² = |phi|².
    Small(T),
    /// Angle t (rad) and the skew matrix of the unit axis.
    Large(T, Matrix3<T>),
}

fn so3_split<T: Real>(phi: &Vector3<T>) -> So3Split<T> {
    let m = phi.x.abs().max(phi.y.abs()).max(phi.z.abs());
    if m <= T::zero() {
        return So3Split::Small(T::zero());
    }
    let u = phi / m;
    let un = u.fnorm();
    let t = m * un;
    if t < T::cast_f64(SERIES_ANGLE_RAD) {
        So3Split::Small(phi.norm_squared())
    } else {
        So3Split::Large(t, skew(&(u / un)))
    }
}

/// SO(3) exponential (Rodrigues): the rotation matrix `exp(phi~)` of the rotation vector `phi`
/// (angle |phi| about phi/|phi|, active: it rotates vectors by +|phi|):
/// I + sin t â~ + (1 − cos t) â~², with 1 − cos t = 2 sin²(t/2) (no cancellation) and the Taylor
/// series I + (1 − t²/6 + t⁴/120) φ~ + (1/2 − t²/24 + t⁴/720) φ~² below 0.01 rad. Orthonormal up
/// to round-off and finite for every finite `phi`; `phi = 0` gives the identity.
pub fn exp_so3<T: Real>(phi: &Vector3<T>) -> Matrix3<T> {
    match so3_split(phi) {
        So3Split::Small(t2) => {
            let one = T::one();
            let a = one - t2 / T::cast_f64(6.0) + t2 * t2 / T::cast_f64(120.0);
            let b = T::cast_f64(0.5) - t2 / T::cast_f64(24.0) + t2 * t2 / T::cast_f64(720.0);
            let k = skew(phi);
            Matrix3::identity() + k * a + k * k * b
        }
        So3Split::Large(t, a) => {
            let hs = (t * T::cast_f64(0.5)).fsin();
            Matrix3::identity() + a * t.fsin() + a * a * (hs * hs * T::cast_f64(2.0))
        }
    }
}

/// Left Jacobian of SO(3): `J(phi) = ∫_0^1 exp(tau phi~) d tau`. It integrates positions over a
/// step of constant rotation rate: if C(s) = exp(-K~ s) C0 then ∫_0^h C(s)^T ds = C0^T h J(K h).
/// Finite for every finite `phi` (Taylor series below 0.01 rad).
pub fn left_jacobian_so3<T: Real>(phi: &Vector3<T>) -> Matrix3<T> {
    match so3_split(phi) {
        So3Split::Small(t2) => {
            let one = T::one();
            let b = T::cast_f64(0.5) - t2 / T::cast_f64(24.0) + t2 * t2 / T::cast_f64(720.0);
            let c =
                one / T::cast_f64(6.0) - t2 / T::cast_f64(120.0) + t2 * t2 / T::cast_f64(5040.0);
            let k = skew(phi);
            Matrix3::identity() + k * b + k * k * c
        }
        So3Split::Large(t, a) => {
            // J = I + ((1 − cos t)/t) â~ + ((t − sin t)/t) â~²
            let hs = (t * T::cast_f64(0.5)).fsin();
            Matrix3::identity()
                + a * (hs * hs * T::cast_f64(2.0) / t)
                + a * a * ((t - t.fsin()) / t)
        }
    }
}

/// SO(3) logarithm: the rotation vector `phi` (|phi| <= pi) with `exp_so3(phi) == r`, for a
/// rotation matrix `r`. Accurate over the whole range including angles near 0 and near pi (where
/// the axis comes from the symmetric part of `r`). Non-orthonormal input gives the log of a
/// nearby rotation; the result is always finite for finite input.
pub fn log_so3<T: Real>(r: &Matrix3<T>) -> Vector3<T> {
    let one = T::one();
    let half = T::cast_f64(0.5);
    // v = sin(t) * axis, cos(t) from the trace.
    let v = unskew(r);
    let sin_t = v.fnorm();
    let cos_t = ((r.trace() - one) * half).clamp(-one, one);
    let t = sin_t.fatan2(cos_t);
    if cos_t > T::cast_f64(-0.9) {
        // t / sin t is well conditioned here (t < ~2.69 rad).
        let factor = if t < T::cast_f64(SERIES_ANGLE_RAD) {
            let t2 = t * t;
            one + t2 / T::cast_f64(6.0) + t2 * t2 * T::cast_f64(7.0 / 360.0)
        } else {
            t / sin_t
        };
        return v * factor;
    }
    // Near pi: (r + r^T)/2 = cos t I + (1 - cos t) a a^T. Take the best-conditioned column.
    let s = (r + r.transpose()) * half - Matrix3::identity() * cos_t;
    let d = one - cos_t; // >= 1.9 here
    let (col, diag) = if s.m11 >= s.m22 && s.m11 >= s.m33 {
        (Vector3::new(s.m11, s.m21, s.m31), s.m11)
    } else if s.m22 >= s.m33 {
        (Vector3::new(s.m12, s.m22, s.m32), s.m22)
    } else {
        (Vector3::new(s.m13, s.m23, s.m33), s.m33)
    };
    // col = d * a_k * a, diag = d * a_k^2  =>  a = col / sqrt(d * diag).
    let denom = (d * diag.max(T::zero())).fsqrt();
    let mut axis = if denom > T::zero() {
        col / denom
    } else {
        Vector3::x()
    };
    let n = axis.fnorm();
    if n > T::zero() {
        axis /= n;
    }
    // The sign of the axis is fixed by the skew part (sin t * axis) when it is resolvable.
    if axis.dot(&v) < T::zero() {
        axis = -axis;
    }
    axis * t
}

/// One step of the frame kinematics `C' = -K~ C` with constant rate `k` over `ds`:
/// returns `exp(-K~ ds) C` (exact for constant `k`; `ds` may be negative).
pub fn propagate_frame<T: Real>(c: &Matrix3<T>, k: &Vector3<T>, ds: T) -> Matrix3<T> {
    exp_so3(&(k * (-ds))) * c
}

/// Elementary frame rotation about axis 1 by +a: `[[1,0,0],[0,c,s],[0,-s,c]]`.
pub fn c1<T: Real>(a: T) -> Matrix3<T> {
    let (s, c) = a.fsin_cos();
    let (z, o) = (T::zero(), T::one());
    Matrix3::new(o, z, z, z, c, s, z, -s, c)
}

/// Elementary frame rotation about axis 2 by +a: `[[c,0,-s],[0,1,0],[s,0,c]]`.
pub fn c2<T: Real>(a: T) -> Matrix3<T> {
    let (s, c) = a.fsin_cos();
    let (z, o) = (T::zero(), T::one());
    Matrix3::new(c, z, -s, z, o, z, s, z, c)
}

/// Elementary frame rotation about axis 3 by +a: `[[c,s,0],[-s,c,0],[0,0,1]]`.
pub fn c3<T: Real>(a: T) -> Matrix3<T> {
    let (s, c) = a.fsin_cos();
    let (z, o) = (T::zero(), T::one());
    Matrix3::new(c, s, z, -s, c, z, z, z, o)
}

/// 3-1-2 Euler angles of a body-type frame M relative to I (rad): C^{MI} = C2(phi) C1(theta)
/// C3(psi).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Euler312<T> {
    /// Yaw psi about axis 3 (first rotation), rad.
    pub psi_rad: T,
    /// Pitch theta about the intermediate axis 1 (second rotation), rad, in [-pi/2, pi/2].
    pub theta_rad: T,
    /// Roll phi about body axis 2 (third rotation), rad.
    pub phi_rad: T,
}

/// Time derivatives of the 3-1-2 Euler angles (rad/s).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Euler312Rates<T> {
    /// d psi / dt (rad/s).
    pub psi_dot_rad_s: T,
    /// d theta / dt (rad/s).
    pub theta_dot_rad_s: T,
    /// d phi / dt (rad/s).
    pub phi_dot_rad_s: T,
}

/// Outcome of an Euler-angle operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EulerStatus {
    /// Well conditioned: |cos theta| above the lock threshold.
    Regular,
    /// |cos theta| below the lock threshold (theta ~ ±90 deg): psi and phi are not separately
    /// observable / the Euler rates are unbounded. See the function for what was returned.
    GimbalLock,
}

/// |cos theta| below which the 3-1-2 sequence is treated as locked (about 0.0057 deg from ±90°).
pub const GIMBAL_LOCK_COS: f64 = 1.0e-4;

/// C^{MI} = C2(phi) C1(theta) C3(psi) written out:
/// row 1 = [cφcψ − sφsθsψ, cφsψ + sφsθcψ, −sφcθ], row 2 = [−cθsψ, cθcψ, sθ],
/// row 3 = [sφcψ + cφsθsψ, sφsψ − cφsθcψ, cφcθ].
pub fn dcm_from_euler_312<T: Real>(psi_rad: T, theta_rad: T, phi_rad: T) -> Matrix3<T> {
    let (sps, cps) = psi_rad.fsin_cos();
    let (st, ct) = theta_rad.fsin_cos();
    let (sph, cph) = phi_rad.fsin_cos();
    Matrix3::new(
        cph * cps - sph * st * sps,
        cph * sps + sph * st * cps,
        -sph * ct,
        -ct * sps,
        ct * cps,
        st,
        sph * cps + cph * st * sps,
        sph * sps - cph * st * cps,
        cph * ct,
    )
}

/// Extract 3-1-2 Euler angles from C^{MI}.
///
/// theta = atan2(C23, sqrt(C21² + C22²)) (well conditioned everywhere, in [-pi/2, pi/2]);
/// psi = atan2(−C21, C22); phi = atan2(C31 cψ + C32 sψ, C11 cψ + C12 sψ), which equals atan2(sφ,
/// cφ) for ANY psi, so phi stays exact and consistent with the returned psi even when psi is
/// poorly determined. Near theta = ±90° (|cos theta| < [`GIMBAL_LOCK_COS`]) only psi ∓ phi is
/// observable: psi is then set to 0 (use [`euler_312_from_dcm_with_psi`] to hold a previous
/// value), phi carries the whole rotation, the status is `GimbalLock`, and the returned angles
/// reproduce `c` through [`dcm_from_euler_312`] to within |cos theta| (< `GIMBAL_LOCK_COS`).
pub fn euler_312_from_dcm<T: Real>(c: &Matrix3<T>) -> (Euler312<T>, EulerStatus) {
    euler_312_from_dcm_with_psi(c, T::zero())
}

/// As [`euler_312_from_dcm`], but in gimbal lock psi is set to `psi_lock_rad` (e.g. the previous
/// estimate) instead of 0.
pub fn euler_312_from_dcm_with_psi<T: Real>(
    c: &Matrix3<T>,
    psi_lock_rad: T,
) -> (Euler312<T>, EulerStatus) {
    let cos_theta = (c.m21 * c.m21 + c.m22 * c.m22).fsqrt();
    let theta = c.m23.fatan2(cos_theta);
    let (psi, status) = if cos_theta < T::cast_f64(GIMBAL_LOCK_COS) {
        (psi_lock_rad, EulerStatus::GimbalLock)
    } else {
        ((-c.m21).fatan2(c.m22), EulerStatus::Regular)
    };
    let (sps, cps) = psi.fsin_cos();
    let phi = (c.m31 * cps + c.m32 * sps).fatan2(c.m11 * cps + c.m12 * sps);
    (
        Euler312 {
            psi_rad: psi,
            theta_rad: theta,
            phi_rad: phi,
        },
        status,
    )
}

/// Paper Eq. 18: the matrix E with Omega_M (M components) = E (phi_dot, theta_dot, psi_dot):
/// E = [[0, cφ, −sφ cθ], [1, 0, sθ], [0, sφ, cφ cθ]].
pub fn euler_rate_matrix_312<T: Real>(theta_rad: T, phi_rad: T) -> Matrix3<T> {
    let (st, ct) = theta_rad.fsin_cos();
    let (sph, cph) = phi_rad.fsin_cos();
    let (z, o) = (T::zero(), T::one());
    Matrix3::new(z, cph, -sph * ct, o, z, st, z, sph, cph * ct)
}

/// Paper Eq. 18: body angular velocity (components in the rotated frame M, rad/s) from the 3-1-2
/// Euler angles and their rates. Defined for every attitude.
pub fn omega_from_euler_rates<T: Real>(e: &Euler312<T>, rates: &Euler312Rates<T>) -> Vector3<T> {
    euler_rate_matrix_312(e.theta_rad, e.phi_rad)
        * Vector3::new(
            rates.phi_dot_rad_s,
            rates.theta_dot_rad_s,
            rates.psi_dot_rad_s,
        )
}

/// Inverse of Eq. 18: Euler rates from the body angular velocity `omega` (M components, rad/s).
///
/// theta_dot = cφ Ω1 + sφ Ω3; psi_dot = (−sφ Ω1 + cφ Ω3)/cθ; phi_dot = Ω2 − sθ psi_dot.
/// When |cos theta| < [`GIMBAL_LOCK_COS`] the division is done with cos theta replaced by
/// ±`GIMBAL_LOCK_COS` (sign of cos theta, + at exactly 0), which bounds the rates, and the status
/// is `GimbalLock`: the rates are then not meaningful individually.
pub fn euler_rates_from_omega<T: Real>(
    e: &Euler312<T>,
    omega: &Vector3<T>,
) -> (Euler312Rates<T>, EulerStatus) {
    let (st, ct) = e.theta_rad.fsin_cos();
    let (sph, cph) = e.phi_rad.fsin_cos();
    let lock = T::cast_f64(GIMBAL_LOCK_COS);
    let (ct_used, status) = if ct.abs() < lock {
        (
            if ct < T::zero() { -lock } else { lock },
            EulerStatus::GimbalLock,
        )
    } else {
        (ct, EulerStatus::Regular)
    };
    let theta_dot = cph * omega.x + sph * omega.z;
    let psi_dot = (-sph * omega.x + cph * omega.z) / ct_used;
    let phi_dot = omega.y - st * psi_dot;
    (
        Euler312Rates {
            psi_dot_rad_s: psi_dot,
            theta_dot_rad_s: theta_dot,
            phi_dot_rad_s: phi_dot,
        },
        status,
    )
}

/// Outcome of a quaternion conversion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuaternionStatus {
    /// The quaternion had a usable norm and was normalised.
    Ok,
    /// Norm below 1e-6 or non-finite components: the identity was returned.
    Degenerate,
}

/// C^{AB} from the unit quaternion `q_ab = [w, x, y, z]` of the rotation that maps B components to
/// A components (`v_a = q ⊗ v_b ⊗ q*`, the convention of `hal::RootImu::attitude_q_ir`). The
/// quaternion is normalised first; a degenerate one gives the identity and `Degenerate`.
pub fn dcm_from_quaternion<T: Real>(q: &[T; 4]) -> (Matrix3<T>, QuaternionStatus) {
    let [w, x, y, z] = *q;
    let n2 = w * w + x * x + y * y + z * z;
    if !n2.is_finite_real() || n2 < T::cast_f64(1.0e-12) {
        return (Matrix3::identity(), QuaternionStatus::Degenerate);
    }
    let inv = T::one() / n2.fsqrt();
    let (w, x, y, z) = (w * inv, x * inv, y * inv, z * inv);
    let (one, two) = (T::one(), T::cast_f64(2.0));
    (
        Matrix3::new(
            one - two * (y * y + z * z),
            two * (x * y - w * z),
            two * (x * z + w * y),
            two * (x * y + w * z),
            one - two * (x * x + z * z),
            two * (y * z - w * x),
            two * (x * z - w * y),
            two * (y * z + w * x),
            one - two * (x * x + y * y),
        ),
        QuaternionStatus::Ok,
    )
}

/// Unit quaternion `[w, x, y, z]` (w >= 0) of C^{AB} (inverse of [`dcm_from_quaternion`]), by
/// Shepperd's method (largest of w², x², y², z² first, so no division by a small number).
pub fn quaternion_from_dcm<T: Real>(c: &Matrix3<T>) -> [T; 4] {
    let one = T::one();
    let quarter = T::cast_f64(0.25);
    let tr = c.trace();
    let q = if tr >= c.m11 && tr >= c.m22 && tr >= c.m33 {
        let w = (one + tr).max(T::zero()).fsqrt() * T::cast_f64(0.5);
        let f = quarter / w;
        [
            w,
            (c.m32 - c.m23) * f,
            (c.m13 - c.m31) * f,
            (c.m21 - c.m12) * f,
        ]
    } else if c.m11 >= c.m22 && c.m11 >= c.m33 {
        let x = (one + c.m11 + c.m11 - tr).max(T::zero()).fsqrt() * T::cast_f64(0.5);
        let f = quarter / x;
        [
            (c.m32 - c.m23) * f,
            x,
            (c.m12 + c.m21) * f,
            (c.m13 + c.m31) * f,
        ]
    } else if c.m22 >= c.m33 {
        let y = (one + c.m22 + c.m22 - tr).max(T::zero()).fsqrt() * T::cast_f64(0.5);
        let f = quarter / y;
        [
            (c.m13 - c.m31) * f,
            (c.m12 + c.m21) * f,
            y,
            (c.m23 + c.m32) * f,
        ]
    } else {
        let z = (one + c.m33 + c.m33 - tr).max(T::zero()).fsqrt() * T::cast_f64(0.5);
        let f = quarter / z;
        [
            (c.m21 - c.m12) * f,
            (c.m13 + c.m31) * f,
            (c.m23 + c.m32) * f,
            z,
        ]
    };
    let [w, x, y, z] = q;
    if w < T::zero() { [-w, -x, -y, -z] } else { q }
}

/// Nearest rotation to an almost-orthonormal `c` by one symmetric (Newton polar) correction step
/// `c (3 I - c^T c) / 2`; removes the round-off drift of long propagations. Quadratically
/// convergent when c is already close to a rotation.
pub fn reorthonormalize<T: Real>(c: &Matrix3<T>) -> Matrix3<T> {
    let e = Matrix3::identity() * T::cast_f64(3.0) - c.transpose() * c;
    c * e * T::cast_f64(0.5)
}

impl<T: Real> Euler312<T> {
    /// All angles zero, in `const` contexts.
    pub const fn zero() -> Self {
        Self {
            psi_rad: T::ZERO,
            theta_rad: T::ZERO,
            phi_rad: T::ZERO,
        }
    }
}

impl<T: Real> Euler312Rates<T> {
    /// All rates zero, in `const` contexts.
    pub const fn zero() -> Self {
        Self {
            psi_dot_rad_s: T::ZERO,
            theta_dot_rad_s: T::ZERO,
            phi_dot_rad_s: T::ZERO,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_log_round_trip_including_near_pi() {
        let axes = [
            Vector3::new(1.0_f64, 2.0, -0.5).normalize(),
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(-0.3, 0.9, 0.1).normalize(),
        ];
        for a in axes {
            for &t in &[
                0.0,
                1e-9,
                1e-4,
                0.009,
                0.011,
                0.5,
                2.0,
                2.8,
                3.1,
                core::f64::consts::PI - 1e-6,
            ] {
                let phi = a * t;
                let r = exp_so3(&phi);
                let orth = (r.transpose() * r - Matrix3::identity()).norm();
                assert!(orth < 1e-14, "orthonormality {orth}");
                let back = log_so3(&r);
                assert!((back - phi).norm() < 1e-9, "t={t}: {back} vs {phi}");
            }
        }
    }

    #[test]
    fn left_jacobian_matches_quadrature() {
        let phi = Vector3::new(0.7, -1.1, 0.4);
        let n = 2000;
        let mut acc = Matrix3::zeros();
        for i in 0..n {
            let tau = (i as f64 + 0.5) / n as f64;
            acc += exp_so3(&(phi * tau));
        }
        acc /= n as f64;
        // midpoint rule error ~ |phi|^2 / (24 n^2) ~ 2e-8
        assert!((acc - left_jacobian_so3(&phi)).norm() < 1e-7);
    }

    #[test]
    fn quaternion_round_trip() {
        for (psi, th, ph) in [(0.3, -0.2, 1.0), (3.0, 1.2, -2.9), (-1.0, 0.0, 3.1)] {
            let c = dcm_from_euler_312(psi, th, ph);
            let q = quaternion_from_dcm(&c);
            let (c2, st) = dcm_from_quaternion(&q);
            assert_eq!(st, QuaternionStatus::Ok);
            assert!((c - c2).norm() < 1e-14);
        }
        let (c, st) = dcm_from_quaternion(&[0.0_f64; 4]);
        assert_eq!(st, QuaternionStatus::Degenerate);
        assert_eq!(c, Matrix3::identity());
    }
}
