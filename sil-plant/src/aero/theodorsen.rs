//! Theodorsen's exact lift-deficiency function and Wagner's indicial function (reference §2),
//! used to verify the finite-state inflow model.

use nalgebra::Complex;

/// Theodorsen's function `C(k) = H1(k) / (H1(k) + i H0(k))` with Hankel functions of the second
/// kind `H_n(k) = J_n(k) - i Y_n(k)` (Bessel functions from `libm`). `k = omega b / u > 0`.
pub fn theodorsen_exact(k: f64) -> Complex<f64> {
    assert!(k > 0.0, "Theodorsen's function is evaluated for k > 0");
    let h0 = Complex::new(libm::j0(k), -libm::y0(k));
    let h1 = Complex::new(libm::j1(k), -libm::y1(k));
    let i = Complex::new(0.0, 1.0);
    h1 / (h1 + i * h0)
}

/// R. T. Jones' two-term approximation of Wagner's function,
/// `phi(s) = 1 - 0.165 e^(-0.0455 s) - 0.335 e^(-0.3 s)`, `s = u t / b` semichords travelled.
/// Ratio of circulatory lift after a step in angle of attack to its steady value.
pub fn wagner_jones(s: f64) -> f64 {
    1.0 - 0.165 * libm::exp(-0.0455 * s) - 0.335 * libm::exp(-0.3 * s)
}
