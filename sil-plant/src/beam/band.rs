//! Banded matrix with in-place LU factorisation (partial pivoting), LAPACK `gbtrf` layout.
//!
//! The beam unknowns are ordered node/element/node/…, so the Jacobian is banded with half
//! bandwidth 14 (docs/theory/beam.md §6): factorisation costs O(n), no allocation after `new`.

/// Error of a banded factorisation.
#[derive(Debug, Clone, PartialEq)]
pub struct SingularMatrix {
    /// Column where a zero pivot was met.
    pub column: usize,
}

/// Square banded matrix, `kl` sub- and `ku` super-diagonals, with room for pivoting fill-in.
#[derive(Debug, Clone)]
pub struct BandMatrix {
    n: usize,
    kl: usize,
    ku: usize,
    ld: usize,
    a: Vec<f64>,
    piv: Vec<usize>,
    /// After factorisation: number of stored sub-diagonal entries of L in column k up to and
    /// including its last non-zero (entries beyond are exact zeros).
    l_len: Vec<usize>,
    /// After factorisation: number of stored entries of U above the diagonal in column k from
    /// its first non-zero (entries above are exact zeros).
    u_len: Vec<usize>,
}

impl BandMatrix {
    /// Zero matrix of size `n`.
    pub fn new(n: usize, kl: usize, ku: usize) -> Self {
        let ld = 2 * kl + ku + 1;
        BandMatrix {
            n,
            kl,
            ku,
            ld,
            a: vec![0.0; ld * n],
            piv: vec![0; n],
            l_len: vec![0; n],
            u_len: vec![0; n],
        }
    }
    /// Dimension.
    pub fn n(&self) -> usize {
        self.n
    }
    #[inline]
    fn idx(&self, i: usize, j: usize) -> usize {
        (self.kl + self.ku + i - j) + j * self.ld
    }
    /// Sets all entries to zero (keeps the allocation).
    pub fn clear(&mut self) {
        self.a.iter_mut().for_each(|x| *x = 0.0);
    }
    /// True if (i, j) lies inside the stored band.
    #[inline]
    pub fn in_band(&self, i: usize, j: usize) -> bool {
        i < self.n && j < self.n && i <= j + self.kl && j <= i + self.ku
    }
    /// Adds `v` at (i, j); panics outside the band (a structural bug).
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        assert!(self.in_band(i, j), "entry ({i},{j}) outside band");
        let k = self.idx(i, j);
        self.a[k] += v;
    }
    /// Entry (i, j) (zero outside the band). Valid before factorisation.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        if self.in_band(i, j) {
            self.a[self.idx(i, j)]
        } else {
            0.0
        }
    }
    /// y = A x (before factorisation).
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        for (i, yi) in y.iter_mut().enumerate().take(self.n) {
            let j0 = i.saturating_sub(self.kl);
            let j1 = (i + self.ku).min(self.n - 1);
            *yi = (j0..=j1).map(|j| self.a[self.idx(i, j)] * x[j]).sum();
        }
    }
    /// In-place LU with partial pivoting.
    pub fn factorize(&mut self) -> Result<(), SingularMatrix> {
        let n = self.n;
        let (kl, ku) = (self.kl, self.ku);
        for k in 0..n {
            let imax = (k + kl).min(n - 1);
            let mut p = k;
            let mut best = self.a[self.idx(k, k)].abs();
            for i in k + 1..=imax {
                let v = self.a[self.idx(i, k)].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            self.piv[k] = p;
            if best == 0.0 || !best.is_finite() {
                return Err(SingularMatrix { column: k });
            }
            let jmax = (k + kl + ku).min(n - 1);
            if p != k {
                for j in k..=jmax {
                    let (a, b) = (self.idx(k, j), self.idx(p, j));
                    self.a.swap(a, b);
                }
            }
            let inv = 1.0 / self.a[self.idx(k, k)];
            for i in k + 1..=imax {
                let ik = self.idx(i, k);
                let l = self.a[ik] * inv;
                self.a[ik] = l;
                if l != 0.0 {
                    for j in k + 1..=jmax {
                        let kj = self.a[self.idx(k, j)];
                        let ij = self.idx(i, j);
                        self.a[ij] -= l * kj;
                    }
                }
            }
        }
        // Extents of the non-zero parts of the stored L and U columns: the triangular solves
        // skip exact zeros (identical results, fewer operations; block sparsity and rare
        // pivoting leave much of the band empty).
        let (ld, d) = (self.ld, kl + ku);
        for k in 0..n {
            let col = &self.a[k * ld..(k + 1) * ld];
            let m = kl.min(n - 1 - k);
            self.l_len[k] = (1..=m).rev().find(|&i| col[d + i] != 0.0).unwrap_or(0);
            let mu = d.min(k);
            self.u_len[k] = (1..=mu).rev().find(|&i| col[d - i] != 0.0).unwrap_or(0);
        }
        Ok(())
    }
    /// Solves A x = b in place after [`factorize`](Self::factorize).
    ///
    /// Both triangular sweeps run down the stored columns (contiguous in this layout), so the
    /// inner loops are plain slice operations.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.n;
        let (ld, d) = (self.ld, self.kl + self.ku); // d: row offset of the diagonal inside a stored column
        for k in 0..n {
            let p = self.piv[k];
            if p != k {
                b.swap(k, p);
            }
            let m = self.l_len[k];
            if m > 0 {
                let bk = b[k];
                let col = &self.a[k * ld + d + 1..k * ld + d + 1 + m];
                for (bi, l) in b[k + 1..k + 1 + m].iter_mut().zip(col) {
                    *bi -= l * bk;
                }
            }
        }
        for k in (0..n).rev() {
            let bk = b[k] / self.a[k * ld + d];
            b[k] = bk;
            let m = self.u_len[k];
            if m > 0 {
                // U(i, k) for i = k − m .. k − 1 sits at rows d − m .. d − 1 of column k.
                let col = &self.a[k * ld + d - m..k * ld + d];
                for (bi, u) in b[k - m..k].iter_mut().zip(col) {
                    *bi -= u * bk;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_lu_solves_with_pivoting() {
        let n = 40;
        let (kl, ku) = (3, 2);
        let mut a = BandMatrix::new(n, kl, ku);
        let mut seed = 1u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 33) as f64 / (1u64 << 31) as f64) - 0.5
        };
        for i in 0..n {
            for j in i.saturating_sub(kl)..=(i + ku).min(n - 1) {
                // Small diagonal forces pivoting.
                a.add(i, j, if i == j { 1e-3 * rnd() } else { rnd() });
            }
        }
        let x: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut b = vec![0.0; n];
        a.mul_vec(&x, &mut b);
        a.factorize().unwrap();
        a.solve_in_place(&mut b);
        let err = x
            .iter()
            .zip(&b)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-9, "err {err}");
    }

    #[test]
    fn zero_skipping_solve_equals_dense_elimination() {
        // Block-sparse band (empty corners inside the band, no pivoting needed) and a column
        // that forces one row swap: the skipped entries are exact zeros, so the banded solve
        // must agree with dense Gaussian elimination to round-off.
        let n = 30;
        let (kl, ku) = (4, 4);
        let mut a = BandMatrix::new(n, kl, ku);
        let mut dense = vec![vec![0.0; n]; n];
        for i in 0..n {
            for j in i.saturating_sub(kl)..=(i + ku).min(n - 1) {
                let v = if i == j {
                    if i == 11 {
                        1e-6
                    } else {
                        4.0 + (i as f64).cos()
                    }
                } else if (i / 5 == j / 5) || (i + j) % 3 == 0 {
                    ((i * 7 + j * 3) as f64).sin()
                } else {
                    0.0
                };
                if v != 0.0 {
                    a.add(i, j, v);
                    dense[i][j] = v;
                }
            }
        }
        let x: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * i as f64).collect();
        let mut b = vec![0.0; n];
        a.mul_vec(&x, &mut b);
        let mut rhs = b.clone();
        a.factorize().unwrap();
        assert!(
            a.l_len
                .iter()
                .zip(&a.u_len)
                .any(|(l, u)| *l < kl || *u < kl + ku)
        );
        a.solve_in_place(&mut b);
        // Dense elimination with partial pivoting.
        for k in 0..n {
            let p = (k..n)
                .max_by(|&i, &j| dense[i][k].abs().total_cmp(&dense[j][k].abs()))
                .unwrap();
            dense.swap(k, p);
            rhs.swap(k, p);
            for i in k + 1..n {
                let f = dense[i][k] / dense[k][k];
                for j in k..n {
                    dense[i][j] -= f * dense[k][j];
                }
                rhs[i] -= f * rhs[k];
            }
        }
        for k in (0..n).rev() {
            let s: f64 = (k + 1..n).map(|j| dense[k][j] * rhs[j]).sum();
            rhs[k] = (rhs[k] - s) / dense[k][k];
        }
        for i in 0..n {
            assert!((b[i] - x[i]).abs() < 1e-9, "{i}: {} vs {}", b[i], x[i]);
            assert!(
                (b[i] - rhs[i]).abs() < 1e-9,
                "{i}: {} vs dense {}",
                b[i],
                rhs[i]
            );
        }
    }
}
