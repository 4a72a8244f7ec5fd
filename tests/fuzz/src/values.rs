//! Value pools of the mutators: every IEEE special, the edges of every integer width, and
//! plausible values, so that a mutation reaches both the checks and what lies behind them.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// The generator every case draws from (seeded per case: [`crate::case_rng`]).
pub type CaseRng = ChaCha8Rng;

/// An `f32` that is often special: NaN (both signs, odd payloads), ±inf, ±max, subnormal,
/// ±0, huge and tiny finite values, random bit patterns, or `base` nudged or scaled.
pub fn wild_f32(r: &mut CaseRng, base: f32) -> f32 {
    match r.random_range(0..20u32) {
        0 => f32::NAN,
        1 => -f32::NAN,
        2 => f32::from_bits(0x7fc0_0001 | r.random_range(0..0x3f_ffffu32)),
        3 => f32::INFINITY,
        4 => f32::NEG_INFINITY,
        5 => f32::MAX,
        6 => -f32::MAX,
        7 => f32::MIN_POSITIVE / 3.0,
        8 => 0.0,
        9 => -0.0,
        10 => 1e30,
        11 => -1e30,
        12 => 1e-30,
        13 => f32::from_bits(r.random::<u32>()),
        14 => r.random_range(-100.0..100.0),
        15 => r.random_range(-1e6..1e6),
        16 => -base,
        17 => base * 1e6,
        18 => base * (1.0 + f32::EPSILON * r.random_range(-4.0..4.0)),
        _ => base + r.random_range(-1.0..1.0),
    }
}

/// An `f64` that is often special (as [`wild_f32`], at double width).
pub fn wild_f64(r: &mut CaseRng, base: f64) -> f64 {
    match r.random_range(0..22u32) {
        0 => f64::NAN,
        1 => -f64::NAN,
        2 => f64::INFINITY,
        3 => f64::NEG_INFINITY,
        4 => f64::MAX,
        5 => -f64::MAX,
        6 => f64::MIN_POSITIVE / 3.0,
        7 => 0.0,
        8 => -0.0,
        9 => 1e300,
        10 => -1e300,
        11 => 1e-300,
        12 => 1e12,
        13 => 1e5 + r.random_range(0.0..1.0),
        14 => f64::from_bits(r.random::<u64>()),
        15 => r.random_range(-100.0..100.0),
        16 => r.random_range(-1e6..1e6),
        17 => -base,
        18 => base * 1e6,
        19 => base * (1.0 + f64::EPSILON * r.random_range(-4.0..4.0)),
        20 => f64::from(f32::MAX) * 2.0,
        _ => base + r.random_range(-1.0..1.0),
    }
}

/// A `u32` at an edge (0, 1, powers of two, `MAX`), near `base`, or random.
pub fn wild_u32(r: &mut CaseRng, base: u32) -> u32 {
    match r.random_range(0..12u32) {
        0 => 0,
        1 => 1,
        2 => u32::MAX,
        3 => u32::MAX - 1,
        4 => 1 << r.random_range(0..32u32),
        5 => base.wrapping_add(1),
        6 => base.wrapping_sub(1),
        7 => base.wrapping_add(r.random_range(2..64u32)),
        8 => 1 << 31,
        9 => r.random_range(0..100u32),
        _ => r.random::<u32>(),
    }
}

/// A `u64` at an edge or random.
pub fn wild_u64(r: &mut CaseRng, base: u64) -> u64 {
    match r.random_range(0..8u32) {
        0 => 0,
        1 => u64::MAX,
        2 => 1 << r.random_range(0..64u32),
        3 => base.wrapping_add(1),
        4 => base.wrapping_sub(r.random_range(1..1_000_000_000u64)),
        5 => base.wrapping_add(r.random_range(1..u64::from(u32::MAX))),
        _ => r.random::<u64>(),
    }
}

/// A random index below `len` (`len > 0`).
pub fn index(r: &mut CaseRng, len: usize) -> usize {
    r.random_range(0..len.max(1))
}
