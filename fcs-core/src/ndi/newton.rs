//! A small bounded Newton–Raphson solver for 3 equations in 3 unknowns (used by the force
//! inversion, Fig. 4 step 2, and by the trim routine).
//!
//! Jacobian supplied by the caller (analytic, or [`fd_jacobian`]: central differences with
//! per-unknown steps; the residuals are smooth and h ≈ ε^{1/3} balances truncation and
//! round-off), box bounds by projection, a backtracking line search
//! (at most [`MAX_HALVINGS`] halvings) on the weighted residual norm, and an iteration cap. The
//! solver is total: it never panics, never loops unboundedly, and reports non-convergence,
//! singular Jacobians and non-finite residuals through [`Newton3Outcome`].

use crate::FNorm;
use crate::Real;
use nalgebra::{Matrix3, Vector3};

/// Largest number of step halvings in the line search.
pub(crate) const MAX_HALVINGS: usize = 6;
/// Hard cap on the iteration count whatever the caller asks for.
pub(crate) const MAX_ITERATIONS_CAP: usize = 64;

/// Settings of one solve.
pub(crate) struct Newton3Settings<T: Real> {
    /// Iteration cap (clamped to [`MAX_ITERATIONS_CAP`]).
    pub max_iterations: usize,
    /// Convergence: weighted residual norm `|w ∘ r|` at or below this.
    pub tolerance: T,
    /// Lower bounds of the unknowns.
    pub lower: Vector3<T>,
    /// Upper bounds of the unknowns.
    pub upper: Vector3<T>,
    /// Residual weights (make the residual components dimensionless).
    pub weights: Vector3<T>,
}

/// Result of one solve.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Newton3Outcome<T: Real> {
    /// Last accepted iterate (inside the bounds).
    pub x: Vector3<T>,
    /// Residual at `x`.
    pub residual: Vector3<T>,
    /// Newton updates performed.
    pub iterations: u8,
    /// Weighted residual norm at `x` is within tolerance.
    pub converged: bool,
    /// Stopped because the (weighted) Jacobian was numerically singular.
    pub singular: bool,
}

fn clamp3<T: Real>(x: &Vector3<T>, lo: &Vector3<T>, hi: &Vector3<T>) -> Vector3<T> {
    let c = |v: T, l: T, h: T| v.max(l).min(h);
    Vector3::new(c(x.x, lo.x, hi.x), c(x.y, lo.y, hi.y), c(x.z, lo.z, hi.z))
}

fn weighted_norm<T: Real>(r: &Vector3<T>, w: &Vector3<T>) -> T {
    r.component_mul(w).fnorm()
}

fn finite<T: Real>(v: &Vector3<T>) -> bool {
    v.iter().all(|x| x.is_finite_real())
}

/// Central-difference Jacobian of `f` at `x` with per-unknown steps `h` (columns ∂f/∂x_j).
pub(crate) fn fd_jacobian<T: Real, F: Fn(&Vector3<T>) -> Vector3<T>>(
    f: &F,
    x: &Vector3<T>,
    h: &Vector3<T>,
) -> Matrix3<T> {
    let two = T::cast_f64(2.0);
    let mut cols = [Vector3::zeros(); 3];
    for (j, col) in cols.iter_mut().enumerate() {
        let mut e = Vector3::zeros();
        let hj = match j {
            0 => h.x,
            1 => h.y,
            _ => h.z,
        };
        if let Some(ej) = e.get_mut(j) {
            *ej = hj;
        }
        *col = (f(&(x + e)) - f(&(x - e))) / (two * hj);
    }
    Matrix3::from_columns(&cols)
}

/// Solve `f(x) = 0` from `x0` with the Jacobian `jac(x)` = ∂f/∂x (analytic, or
/// [`fd_jacobian`]); see module docs.
pub(crate) fn solve3<T: Real, F, J>(
    f: &F,
    jac: &J,
    x0: &Vector3<T>,
    s: &Newton3Settings<T>,
) -> Newton3Outcome<T>
where
    F: Fn(&Vector3<T>) -> Vector3<T>,
    J: Fn(&Vector3<T>) -> Matrix3<T>,
{
    let mut x = clamp3(x0, &s.lower, &s.upper);
    let mut r = f(&x);
    let mut out = Newton3Outcome {
        x,
        residual: r,
        iterations: 0,
        converged: false,
        singular: false,
    };
    if !finite(&r) || !finite(&x) {
        return out;
    }
    let mut n = weighted_norm(&r, &s.weights);
    let max_it = s.max_iterations.min(MAX_ITERATIONS_CAP);
    for _ in 0..max_it {
        if n <= s.tolerance {
            break;
        }
        // Weighted rows: W J.
        let jw = Matrix3::from_diagonal(&s.weights) * jac(&x);
        let cols = [
            jw.column(0).into_owned(),
            jw.column(1).into_owned(),
            jw.column(2).into_owned(),
        ];
        let scale = cols.iter().fold(T::one(), |a, c| a * c.fnorm());
        let det = jw.determinant();
        let regular = scale > T::zero()
            && det.is_finite_real()
            && det.abs() > T::cast_f64(1.0e3) * T::default_epsilon() * scale;
        let inv = if regular { jw.try_inverse() } else { None };
        let Some(inv) = inv else {
            out.singular = true;
            break;
        };
        let dx = -(inv * r.component_mul(&s.weights));
        if !finite(&dx) {
            out.singular = true;
            break;
        }
        // Backtracking line search on the weighted norm.
        let mut lambda = T::one();
        let mut accepted = None;
        for _ in 0..=MAX_HALVINGS {
            let xn = clamp3(&(x + dx * lambda), &s.lower, &s.upper);
            let rn = f(&xn);
            if finite(&rn) {
                let nn = weighted_norm(&rn, &s.weights);
                if nn < n {
                    accepted = Some((xn, rn, nn));
                    break;
                }
            }
            lambda *= T::cast_f64(0.5);
        }
        out.iterations = out.iterations.saturating_add(1);
        match accepted {
            Some((xn, rn, nn)) => {
                x = xn;
                r = rn;
                n = nn;
            }
            None => break, // stagnation: no decrease along the Newton direction
        }
    }
    out.x = x;
    out.residual = r;
    out.converged = n <= s.tolerance;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converges_quadratically_and_respects_cap() {
        // x^2 + y - 3 = 0, y^2 - z = 0, z - 1 = 0 → (√2, 1, 1).
        let f = |v: &Vector3<f64>| Vector3::new(v.x * v.x + v.y - 3.0, v.y * v.y - v.z, v.z - 1.0);
        let h = Vector3::repeat(6e-6);
        let s = Newton3Settings {
            max_iterations: 8,
            tolerance: 1e-12,
            lower: Vector3::repeat(-10.0),
            upper: Vector3::repeat(10.0),
            weights: Vector3::repeat(1.0),
        };
        let o = solve3(
            &f,
            &|x: &Vector3<f64>| fd_jacobian(&f, x, &h),
            &Vector3::new(1.0, 0.5, 0.5),
            &s,
        );
        assert!(o.converged && o.iterations <= 6, "{o:?}");
        assert!((o.x.x - 2f64.sqrt()).abs() < 1e-10);
        // No real root: x^2 + 1 = 0 → cap or stagnation, never converged.
        let g = |v: &Vector3<f64>| Vector3::new(v.x * v.x + 1.0, v.y, v.z);
        let o = solve3(
            &g,
            &|x: &Vector3<f64>| fd_jacobian(&g, x, &h),
            &Vector3::new(0.3, 0.0, 0.0),
            &s,
        );
        assert!(!o.converged && o.iterations <= 8);
    }
}
