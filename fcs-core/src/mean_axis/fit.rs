//! Numerical kernels of the mean axes: the 3×3 Cholesky solve of Eq. 13 and Buckens' best-fit
//! rotation (Horn's quaternion method with a bounded cyclic Jacobi eigen-solver).

use crate::Real;
use nalgebra::{Matrix3, Vector3};

/// Outcome of a 3×3 symmetric positive-definite solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolveStatus {
    /// Solved.
    Ok,
    /// A pivot was not positive relative to the trace (matrix singular or indefinite).
    Singular,
}

/// Solve `a x = b` for symmetric positive-definite `a` by Cholesky (a = L L^T, written out for
/// 3×3; only the lower triangle is read). A pivot below `1e-12 · trace(a)` (or non-finite) gives
/// `(0, Singular)`; never panics.
pub fn solve_spd3<T: Real>(a: &Matrix3<T>, b: &Vector3<T>) -> (Vector3<T>, SolveStatus) {
    let tol = a.trace().abs() * T::cast_f64(1e-12);
    let fail = (Vector3::zeros(), SolveStatus::Singular);
    let ok = |p: T| p.is_finite_real() && p > tol && p > T::zero();
    let d1 = a.m11;
    if !ok(d1) {
        return fail;
    }
    let l11 = d1.fsqrt();
    let l21 = a.m21 / l11;
    let l31 = a.m31 / l11;
    let d2 = a.m22 - l21 * l21;
    if !ok(d2) {
        return fail;
    }
    let l22 = d2.fsqrt();
    let l32 = (a.m32 - l31 * l21) / l22;
    let d3 = a.m33 - l31 * l31 - l32 * l32;
    if !ok(d3) {
        return fail;
    }
    let l33 = d3.fsqrt();
    // Forward then back substitution.
    let y1 = b.x / l11;
    let y2 = (b.y - l21 * y1) / l22;
    let y3 = (b.z - l31 * y1 - l32 * y2) / l33;
    let x3 = y3 / l33;
    let x2 = (y2 - l32 * x3) / l22;
    let x1 = (y1 - l21 * x2 - l31 * x3) / l11;
    (Vector3::new(x1, x2, x3), SolveStatus::Ok)
}

/// Rotation maximising tr(Q^T B) over SO(3) (Horn's quaternion method). With
/// B = Σ w b a^T for current points b and reference points a, Q minimises Σ w |b − Q a|².
/// Returns `None` if the maximiser is not unique (relative eigenvalue gap below `1e3 ε`) or the
/// eigen-solver did not converge within its sweep cap.
pub fn best_fit_rotation<T: Real>(b: &Matrix3<T>) -> Option<Matrix3<T>> {
    let n = horn_matrix(b);
    if n.iter().flatten().any(|x| !x.is_finite_real()) {
        return None;
    }
    let eps = T::cast_f64(f64::EPSILON).max(T::default_epsilon());
    let Eigen4 {
        values, vectors, ..
    } = symmetric_eigen4(n, eps, JACOBI_MAX_SWEEPS)?;
    // Largest and second-largest eigenvalues.
    let mut best = 0usize;
    let mut best_val = T::min_value()?;
    for (i, v) in values.iter().enumerate() {
        if *v > best_val {
            best_val = *v;
            best = i;
        }
    }
    let mut second = T::min_value()?;
    for (i, v) in values.iter().enumerate() {
        if i != best && *v > second {
            second = *v;
        }
    }
    let scale = values.iter().fold(T::zero(), |m, v| m.max(v.abs()));
    if scale <= T::zero() || best_val - second <= scale * eps * T::cast_f64(1e3) {
        return None;
    }
    // Column `best` of the eigenvector matrix: Horn's (w, x, y, z).
    let mut q = [T::zero(); 4];
    for (qk, row) in q.iter_mut().zip(vectors.iter()) {
        *qk = *row.get(best)?;
    }
    match crate::kinematics::dcm_from_quaternion(&q) {
        (c, crate::kinematics::QuaternionStatus::Ok) => Some(c),
        (_, crate::kinematics::QuaternionStatus::Degenerate) => None,
    }
}

/// Horn's symmetric 4×4 matrix N of B (rows): its eigenvector of the largest eigenvalue is the
/// quaternion (w, x, y, z) of the best-fit rotation.
fn horn_matrix<T: Real>(b: &Matrix3<T>) -> [[T; 4]; 4] {
    // Horn's S_xy = Σ a_x b_y = B^T.
    let s = b.transpose();
    let (sxx, sxy, sxz) = (s.m11, s.m12, s.m13);
    let (syx, syy, syz) = (s.m21, s.m22, s.m23);
    let (szx, szy, szz) = (s.m31, s.m32, s.m33);
    [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ]
}

/// Sweep cap of [`symmetric_eigen4`]. Cyclic Jacobi converges quadratically once the
/// off-diagonal part is small; on Horn's 4×4 matrix both precisions need at most 5 sweeps over
/// the 20 000 test inputs (tests below). The cap, twice that, bounds the flight step's cost.
const JACOBI_MAX_SWEEPS: usize = 10;

/// The six (p, q) pairs of one cyclic Jacobi sweep over a 4×4 matrix, row by row.
const JACOBI_PAIRS: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];

/// Eigen-decomposition of a symmetric 4×4 matrix.
#[derive(Clone, Copy, Debug)]
struct Eigen4<T> {
    values: [T; 4],
    /// Rows of the orthogonal eigenvector matrix V; column j belongs to `values[j]`.
    vectors: [[T; 4]; 4],
}

/// Eigen-decomposition of a symmetric 4×4 matrix (rows) by cyclic Jacobi rotations.
/// Converged when every off-diagonal element is at most `ε` times the largest element of the
/// input (a max-norm test: squares would overflow or underflow for f32 inputs far from unity);
/// `None` if that is not reached within `max_sweeps` (flight: [`JACOBI_MAX_SWEEPS`]). Bounded,
/// allocation-free and panic-free: every element access is checked and the rotations cannot
/// divide by zero.
fn symmetric_eigen4<T: Real>(mut a: [[T; 4]; 4], eps: T, max_sweeps: usize) -> Option<Eigen4<T>> {
    let (zero, one) = (T::zero(), T::one());
    let mut v = [[zero; 4]; 4];
    for (k, row) in v.iter_mut().enumerate() {
        *row.get_mut(k)? = one;
    }
    let tol = a.iter().flatten().fold(zero, |m, x| m.max(x.abs())) * eps;
    let mut sweeps = 0;
    while off_diagonal_max(&a) > tol {
        if sweeps == max_sweeps {
            return None;
        }
        for (p, q) in JACOBI_PAIRS {
            jacobi_rotate(&mut a, &mut v, p, q)?;
        }
        sweeps += 1;
    }
    let mut values = [zero; 4];
    for (k, (value, row)) in values.iter_mut().zip(a.iter()).enumerate() {
        *value = *row.get(k)?;
    }
    Some(Eigen4 { values, vectors: v })
}

/// Largest magnitude in the strictly upper triangle (the matrix is kept symmetric).
fn off_diagonal_max<T: Real>(a: &[[T; 4]; 4]) -> T {
    a.iter()
        .enumerate()
        .flat_map(|(i, row)| row.iter().skip(i + 1))
        .fold(T::zero(), |m, x| m.max(x.abs()))
}

/// The elements `p < q` of a 4-array, both mutable; `None` unless `p < q < 4`.
fn pair_mut<U>(a: &mut [U; 4], p: usize, q: usize) -> Option<(&mut U, &mut U)> {
    let (lo, hi) = a.split_at_mut_checked(q)?;
    Some((lo.get_mut(p)?, hi.first_mut()?))
}

/// Plane rotation of the pair (x, y): (c x − s y, s x + c y).
fn rotate_pair<T: Real>(x: &mut T, y: &mut T, c: T, s: T) {
    let (xp, yq) = (*x, *y);
    *x = c * xp - s * yq;
    *y = s * xp + c * yq;
}

/// One Jacobi rotation A ← Pᵀ A P, V ← V P annihilating a_pq (p < q). The angle follows the
/// symmetric Schur decomposition with the smaller root t = tan φ (|φ| ≤ π/4), so the rotation
/// stays close to the identity; the 2×2 block is then set to its exact rotated value.
fn jacobi_rotate<T: Real>(
    a: &mut [[T; 4]; 4],
    v: &mut [[T; 4]; 4],
    p: usize,
    q: usize,
) -> Option<()> {
    let app = *a.get(p)?.get(p)?;
    let aqq = *a.get(q)?.get(q)?;
    let apq = *a.get(p)?.get(q)?;
    if apq == T::zero() {
        return Some(());
    }
    let one = T::one();
    let theta = (aqq - app) / (apq + apq);
    // θ² overflowing to ∞ gives t = 0: a_pq is then negligible against a_qq − a_pp.
    let sign = if theta >= T::zero() { one } else { -one };
    let t = sign / (theta.abs() + (theta * theta + one).fsqrt());
    let c = one / (t * t + one).fsqrt();
    let s = t * c;
    {
        let (rp, rq) = pair_mut(a, p, q)?;
        for (x, y) in rp.iter_mut().zip(rq.iter_mut()) {
            rotate_pair(x, y, c, s);
        }
    }
    for row in a.iter_mut().chain(v.iter_mut()) {
        let (x, y) = pair_mut(row, p, q)?;
        rotate_pair(x, y, c, s);
    }
    *a.get_mut(p)?.get_mut(p)? = app - t * apq;
    *a.get_mut(q)?.get_mut(q)? = aqq + t * apq;
    *a.get_mut(p)?.get_mut(q)? = T::zero();
    *a.get_mut(q)?.get_mut(p)? = T::zero();
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;
    use crate::kinematics::exp_so3;
    use nalgebra::{Matrix4, SymmetricEigen};

    /// An independent reference: nalgebra's iterative symmetric eigen solver on the same Horn
    /// matrix (rotation, relative gap (λ1 − λ2) / max |λ|).
    fn reference_fit<T: Real>(b: &Matrix3<T>) -> (Option<Matrix3<T>>, f64) {
        let rows = horn_matrix(b);
        let n = Matrix4::from_fn(|i, j| rows[i][j]);
        let eps = T::default_epsilon();
        let eig = SymmetricEigen::try_new(n, eps, 1000).unwrap();
        let mut idx = [0usize, 1, 2, 3];
        idx.sort_by(|&i, &j| eig.eigenvalues[j].partial_cmp(&eig.eigenvalues[i]).unwrap());
        let scale = eig
            .eigenvalues
            .iter()
            .fold(0.0f64, |m, v| m.max(v.as_f64().abs()));
        let gap = (eig.eigenvalues[idx[0]] - eig.eigenvalues[idx[1]]).as_f64() / scale;
        if gap <= 1e3 * eps.as_f64() {
            return (None, gap);
        }
        let q = eig.eigenvectors.column(idx[0]);
        let (c, _) = crate::kinematics::dcm_from_quaternion(&[q[0], q[1], q[2], q[3]]);
        (Some(c), gap)
    }

    /// xorshift64*: a fixed, dependency-free stream of test inputs.
    struct Rng(u64);
    impl Rng {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            let r = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
            (r >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
        fn vector(&mut self) -> Vector3<f64> {
            Vector3::new(self.uniform(), self.uniform(), self.uniform())
        }
        fn rotation(&mut self, max_angle: f64) -> Matrix3<f64> {
            let axis = self.vector();
            let angle = max_angle * (0.5 * (self.uniform() + 1.0));
            exp_so3(&(axis * (angle / axis.norm().max(1e-300))))
        }
    }

    /// B = Σ w (Q a + noise) aᵀ for one of several input families, including near-degenerate
    /// ones (near-collinear points, rotations near π, arbitrary and badly scaled B).
    fn sample(rng: &mut Rng, k: usize) -> Matrix3<f64> {
        let family = k % 8;
        let q = match family {
            3 => {
                let angle = core::f64::consts::PI - 1e-4 * rng.uniform().abs();
                exp_so3(&(rng.vector().normalize() * angle))
            }
            4 => rng.rotation(1e-3),
            _ => rng.rotation(core::f64::consts::PI),
        };
        if family == 5 {
            return Matrix3::from_fn(|_, _| rng.uniform());
        }
        let count = 3 + (k / 8) % 5;
        let spread = match family {
            1 => Vector3::new(1.0, 1.0, 0.0),
            2 => Vector3::new(1.0, 10f64.powf(-3.0 - 4.0 * (rng.uniform() + 1.0)), 1e-9),
            _ => Vector3::new(1.0, 1.0, 1.0),
        };
        let noise = match family {
            4 => 1e-9,
            6 => 0.3,
            _ => 0.01 * (rng.uniform() + 1.0),
        };
        let mut b = Matrix3::zeros();
        for _ in 0..count {
            let a = rng.vector().component_mul(&spread);
            let w = 1.0 + rng.uniform();
            b += (q * a + rng.vector() * noise) * a.transpose() * w;
        }
        if family == 7 {
            b *= 10f64.powf(20.0 * rng.uniform());
        }
        b
    }

    #[test]
    fn jacobi_eigen4_is_accurate_and_bounded() {
        let mut rng = Rng(0x1234_5678_9abc_def1);
        // Half the flight cap suffices everywhere.
        let sweeps = JACOBI_MAX_SWEEPS / 2;
        let (mut worst_res64, mut worst_res32) = (0.0f64, 0.0f64);
        for k in 0..20_000 {
            let b = sample(&mut rng, k);
            let n64 = horn_matrix(&b);
            let e = symmetric_eigen4(n64, f64::EPSILON, sweeps).unwrap();
            let n32 = horn_matrix(&b.map(|x| x as f32));
            let e32 = symmetric_eigen4(n32, f32::EPSILON, sweeps).unwrap();
            // N V = V Λ and Vᵀ V = 𝕀, relative to |N| and in units of ε.
            let check = |n: [[f64; 4]; 4], vals: [f64; 4], v: [[f64; 4]; 4], eps: f64| {
                let nm = Matrix4::from_fn(|i, j| n[i][j]);
                let vm = Matrix4::from_fn(|i, j| v[i][j]);
                let lm = Matrix4::from_diagonal(&vals.into());
                let res = (nm * vm - vm * lm).norm() / nm.norm().max(1e-300);
                let orth = (vm.transpose() * vm - Matrix4::identity()).norm();
                res.max(orth) / eps
            };
            worst_res64 = worst_res64.max(check(n64, e.values, e.vectors, f64::EPSILON));
            let up = |a: [[f32; 4]; 4]| a.map(|r| r.map(f64::from));
            worst_res32 = worst_res32.max(check(
                up(n32),
                e32.values.map(f64::from),
                up(e32.vectors),
                f64::from(f32::EPSILON),
            ));
        }
        std::println!(
            "Jacobi 4x4 within {sweeps} sweeps; worst residual f64 {worst_res64:.1} eps, \
             f32 {worst_res32:.1} eps"
        );
        assert!(worst_res64 < 20.0 && worst_res32 < 20.0);
    }

    #[test]
    fn jacobi_fit_agrees_with_the_nalgebra_reference() {
        let mut rng = Rng(0x0ddb_a11c_afe0_1234);
        // Worst |ΔR|_F · gap / ε over the agreeing cases (a rotation's error from an
        // eigenvector error scales as ε / relative gap).
        let (mut worst64, mut worst32_vs64, mut worst32_vs32) = (0.0f64, 0.0f64, 0.0f64);
        let (mut cases, mut rejected, mut disagree_near_threshold) = (0, 0, 0);
        for k in 0..20_000 {
            let b = sample(&mut rng, k);
            let b32 = b.map(|x| x as f32);
            let (ref64, gap) = reference_fit(&b);
            let (ref32, gap32) = reference_fit(&b32);
            let new64 = best_fit_rotation(&b);
            let new32 = best_fit_rotation(&b32);
            cases += 1;
            let eps32 = f64::from(f32::EPSILON);
            match (ref64, new64) {
                (Some(r), Some(n)) => worst64 = worst64.max((r - n).norm() * gap / f64::EPSILON),
                (None, None) => rejected += 1,
                _ => {
                    // Only a case at the uniqueness threshold itself may go either way.
                    assert!(gap < 2e3 * f64::EPSILON, "k {k}: gap {gap:e}");
                    disagree_near_threshold += 1;
                }
            }
            match (ref64, new32) {
                (Some(r), Some(n)) if gap > 1e4 * eps32 => {
                    let d = (r - n.map(f64::from)).norm();
                    worst32_vs64 = worst32_vs64.max(d * gap / eps32);
                }
                (Some(_), None) => assert!(gap < 1e4 * eps32, "k {k}: gap {gap:e}"),
                _ => {}
            }
            match (ref32, new32) {
                (Some(r), Some(n)) => {
                    let d = (r - n).norm() as f64;
                    worst32_vs32 = worst32_vs32.max(d * gap32.max(gap) / eps32);
                }
                (None, None) => {}
                _ => assert!(gap32 < 2e3 * eps32 || gap < 2e3 * eps32, "k {k}: {gap32:e}"),
            }
        }
        std::println!(
            "{cases} cases, {rejected} rejected by both, {disagree_near_threshold} at the threshold; \
             worst |dR| gap/eps: f64 vs nalgebra f64 {worst64:.2}, f32 vs nalgebra f64 \
             {worst32_vs64:.2}, f32 vs nalgebra f32 {worst32_vs32:.2}"
        );
        assert!(worst64 < 50.0 && worst32_vs64 < 50.0 && worst32_vs32 < 50.0);
    }
}
