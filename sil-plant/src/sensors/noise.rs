//! Seeded random numbers for the sensor models: uniform and Gaussian samples from ChaCha8.
//!
//! Gaussian samples use the Box–Muller transform on pairs of uniform samples (no `rand_distr` in
//! the workspace); the second sample of each pair is kept for the next call, so the stream is a
//! pure function of the seed and the number of draws.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

/// A seeded stream of uniform and standard-normal samples.
#[derive(Clone, Debug)]
pub struct NoiseStream {
    rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl NoiseStream {
    /// The stream for `seed` and a channel id: each channel draws from its own stream (seed mixed
    /// with the id by a SplitMix64 step), so enabling noise on one channel does not change the
    /// samples of another.
    pub fn new(seed: u64, channel: u64) -> Self {
        let mut z = seed ^ channel.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        Self {
            rng: ChaCha8Rng::seed_from_u64(z),
            spare: None,
        }
    }

    /// Uniform sample in the open interval (0, 1): 53 random bits, offset by half a unit so that
    /// neither end is reached (Box–Muller takes a logarithm).
    pub fn uniform(&mut self) -> f64 {
        let bits = self.rng.next_u64() >> 11;
        (bits as f64 + 0.5) * (1.0 / 9_007_199_254_740_992.0)
    }

    /// Standard-normal sample (mean 0, standard deviation 1), Box–Muller.
    pub fn standard_normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1 = self.uniform();
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }

    /// `std_dev` times a standard-normal sample; no draw at all when `std_dev` is zero, so a
    /// noise-free channel consumes nothing.
    pub fn gaussian(&mut self, std_dev: f64) -> f64 {
        if std_dev == 0.0 {
            0.0
        } else {
            std_dev * self.standard_normal()
        }
    }

    /// True with probability `p` (no draw when `p` is zero).
    pub fn bernoulli(&mut self, p: f64) -> bool {
        p > 0.0 && self.uniform() < p
    }
}
