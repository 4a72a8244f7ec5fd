//! The controller's scalar type.
//!
//! Every algorithm in `fcs-core` is generic over [`Real`] so that the f32 build (the natural
//! choice on a Cortex-M4F/M7 with a single-precision FPU) and the f64 build (reference) can be
//! run side by side and compared; see `docs/theory/controller.md` for the choice of the default.

use nalgebra::{ComplexField, Dim, Matrix, Matrix3, RealField, Storage, Vector3};

/// A real scalar usable by the controller: nalgebra's `RealField` (no_std, via `libm`) plus
/// lossless-enough conversions to and from `f64` for constants and message fields.
///
/// The `f`-prefixed functions (`fsqrt`, `fsin`, …) are the elementary functions the controller
/// calls instead of nalgebra's `ComplexField`/`RealField` methods of the same names. For `f64`
/// they are those methods (libm). For `f32` they are what a single-precision flight processor
/// runs fastest with identical results on the host: the FPU's correctly rounded square root
/// ([`fpu_math::sqrt_f32`]), sine and cosine computed in f32 ([`crate::mathf`]; libm's
/// single-precision ones work in f64, which a Cortex-M4F emulates in software), and libm's
/// `atan2f`/`expf`, which already work in f32. Routing them explicitly also keeps f32 results
/// independent of whether nalgebra's `std` feature is unified into a host build.
// The defaults (the f64 versions) are the one place nalgebra's methods are meant.
#[allow(clippy::disallowed_methods)]
pub trait Real: RealField + Copy + Default {
    /// Zero, usable in `const` contexts (static storage built at compile time).
    const ZERO: Self;
    /// Convert from `f64` (rounding to the nearest representable value).
    fn cast_f64(x: f64) -> Self;
    /// Convert to `f64` (exact for `f32` and `f64`).
    fn as_f64(self) -> f64;
    /// Convert from `f32`.
    fn cast_f32(x: f32) -> Self {
        Self::cast_f64(f64::from(x))
    }
    /// Convert to `f32` (rounding).
    #[allow(clippy::cast_possible_truncation)]
    fn as_f32(self) -> f32 {
        self.as_f64() as f32
    }
    /// True if the value is neither NaN nor infinite.
    fn is_finite_real(self) -> bool {
        self.as_f64().is_finite()
    }
    /// Square root (correctly rounded).
    fn fsqrt(self) -> Self {
        ComplexField::sqrt(self)
    }
    /// Sine (rad).
    fn fsin(self) -> Self {
        ComplexField::sin(self)
    }
    /// Cosine (rad).
    fn fcos(self) -> Self {
        ComplexField::cos(self)
    }
    /// Sine and cosine (rad).
    fn fsin_cos(self) -> (Self, Self) {
        ComplexField::sin_cos(self)
    }
    /// Four-quadrant arctangent of `self / x` (rad, in [−π, π]).
    fn fatan2(self, x: Self) -> Self {
        RealField::atan2(self, x)
    }
    /// √(self² + y²) without intermediate overflow.
    fn fhypot(self, y: Self) -> Self {
        ComplexField::hypot(self, y)
    }
    /// Exponential.
    fn fexp(self) -> Self {
        ComplexField::exp(self)
    }
}

/// Euclidean (vectors) or Frobenius (matrices) norm through [`Real::fsqrt`], for nalgebra
/// matrices of any shape: the controller's replacement of nalgebra's `norm`/`normalize`.
pub trait FNorm<T> {
    /// √(Σ x²).
    fn fnorm(&self) -> T;
}

impl<T: Real, R: Dim, C: Dim, S: Storage<T, R, C>> FNorm<T> for Matrix<T, R, C, S> {
    fn fnorm(&self) -> T {
        self.norm_squared().fsqrt()
    }
}

/// The zero vector, in `const` contexts.
pub const fn zero_vector3<T: Real>() -> Vector3<T> {
    Vector3::new(T::ZERO, T::ZERO, T::ZERO)
}

/// The zero matrix, in `const` contexts.
pub const fn zero_matrix3<T: Real>() -> Matrix3<T> {
    let z = T::ZERO;
    Matrix3::new(z, z, z, z, z, z, z, z, z)
}

/// `v / |v|` (no check: callers establish |v| > 0).
pub fn fnormalize<T: Real>(v: &Vector3<T>) -> Vector3<T> {
    v / v.fnorm()
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    #[allow(clippy::cast_possible_truncation)]
    fn cast_f64(x: f64) -> Self {
        x as f32
    }
    fn as_f64(self) -> f64 {
        f64::from(self)
    }
    fn cast_f32(x: f32) -> Self {
        x
    }
    fn as_f32(self) -> f32 {
        self
    }
    fn fsqrt(self) -> Self {
        fpu_math::sqrt_f32(self)
    }
    fn fsin(self) -> Self {
        crate::mathf::sin(self)
    }
    fn fcos(self) -> Self {
        crate::mathf::cos(self)
    }
    fn fsin_cos(self) -> (Self, Self) {
        crate::mathf::sin_cos(self)
    }
    fn fatan2(self, x: Self) -> Self {
        libm::atan2f(self, x)
    }
    fn fhypot(self, y: Self) -> Self {
        crate::mathf::hypot(self, y)
    }
    fn fexp(self) -> Self {
        libm::expf(self)
    }
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    fn cast_f64(x: f64) -> Self {
        x
    }
    fn as_f64(self) -> f64 {
        self
    }
}
