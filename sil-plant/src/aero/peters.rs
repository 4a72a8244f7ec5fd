//! Peters finite-state 2-D inflow (Peters, Karunamoorthy & Cao, J. Aircraft 32(2), 1995;
//! reference `flying-wing.md` §2).
//!
//! Per strip, `N` inflow states `lambda` (m/s) obey
//!
//! ```text
//! A lambda_dot + (u / b) lambda = c w34_dot,        lambda0 = 1/2 b_vec^T lambda
//! ```
//!
//! with `u` the in-plane air speed of the section, `b` the semichord and `w34_dot` the rate of the
//! air-relative normal velocity at the 3/4-chord point (see `docs/theory/aero.md` for the moving
//! frame). The model (matrices) is immutable; the state lives with the caller.

use nalgebra::{Complex, DMatrix, DVector};

/// Peters finite-state inflow model with `N` states: the constant matrices of reference §2.
///
/// `A = D + d b^T + c d^T + 1/2 c b^T`, `D` tridiagonal with `D(n,n-1) = 1/(2n)`,
/// `D(n,n+1) = -1/(2n)`; `b_n = (-1)^(n-1) (N+n-1)! / [(N-n-1)! (n!)^2]` for `n < N`,
/// `b_N = (-1)^(N-1)`; `c_n = 2/n`; `d = (1/2, 0, ..., 0)` (1-based `n`).
#[derive(Debug, Clone)]
pub struct PetersInflow {
    n: usize,
    a: DMatrix<f64>,
    a_inv: DMatrix<f64>,
    b: DVector<f64>,
    c: DVector<f64>,
    d: DVector<f64>,
    a_inv_c: DVector<f64>,
}

/// Default number of inflow states per strip (brief: N = 6).
pub const DEFAULT_INFLOW_STATES: usize = 6;

impl Default for PetersInflow {
    fn default() -> Self {
        Self::new(DEFAULT_INFLOW_STATES)
    }
}

impl PetersInflow {
    /// Builds the matrices for `n_states >= 1` inflow states.
    ///
    /// # Panics
    /// If `n_states == 0` or `A` is singular (not the case for any `N` tested, 1..=20).
    pub fn new(n_states: usize) -> Self {
        assert!(n_states >= 1, "Peters inflow needs at least one state");
        let n = n_states;
        // b_n: factorial ratios as running products in f64 (exact up to N ~ 10, 1e-16 relative
        // beyond; no integer overflow for large N).
        let fact = |m: usize| -> f64 { (1..=m).fold(1.0_f64, |p, i| p * i as f64) };
        let b = DVector::from_fn(n, |i, _| {
            let k = i + 1; // 1-based index n of the paper
            let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
            if k < n {
                sign * fact(n + k - 1) / (fact(n - k - 1) * fact(k) * fact(k))
            } else {
                sign
            }
        });
        let c = DVector::from_fn(n, |i, _| 2.0 / (i + 1) as f64);
        let mut d = DVector::zeros(n);
        d[0] = 0.5;
        let mut dm = DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            let k = (i + 1) as f64;
            if i >= 1 {
                dm[(i, i - 1)] = 1.0 / (2.0 * k);
            }
            if i + 1 < n {
                dm[(i, i + 1)] = -1.0 / (2.0 * k);
            }
        }
        let a = &dm + &d * b.transpose() + &c * d.transpose() + 0.5 * &c * b.transpose();
        let a_inv = a
            .clone()
            .try_inverse()
            .expect("Peters A matrix is singular");
        let a_inv_c = &a_inv * &c;
        Self {
            n,
            a,
            a_inv,
            b,
            c,
            d,
            a_inv_c,
        }
    }

    /// Number of inflow states `N`.
    pub fn n_states(&self) -> usize {
        self.n
    }

    /// Matrix `A` (N x N).
    pub fn a_matrix(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// `A^-1` (N x N), precomputed.
    pub fn a_inverse(&self) -> &DMatrix<f64> {
        &self.a_inv
    }

    /// Vector `b` (weights of the induced flow, `lambda0 = 1/2 b^T lambda`).
    pub fn b_vector(&self) -> &DVector<f64> {
        &self.b
    }

    /// Vector `c`, `c_n = 2/n` (forcing by `w34_dot`).
    pub fn c_vector(&self) -> &DVector<f64> {
        &self.c
    }

    /// Vector `d = (1/2, 0, ..., 0)`.
    pub fn d_vector(&self) -> &DVector<f64> {
        &self.d
    }

    /// `A^-1 c`, the state jump per unit step of `w34` (impulsive forcing).
    pub fn a_inv_c(&self) -> &DVector<f64> {
        &self.a_inv_c
    }

    /// Induced flow `lambda0 = 1/2 b^T lambda` (m/s, positive down-wash reduces lift).
    pub fn induced_flow(&self, lambda: &[f64]) -> f64 {
        debug_assert_eq!(lambda.len(), self.n);
        0.5 * self
            .b
            .iter()
            .zip(lambda)
            .map(|(bi, li)| bi * li)
            .sum::<f64>()
    }

    /// Explicit state rate `lambda_dot = A^-1 (c w34_dot - (u/b) lambda)` written into `out`
    /// (no allocation). `u_over_b` in 1/s, `w34_rate` in m/s^2, `lambda` in m/s.
    pub fn state_rate(&self, u_over_b: f64, w34_rate: f64, lambda: &[f64], out: &mut [f64]) {
        let n = self.n;
        debug_assert!(lambda.len() == n && out.len() == n);
        for (i, o) in out.iter_mut().enumerate() {
            let mut s = self.a_inv_c[i] * w34_rate;
            for (j, lj) in lambda.iter().enumerate() {
                s -= u_over_b * self.a_inv[(i, j)] * lj;
            }
            *o = s;
        }
    }

    /// Implicit residual `A lambda_dot + (u/b) lambda - c w34_dot` written into `out` (m/s^2);
    /// zero when the state equation holds. Its Jacobians are `A` (w.r.t. `lambda_dot`),
    /// `(u/b) I` (w.r.t. `lambda`), `lambda / b` (w.r.t. `u`) and `-c` (w.r.t. `w34_dot`).
    pub fn residual(
        &self,
        u_over_b: f64,
        w34_rate: f64,
        lambda: &[f64],
        lambda_dot: &[f64],
        out: &mut [f64],
    ) {
        let n = self.n;
        debug_assert!(lambda.len() == n && lambda_dot.len() == n && out.len() == n);
        for (i, o) in out.iter_mut().enumerate() {
            let mut s = u_over_b * lambda[i] - self.c[i] * w34_rate;
            for (j, ldj) in lambda_dot.iter().enumerate() {
                s += self.a[(i, j)] * ldj;
            }
            *o = s;
        }
    }

    /// Lift-deficiency function of the finite-state model at reduced frequency `k = omega b / u`:
    /// `C(ik) = 1 - 1/2 b^T (ik A + I)^-1 c ik` (reference §2), to compare with Theodorsen's
    /// exact `C(k)` ([`super::theodorsen::theodorsen_exact`]). Allocates (analysis only).
    pub fn lift_deficiency(&self, k: f64) -> Complex<f64> {
        let n = self.n;
        let ik = Complex::new(0.0, k);
        let m = DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| {
            let delta = if i == j { 1.0 } else { 0.0 };
            ik * self.a[(i, j)] + Complex::new(delta, 0.0)
        });
        let rhs = DVector::<Complex<f64>>::from_fn(n, |i, _| ik * self.c[i]);
        let x = m.lu().solve(&rhs).expect("ik A + I is singular at this k");
        let mut s = Complex::new(0.0, 0.0);
        for i in 0..n {
            s += x[i] * self.b[i];
        }
        Complex::new(1.0, 0.0) - s * 0.5
    }
}
