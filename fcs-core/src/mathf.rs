//! Single-precision sine, cosine and hypot computed entirely in f32.
//!
//! libm's `sinf`/`cosf` reduce the argument and evaluate their kernels in f64, which a
//! single-precision FPU (Cortex-M4F) runs as soft-double library calls; `hypotf` also squares in
//! f64. These versions use only f32 additions, multiplications and (for hypot) one division and
//! the correctly rounded square root, in a fixed order (Rust does not contract to FMA), so they
//! give the same bits on the host and on the flight processor.
//!
//! Method: Cody–Waite reduction x = k·π/2 + r, |r| ≤ π/4, with π/2 split into four f32 parts
//! (12, 12, 12 and 24 significant bits: k·part is exact for |k| < 2¹² and the sum carries ~70
//! bits of π/2), then near-minimax polynomials on |r| ≤ π/4 (Chebyshev fits in r², rounded to
//! f32): sin r = r + r³·P(r²) (P of degree 3), cos r = 1 − r²/2 + r⁴·Q(r²) (Q of degree 2),
//! with the rounding error of 1 − r²/2 recovered. Arguments beyond [`REDUCTION_LIMIT`] (never
//! met by the controller's angles) and non-finite ones go to libm. Measured accuracy against an
//! f64 reference (tests): sin 0.76 ulp, cos 0.78 ulp over |x| ≤ 64; hypot 1.06 ulp.

/// Largest |x| reduced here: |k| = |x|·2/π stays below 2¹², where k·part is exact.
pub const REDUCTION_LIMIT: f32 = 6000.0;

/// 2/π rounded to f32.
const FRAC_2_PI: f32 = f32::from_bits(0x3f22_f983);
/// π/2 = PIO2_1 + PIO2_2 + PIO2_3 + PIO2_4 (+ 2·10⁻²¹).
const PIO2_1: f32 = f32::from_bits(0x3fc9_1000);
const PIO2_2: f32 = f32::from_bits(0xb695_7000);
const PIO2_3: f32 = f32::from_bits(0xb06f_5000);
const PIO2_4: f32 = f32::from_bits(0x298c_234c);

/// (sin r − r) / r³ ≈ S1 + S2 z + S3 z² + S4 z³, z = r², |r| ≤ π/4.
const S1: f32 = -0.166_666_67;
const S2: f32 = 0.008_333_332;
const S3: f32 = -0.000_198_400_87;
const S4: f32 = 2.724_992_6e-6;
/// (cos r − 1 + r²/2) / r⁴ ≈ C1 + C2 z + C3 z², z = r², |r| ≤ π/4.
const C1: f32 = 0.041_666_664;
const C2: f32 = -0.001_388_830_2;
const C3: f32 = 2.454_794_2e-5;

/// Below this |x|, sin x rounds to x and cos x to 1 (x²/6 and x²/2 are below half an ulp).
const TINY: f32 = 1.0 / 4096.0;

/// sin(hi + lo) for |hi| ≤ π/4 (slightly more after reduction), |lo| ≤ ulp(hi): the tail
/// enters to first order, lo · cos hi.
fn sin_kernel(hi: f32, lo: f32) -> f32 {
    let z = hi * hi;
    let p = S1 + z * (S2 + z * (S3 + z * S4));
    hi + ((hi * z) * p + lo * (1.0 - 0.5 * z))
}

/// cos(hi + lo) for |hi| ≤ π/4, |lo| ≤ ulp(hi): the tail enters as −lo · hi.
fn cos_kernel(hi: f32, lo: f32) -> f32 {
    let z = hi * hi;
    let q = C1 + z * (C2 + z * C3);
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    // 1 − w is exact (w ∈ [0.69, 1]), so ((1 − w) − hz) is the rounding error of w.
    w + (((1.0 - w) - hz) + ((z * z) * q - hi * lo))
}

/// s + e = a + b exactly (Knuth's two-sum; no ordering of |a|, |b| needed).
fn two_sum(a: f32, b: f32) -> (f32, f32) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// x = k·π/2 + hi + lo: (k mod 4, hi, lo) with |lo| ≤ ulp(hi), for |x| ≤ [`REDUCTION_LIMIT`].
/// The reduced argument is kept as an unevaluated f32 pair: rounding it to one f32 alone
/// would cost up to 1.5 ulp of the result.
#[allow(clippy::cast_possible_truncation, clippy::cast_precision_loss)]
fn reduce(x: f32) -> (i32, f32, f32) {
    if x.abs() <= core::f32::consts::FRAC_PI_4 {
        return (0, x, 0.0);
    }
    let t = x * FRAC_2_PI;
    // Round half away from zero; `as` saturates and maps NaN to 0, so it cannot fail.
    let k = (t + if t < 0.0 { -0.5 } else { 0.5 }) as i32;
    let kf = k as f32;
    // x − k·PIO2_1 is exact (Sterbenz), as are k·PIO2_1..3 for |k| < 2¹²; the two-sums keep
    // the rounding errors of the two subtractions that matter.
    let (s, e) = two_sum(x - kf * PIO2_1, -(kf * PIO2_2));
    let tail = (e - kf * PIO2_3) - kf * PIO2_4;
    let (hi, lo) = two_sum(s, tail);
    (k & 3, hi, lo)
}

/// True when [`reduce`] applies (also false for NaN and ±∞).
fn reducible(x: f32) -> bool {
    x.abs() <= REDUCTION_LIMIT
}

// The libm fallbacks stay out of line: inlined, their f64 arithmetic (soft-double calls on a
// single-precision FPU) would bloat every caller for a branch the controller never takes.
#[cold]
#[inline(never)]
fn sin_libm(x: f32) -> f32 {
    libm::sinf(x)
}

#[cold]
#[inline(never)]
fn cos_libm(x: f32) -> f32 {
    libm::cosf(x)
}

#[cold]
#[inline(never)]
fn sin_cos_libm(x: f32) -> (f32, f32) {
    libm::sincosf(x)
}

/// Sine (rad).
pub fn sin(x: f32) -> f32 {
    if !reducible(x) {
        return sin_libm(x);
    }
    if x.abs() < TINY {
        return x;
    }
    match reduce(x) {
        (0, hi, lo) => sin_kernel(hi, lo),
        (1, hi, lo) => cos_kernel(hi, lo),
        (2, hi, lo) => -sin_kernel(hi, lo),
        (_, hi, lo) => -cos_kernel(hi, lo),
    }
}

/// Cosine (rad).
pub fn cos(x: f32) -> f32 {
    if !reducible(x) {
        return cos_libm(x);
    }
    if x.abs() < TINY {
        return 1.0;
    }
    match reduce(x) {
        (0, hi, lo) => cos_kernel(hi, lo),
        (1, hi, lo) => -sin_kernel(hi, lo),
        (2, hi, lo) => -cos_kernel(hi, lo),
        (_, hi, lo) => sin_kernel(hi, lo),
    }
}

/// (sin x, cos x), one reduction; bit-identical to ([`sin`], [`cos`]).
pub fn sin_cos(x: f32) -> (f32, f32) {
    if !reducible(x) {
        return sin_cos_libm(x);
    }
    if x.abs() < TINY {
        return (x, 1.0);
    }
    let (n, hi, lo) = reduce(x);
    let (s, c) = (sin_kernel(hi, lo), cos_kernel(hi, lo));
    match n {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// 2⁶⁰, 2⁻⁶⁰, 2⁷⁰, 2⁻⁷⁰: hypot's exact power-of-two rescaling.
const TWO_P60: f32 = f32::from_bits((127 + 60) << 23);
const TWO_M60: f32 = f32::from_bits((127 - 60) << 23);
const TWO_P70: f32 = f32::from_bits((127 + 70) << 23);
const TWO_M70: f32 = f32::from_bits((127 - 70) << 23);

/// √(x² + y²) without overflow or underflow of the squares: both magnitudes are rescaled by
/// an exact power of two when the larger is outside [2⁻⁶⁰, 2⁶⁰]. ±∞ in either argument gives
/// +∞ (also with a NaN), as IEEE `hypot` does.
pub fn hypot(x: f32, y: f32) -> f32 {
    let (a, b) = (x.abs(), y.abs());
    if a == f32::INFINITY || b == f32::INFINITY {
        return f32::INFINITY;
    }
    let big = if a >= b { a } else { b };
    let (scale, unscale) = if big > TWO_P60 {
        (TWO_M70, TWO_P70)
    } else if big < TWO_M60 {
        (TWO_P70, TWO_M70)
    } else {
        (1.0, 1.0)
    };
    let (a, b) = (a * scale, b * scale);
    fpu_math::sqrt_f32(a * a + b * b) * unscale
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    /// |got − want| in units of the f32 ulp at the correctly rounded `want`.
    fn ulps(got: f32, want: f64) -> f64 {
        let w = want as f32;
        let ulp = if w == 0.0 {
            f64::from(f32::from_bits(1))
        } else {
            let next = f32::from_bits(w.abs().to_bits() + 1);
            f64::from(next) - f64::from(w.abs())
        };
        (f64::from(got) - want).abs() / ulp
    }

    /// Every 31st f32 in |x| ≤ 64 (≈ 7·10⁷ values of the ≈ 2·10⁹), plus the 2000 f32 around
    /// each multiple of π/2 there, where the reduction cancels most: worst error against the
    /// f64 libm reference (≲ 10⁻¹⁶ relative, far below an f32 ulp).
    #[test]
    fn sin_cos_within_one_ulp_over_the_controller_range() {
        let mut worst = (0.0f64, 0.0f64, 0.0f32, 0.0f32);
        let mut check = |x: f32| {
            let (s, c) = sin_cos(x);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (sin(x).to_bits(), cos(x).to_bits())
            );
            let xs = f64::from(x);
            let (es, ec) = (ulps(s, libm::sin(xs)), ulps(c, libm::cos(xs)));
            if es > worst.0 {
                worst.0 = es;
                worst.2 = x;
            }
            if ec > worst.1 {
                worst.1 = ec;
                worst.3 = x;
            }
        };
        let top = 64.0f32.to_bits();
        let mut bits = 0u32;
        while bits <= top {
            let x = f32::from_bits(bits);
            check(x);
            check(-x);
            bits += 31;
        }
        for k in 1..41 {
            let centre = (f64::from(k) * core::f64::consts::FRAC_PI_2) as f32;
            let c = centre.to_bits();
            for b in c - 1000..c + 1000 {
                check(f32::from_bits(b));
                check(-f32::from_bits(b));
            }
        }
        std::println!(
            "max error: sin {:.3} ulp (x = {:e}), cos {:.3} ulp (x = {:e})",
            worst.0,
            worst.2,
            worst.1,
            worst.3
        );
        assert!(worst.0 <= 1.0 && worst.1 <= 1.0, "{worst:?}");
    }

    #[test]
    fn sin_cos_edges() {
        assert_eq!(sin(0.0).to_bits(), 0);
        assert_eq!(sin(-0.0).to_bits(), (-0.0f32).to_bits());
        assert_eq!(cos(0.0), 1.0);
        assert!(sin(f32::NAN).is_nan() && cos(f32::INFINITY).is_nan());
        // Beyond the reduction limit libm takes over, still accurate.
        let x = 1.0e6f32;
        assert!(ulps(sin(x), libm::sin(f64::from(x))) <= 1.0);
        assert!(ulps(cos(x), libm::cos(f64::from(x))) <= 1.0);
        let s = REDUCTION_LIMIT;
        assert!(ulps(sin(s), libm::sin(f64::from(s))) <= 1.0);
    }

    #[test]
    fn hypot_is_accurate_and_does_not_overflow() {
        let mut worst = 0.0f64;
        let mut bits = 0x3000_0000u32;
        while bits < 0x4f00_0000 {
            let x = f32::from_bits(bits);
            let y = f32::from_bits(bits.rotate_left(7) & 0x4eff_ffff);
            let want = f64::from(x).hypot(f64::from(y));
            worst = worst.max(ulps(hypot(x, y), want));
            bits += 9973;
        }
        std::println!("hypot max error {worst:.3} ulp");
        assert!(worst <= 1.1);
        assert_eq!(hypot(3.0e30, 4.0e30), 5.0e30);
        assert_eq!(hypot(f32::INFINITY, f32::NAN), f32::INFINITY);
        assert!(hypot(f32::NAN, 1.0).is_nan());
        assert_eq!(hypot(0.0, -2.0), 2.0);
    }
}
