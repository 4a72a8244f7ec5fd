//! Numerical linearization of a one-step map `x⁺ = Φ(x)` about an equilibrium, dense
//! eigenvalues, and the exact inversion of the implicit midpoint rule's Cayley transform
//! (docs/theory/stability.md §1–§2).
//!
//! A plant exposes its time stepper through [`StepMap`]: a state type, a minimal parametrization
//! (`retract`: base ⊕ δx, `local`: x ⊖ base) of dimension [`StepMap::dim`], the step itself and,
//! optionally, the holonomic/velocity constraints the stepper keeps (a beam's rigid axial and
//! shear strains). [`linearize`] differentiates Φ by central differences on the constraint-
//! consistent subspace (an orthonormal null-space basis of the constraint Jacobian, so the
//! redundant coordinates produce no spurious eigenvalues), and [`eigen_modes`] returns the
//! continuous-time eigenvalues `s = (2/h)(μ − 1)/(μ + 1)` with eigenvectors and residuals.
//!
//! Why the Cayley inverse: for a linear system `ẋ = A x` the implicit midpoint rule gives
//! `x⁺ = (I − hA/2)⁻¹ (I + hA/2) x`, whose eigenvalues are exactly `μ = (1 + sh/2)/(1 − sh/2)`;
//! `ln μ / h` would be off by O(h²).

use crate::beam::dynamics::StepError;
use crate::flight::aircraft::Divergence;
use nalgebra::Complex;

/// Why one step of a [`StepMap`] failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepFailure {
    /// The beam's implicit step did not converge.
    #[error(transparent)]
    Beam(#[from] StepError),
    /// The free-flying aircraft diverged.
    #[error(transparent)]
    Aircraft(#[from] Divergence),
}

/// Failure of a linearization or of its eigen-decomposition.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearizeError {
    /// [`StepMap::scales`] gave a non-positive scale or the wrong number of them.
    #[error("coordinate scales must be positive, one per coordinate")]
    Scales,
    /// The step from the base state failed.
    #[error("step from the base state: {0}")]
    BaseStep(#[source] StepFailure),
    /// A step from a perturbed state failed.
    #[error("step from a perturbed state (column {column}): {source}")]
    PerturbedStep {
        /// Column of the finite-difference Jacobian.
        column: usize,
        /// The step's failure.
        source: StepFailure,
    },
    /// The SVD of the scaled constraint Jacobian did not converge.
    #[error("SVD of the constraint Jacobian failed: {0:?}")]
    ConstraintSvd(faer::linalg::svd::SvdError),
    /// The dense eigen-decomposition did not converge.
    #[error("eigen-decomposition failed: {0:?}")]
    Eigen(faer::linalg::evd::EvdError),
}

/// A time stepper seen by the linearizer: state, local coordinates, and one step of fixed size.
pub trait StepMap {
    /// Full plant state.
    type State: Clone;
    /// Number of local coordinates `δx` (before the constraint reduction).
    fn dim(&self) -> usize;
    /// `out = base ⊕ dx` (dx in the map's physical units, length [`Self::dim`]).
    fn retract(&self, base: &Self::State, dx: &[f64], out: &mut Self::State);
    /// `dx = x ⊖ base`, the inverse of [`Self::retract`] near `base`.
    fn local(&self, base: &Self::State, x: &Self::State, dx: &mut [f64]);
    /// Advances `state` by one step of [`Self::time_step_s`].
    fn step(&mut self, state: &mut Self::State) -> Result<(), StepFailure>;
    /// Step size h (s) of [`Self::step`].
    fn time_step_s(&self) -> f64;
    /// Characteristic size of each coordinate (finite-difference steps are `ε` times these; the
    /// eigen-analysis works in coordinates divided by them).
    fn scales(&self, base: &Self::State) -> Vec<f64>;
    /// How continuous eigenvalues follow from the step multipliers: the exact Cayley inverse
    /// for implicit-midpoint steppers (default), `ln μ / h` for others (e.g. RK4, whose error
    /// is then O(h⁴ |s|⁵)).
    fn recovery(&self) -> Recovery {
        Recovery::Cayley
    }
    /// Number of constraint functions the stepper preserves (0 = none).
    fn n_constraints(&self) -> usize {
        0
    }
    /// Jacobian of the preserved constraints with respect to the local coordinates at `base`,
    /// row-major `n_constraints × dim` into `out`. Default: none.
    fn constraint_jacobian(&self, _base: &Self::State, _out: &mut [f64]) {}
}

/// Map from a one-step multiplier μ to a continuous eigenvalue s.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Recovery {
    /// Implicit midpoint rule: `s = (2/h)(μ − 1)/(μ + 1)`, exact.
    Cayley,
    /// Any other one-step method: `s = ln μ / h` (principal branch).
    Logarithm,
}

/// Options of [`linearize`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearizeOptions {
    /// Relative finite-difference step (times [`StepMap::scales`]).
    pub epsilon: f64,
    /// Singular values below `rank_tolerance × σ_max` of the scaled constraint Jacobian count as
    /// zero (they span the consistent subspace).
    pub rank_tolerance: f64,
}

impl Default for LinearizeOptions {
    fn default() -> Self {
        Self {
            epsilon: 1e-6,
            rank_tolerance: 1e-9,
        }
    }
}

/// The linearized one-step map on the constraint-consistent subspace.
#[derive(Debug, Clone)]
pub struct Linearization {
    /// Step size h (s).
    pub h_s: f64,
    /// Coordinate scales `D` (the basis lives in scaled coordinates `z = D⁻¹ δx`).
    pub scales: Vec<f64>,
    /// Orthonormal basis `T` (dim × m, column-major as `basis[j]` = column j) of the consistent
    /// subspace in scaled coordinates.
    pub basis: Vec<Vec<f64>>,
    /// Reduced one-step matrix `Tᵀ D⁻¹ (∂Φ) D T` (m × m, row-major `a[i][j]`).
    pub a: Vec<Vec<f64>>,
    /// Scaled size `‖D⁻¹ (Φ(x₀) ⊖ x₀)‖∞` of one step from the base (0 at an exact equilibrium;
    /// for a steady translation the local coordinates are taken about `Φ(x₀)` instead).
    pub equilibrium_step: f64,
    /// Number of constraints removed (rank of the constraint Jacobian).
    pub constraint_rank: usize,
    /// Multiplier-to-eigenvalue map of the stepper.
    pub recovery: Recovery,
}

/// Linearizes `map` about `base` by central differences along an orthonormal basis of the
/// constraint-consistent subspace: column j of the reduced matrix is
/// `Tᵀ D⁻¹ [Φ(x₀ ⊕ εD t_j) ⊖ Φ(x₀) − Φ(x₀ ⊕ −εD t_j) ⊖ Φ(x₀)] / 2ε`.
/// Local coordinates of the stepped states are taken about `Φ(x₀)`, so a relative equilibrium
/// (steady translation with translation-invariant coordinates) is handled too.
pub fn linearize<M: StepMap>(
    map: &mut M,
    base: &M::State,
    opts: &LinearizeOptions,
) -> Result<Linearization, LinearizeError> {
    linearize_with_progress(map, base, opts, &mut |_, _| {})
}

/// [`linearize`], calling `progress(columns_done, columns)` after every column of the reduced
/// matrix.
pub fn linearize_with_progress<M: StepMap>(
    map: &mut M,
    base: &M::State,
    opts: &LinearizeOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Linearization, LinearizeError> {
    let n = map.dim();
    let d = map.scales(base);
    if d.len() != n || d.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
        return Err(LinearizeError::Scales);
    }
    let mut next0 = base.clone();
    map.step(&mut next0).map_err(LinearizeError::BaseStep)?;
    let mut dx = vec![0.0; n];
    map.local(base, &next0, &mut dx);
    let equilibrium_step = dx
        .iter()
        .zip(&d)
        .fold(0.0f64, |a, (x, s)| a.max((x / s).abs()));

    let (basis, constraint_rank) = consistent_basis(map, base, &d, opts.rank_tolerance)?;
    let m = basis.len();
    let eps = opts.epsilon;
    let mut a = vec![vec![0.0; m]; m];
    let mut xp = base.clone();
    let mut col_p = vec![0.0; n];
    let mut col_m = vec![0.0; n];
    for (j, t) in basis.iter().enumerate() {
        for (sgn, col) in [(1.0, &mut col_p), (-1.0, &mut col_m)] {
            for k in 0..n {
                dx[k] = sgn * eps * d[k] * t[k];
            }
            map.retract(base, &dx, &mut xp);
            map.step(&mut xp)
                .map_err(|source| LinearizeError::PerturbedStep { column: j, source })?;
            map.local(&next0, &xp, col);
        }
        for k in 0..n {
            col_p[k] = (col_p[k] - col_m[k]) / (2.0 * eps * d[k]);
        }
        for (i, ti) in basis.iter().enumerate() {
            a[i][j] = ti.iter().zip(&col_p).map(|(x, y)| x * y).sum();
        }
        progress(j + 1, m);
    }
    Ok(Linearization {
        h_s: map.time_step_s(),
        scales: d,
        basis,
        a,
        equilibrium_step,
        constraint_rank,
        recovery: map.recovery(),
    })
}

/// Orthonormal basis of the null space of `G D` (scaled constraint Jacobian); the identity when
/// the map has no constraints.
fn consistent_basis<M: StepMap>(
    map: &M,
    base: &M::State,
    d: &[f64],
    tol: f64,
) -> Result<(Vec<Vec<f64>>, usize), LinearizeError> {
    let n = d.len();
    let nc = map.n_constraints();
    if nc == 0 {
        let basis = (0..n)
            .map(|j| (0..n).map(|i| if i == j { 1.0 } else { 0.0 }).collect())
            .collect();
        return Ok((basis, 0));
    }
    let mut g = vec![0.0; nc * n];
    map.constraint_jacobian(base, &mut g);
    // Full SVD of (G D)ᵀ (n × nc): its left singular vectors beyond the rank span null(G D).
    let gt = faer::Mat::<f64>::from_fn(n, nc, |i, c| g[c * n + i] * d[i]);
    let svd = gt.svd().map_err(LinearizeError::ConstraintSvd)?;
    let s = svd.S().column_vector();
    let smax = (0..s.nrows()).map(|i| s[i]).fold(0.0f64, f64::max);
    let rank = (0..s.nrows()).filter(|&i| s[i] > tol * smax).count();
    let u = svd.U();
    let basis = (rank..n)
        .map(|j| (0..n).map(|i| u[(i, j)]).collect())
        .collect();
    Ok((basis, rank))
}

/// One eigenpair of the linearized map.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Continuous-time eigenvalue s (1/s): real part = growth rate, imaginary = rad/s.
    pub s: Complex<f64>,
    /// Eigenvalue μ of the one-step map.
    pub mu: Complex<f64>,
    /// Eigenvector in the map's physical local coordinates (`D T w`), normalized so the largest
    /// component (in scaled coordinates) is 1.
    pub vector: Vec<Complex<f64>>,
    /// Relative residual `‖A w − μ w‖ / (‖A‖_F ‖w‖)` of the reduced eigenpair.
    pub residual: f64,
}

impl Mode {
    /// Undamped natural frequency `|s|` (rad/s).
    pub fn natural_frequency_rad_s(&self) -> f64 {
        self.s.re.hypot(self.s.im)
    }
    /// Damping ratio `−Re s / |s|` (1 for s = 0 by convention: not oscillatory, not growing).
    pub fn damping_ratio(&self) -> f64 {
        let w = self.natural_frequency_rad_s();
        if w > 0.0 { -self.s.re / w } else { 1.0 }
    }
}

/// Inverse of the implicit midpoint rule's Cayley transform: `s = (2/h)(μ − 1)/(μ + 1)`
/// (infinite real part for μ = −1).
pub fn cayley_inverse(mu: Complex<f64>, h_s: f64) -> Complex<f64> {
    let num = mu - Complex::new(1.0, 0.0);
    let den = mu + Complex::new(1.0, 0.0);
    if den.norm() == 0.0 {
        return Complex::new(f64::NEG_INFINITY, 0.0);
    }
    num / den * (2.0 / h_s)
}

/// The Cayley transform `μ = (1 + s h/2)/(1 − s h/2)` (for tests and documentation).
pub fn cayley(s: Complex<f64>, h_s: f64) -> Complex<f64> {
    let one = Complex::new(1.0, 0.0);
    (one + s * (0.5 * h_s)) / (one - s * (0.5 * h_s))
}

/// Dense eigen-decomposition of the reduced map (faer, single-threaded) with continuous-time
/// eigenvalues, physical eigenvectors and residuals, sorted by ascending |s|.
pub fn eigen_modes(lin: &Linearization) -> Result<Vec<Mode>, LinearizeError> {
    faer::set_global_parallelism(faer::Par::Seq);
    let m = lin.a.len();
    let n = lin.scales.len();
    let a = faer::Mat::<f64>::from_fn(m, m, |i, j| lin.a[i][j]);
    let anorm = (0..m)
        .flat_map(|i| (0..m).map(move |j| (i, j)))
        .map(|(i, j)| lin.a[i][j] * lin.a[i][j])
        .sum::<f64>()
        .sqrt()
        .max(1e-300);
    let evd = a.eigen().map_err(LinearizeError::Eigen)?;
    let u = evd.U();
    let sv = evd.S().column_vector();
    let mut modes = Vec::with_capacity(m);
    for k in 0..m {
        let mu = Complex::new(sv[k].re, sv[k].im);
        let w: Vec<Complex<f64>> = (0..m)
            .map(|i| Complex::new(u[(i, k)].re, u[(i, k)].im))
            .collect();
        let wn = w
            .iter()
            .map(|z| z.norm_sqr())
            .sum::<f64>()
            .sqrt()
            .max(1e-300);
        let mut r2 = 0.0;
        for i in 0..m {
            let mut acc = -mu * w[i];
            for j in 0..m {
                acc += w[j] * lin.a[i][j];
            }
            r2 += acc.norm_sqr();
        }
        // Physical vector D T w, normalized on the scaled components.
        let mut z = vec![Complex::new(0.0, 0.0); n];
        for (j, t) in lin.basis.iter().enumerate() {
            for i in 0..n {
                z[i] += w[j] * t[i];
            }
        }
        let (imax, _) =
            z.iter().enumerate().fold(
                (0, -1.0),
                |b, (i, c)| if c.norm() > b.1 { (i, c.norm()) } else { b },
            );
        let piv = z[imax];
        let vector = z
            .iter()
            .zip(&lin.scales)
            .map(|(c, s)| if piv.norm() > 0.0 { c / piv * *s } else { *c })
            .collect();
        modes.push(Mode {
            s: match lin.recovery {
                Recovery::Cayley => cayley_inverse(mu, lin.h_s),
                Recovery::Logarithm => Complex::new(mu.norm().ln(), mu.im.atan2(mu.re)) / lin.h_s,
            },
            mu,
            vector,
            residual: r2.sqrt() / (anorm * wn),
        });
    }
    modes.sort_by(|x, y| {
        x.natural_frequency_rad_s()
            .total_cmp(&y.natural_frequency_rad_s())
    });
    Ok(modes)
}
