//! The controller's scalar type.
//!
//! Every algorithm in `fcs-core` is generic over [`Real`] so that the f32 build (the natural
//! choice on a Cortex-M4F/M7 with a single-precision FPU) and the f64 build (reference) can be
//! run side by side and compared; see `docs/theory/controller.md` for the choice of the default.

/// A real scalar usable by the controller: nalgebra's `RealField` (no_std, via `libm`) plus
/// lossless-enough conversions to and from `f64` for constants and message fields.
pub trait Real: nalgebra::RealField + Copy + Default {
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
}

impl Real for f32 {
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
}

impl Real for f64 {
    fn cast_f64(x: f64) -> Self {
        x
    }
    fn as_f64(self) -> f64 {
        self
    }
}
