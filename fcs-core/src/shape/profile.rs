//! The measured curvature along the span: valid stations compacted, interpolated (linear or
//! cubic Hermite) and extrapolated toward the tips.

use super::{Extrapolation, Interpolation, MAX_ABS_CURVATURE_PER_M, WingGeometry};
use crate::Real;
use crate::real::zero_vector3;
use nalgebra::Vector3;

/// Valid stations compacted and sorted (workspace of the reconstruction).
#[derive(Clone, Copy, Debug)]
pub struct CurvatureProfile<T, const NS: usize> {
    pub(super) count: usize,
    pub(super) s_m: [T; NS],
    kappa_b_per_m: [Vector3<T>; NS],
    slope_b_per_m2: [Vector3<T>; NS],
    extrapolation: Extrapolation,
    pub(super) interpolation: Interpolation,
    tip_right_m: T,
    tip_left_m: T,
}

/// Derivative at `x` of the quadratic through (x0, y0), (x1, y1), (x2, y2) (distinct abscissae).
fn quadratic_slope<T: Real>(
    x: T,
    (x0, x1, x2): (T, T, T),
    (y0, y1, y2): (Vector3<T>, Vector3<T>, Vector3<T>),
) -> Vector3<T> {
    let two = T::cast_f64(2.0);
    y0 * ((two * x - x1 - x2) / ((x0 - x1) * (x0 - x2)))
        + y1 * ((two * x - x0 - x2) / ((x1 - x0) * (x1 - x2)))
        + y2 * ((two * x - x0 - x1) / ((x2 - x0) * (x2 - x1)))
}

impl<T: Real, const NS: usize> Default for CurvatureProfile<T, NS> {
    fn default() -> Self {
        Self {
            count: 0,
            s_m: [T::zero(); NS],
            kappa_b_per_m: [Vector3::zeros(); NS],
            slope_b_per_m2: [Vector3::zeros(); NS],
            extrapolation: Extrapolation::TaperToTip,
            interpolation: Interpolation::Linear,
            tip_right_m: T::one(),
            tip_left_m: -T::one(),
        }
    }
}

impl<T: Real, const NS: usize> CurvatureProfile<T, NS> {
    /// No station, all entries zero: storage for [`Self::build`] (built at compile time).
    pub(crate) const fn blank() -> Self {
        Self {
            count: 0,
            s_m: [T::ZERO; NS],
            kappa_b_per_m: [zero_vector3(); NS],
            slope_b_per_m2: [zero_vector3(); NS],
            extrapolation: Extrapolation::TaperToTip,
            interpolation: Interpolation::Linear,
            tip_right_m: T::ZERO,
            tip_left_m: T::ZERO,
        }
    }

    /// Rebuild from one frame of measurements: station j is used if `valid[j]` and all three
    /// components of `kappa_b_per_m[j]` are finite and within ±[`MAX_ABS_CURVATURE_PER_M`].
    /// Returns the number of valid stations.
    pub fn build<const NN: usize>(
        &mut self,
        geometry: &WingGeometry<T, NS, NN>,
        kappa_b_per_m: &[Vector3<T>; NS],
        valid: &[bool; NS],
    ) -> usize {
        self.extrapolation = geometry.extrapolation;
        self.tip_right_m = geometry.right.tip_abs_arc_length_m;
        self.tip_left_m = -geometry.left.tip_abs_arc_length_m;
        let mut n = 0;
        for ((s, k), ok) in geometry
            .stations()
            .iter()
            .zip(kappa_b_per_m.iter())
            .zip(valid.iter())
        {
            if *ok
                && k.iter()
                    .all(|x| x.is_finite_real() && x.abs() <= T::cast_f64(MAX_ABS_CURVATURE_PER_M))
                && let (Some(ds), Some(dk)) = (self.s_m.get_mut(n), self.kappa_b_per_m.get_mut(n))
            {
                *ds = *s;
                *dk = *k;
                n += 1;
            }
        }
        self.count = n;
        self.interpolation = geometry.interpolation;
        if self.interpolation == Interpolation::CubicHermite {
            self.compute_slopes();
        }
        n
    }

    /// Station slopes for the cubic Hermite interpolation (zero with fewer than two stations,
    /// the secant with two).
    fn compute_slopes(&mut self) {
        let n = self.count;
        let mut slopes = [Vector3::zeros(); NS];
        let pt = |i: usize| -> Option<(T, Vector3<T>)> {
            Some((*self.s_m.get(i)?, *self.kappa_b_per_m.get(i)?))
        };
        for (j, m) in slopes.iter_mut().enumerate().take(n) {
            // Stencil: j−1, j, j+1 inside; one-sided at the ends.
            let first = if j == 0 {
                0
            } else if j + 1 >= n {
                n.saturating_sub(3)
            } else {
                j - 1
            };
            *m = match (pt(first), pt(first + 1), pt(first + 2), pt(j)) {
                (Some((x0, y0)), Some((x1, y1)), Some((x2, y2)), Some((x, _))) if n >= 3 => {
                    quadratic_slope(x, (x0, x1, x2), (y0, y1, y2))
                }
                (Some((x0, y0)), Some((x1, y1)), _, _) if n == 2 => (y1 - y0) / (x1 - x0),
                _ => Vector3::zeros(),
            };
        }
        self.slope_b_per_m2 = slopes;
    }

    /// Number of valid stations.
    pub fn valid_count(&self) -> usize {
        self.count
    }

    /// Interpolated elastic curvature at signed arc length `s` (B components, 1/m).
    pub fn at(&self, s: T) -> Vector3<T> {
        let s_list = self.s_m.get(..self.count).unwrap_or(&[]);
        let k_list = self.kappa_b_per_m.get(..self.count).unwrap_or(&[]);
        let (Some(&s_first), Some(&s_last), Some(&k_first), Some(&k_last)) =
            (s_list.first(), s_list.last(), k_list.first(), k_list.last())
        else {
            return Vector3::zeros();
        };
        if s <= s_first {
            return self.extrapolate(s, s_first, k_first, self.tip_left_m);
        }
        if s >= s_last {
            return self.extrapolate(s, s_last, k_last, self.tip_right_m);
        }
        let m_list = self.slope_b_per_m2.get(..self.count).unwrap_or(&[]);
        for ((sw, kw), mw) in s_list
            .windows(2)
            .zip(k_list.windows(2))
            .zip(m_list.windows(2))
        {
            if let ([sa, sb], [ka, kb], [ma, mb]) = (sw, kw, mw)
                && s <= *sb
            {
                let h = *sb - *sa;
                let t = (s - *sa) / h;
                return match self.interpolation {
                    Interpolation::Linear => ka + (kb - ka) * t,
                    Interpolation::CubicHermite => {
                        let (one, two, three) = (T::one(), T::cast_f64(2.0), T::cast_f64(3.0));
                        let t2 = t * t;
                        let t3 = t2 * t;
                        ka * (two * t3 - three * t2 + one)
                            + ma * ((t3 - two * t2 + t) * h)
                            + kb * (three * t2 - two * t3)
                            + mb * ((t3 - t2) * h)
                    }
                };
            }
        }
        k_last
    }

    fn extrapolate(&self, s: T, s_end: T, k_end: Vector3<T>, tip: T) -> Vector3<T> {
        match self.extrapolation {
            Extrapolation::Hold => k_end,
            Extrapolation::TaperToTip => {
                let span = tip - s_end;
                if span.abs() <= T::zero() {
                    return k_end;
                }
                let w = ((tip - s) / span).clamp(T::zero(), T::one());
                k_end * w
            }
        }
    }
}
