//! Structural-mode filter of the rate feedback.
//!
//! The paper feeds the mean-axis angular velocity Ω_M (Eq. 13) straight into the rate loop
//! (Eq. 24) and the moment and force inversions (Eqs. 14, 15). On the time-marched flexible wing
//! that is not enough: the root gyro and the strain-derived shape rates are sampled at the
//! control rate without anti-alias filtering, the wing's antisymmetric elastic modes (the
//! in-plane bending and torsion modes of the seed wing have 0.2–5 % damping and frequencies of
//! 40–170 rad/s) fold into the control band, and the rate loop feeds them back through the
//! aileron and differential thrust. On the seed wing at 20 Hz this grows as a 5-Hz (period of
//! four control samples) roll/yaw oscillation from t ≈ 15 s until the flaps and ΔT saturate
//! (`docs/theory/controller.md`, "Structural-mode filter"). Flight control systems of flexible
//! aircraft filter their rate feedback for this reason (structural notch / low-pass filters);
//! a first-order low-pass with time constant τ = 0.2 s removes the instability with a phase lag
//! of atan(τ K_Ω) ≈ 11° at the rate-loop crossover K_Ω = 1 rad/s.
//!
//! Discretisation: backward Euler, y_k = y_{k−1} + α (x_k − y_{k−1}), α = dt / (τ + dt): unit DC
//! gain, monotone step response, and at the Nyquist frequency a gain dt / (2τ + dt) (0.11 for
//! τ = 0.2 s at 20 Hz).

use crate::Real;
use nalgebra::Vector3;

/// Largest accepted time constant (s).
pub const MAX_TIME_CONSTANT_S: f64 = 10.0;

/// Largest accepted sample interval (s); a longer gap re-initialises the filter on the input.
pub const MAX_SAMPLE_INTERVAL_S: f64 = 1.0;

/// First-order low-pass of a 3-vector (τ = 0: pass-through).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LowPass3<T: Real> {
    time_constant_s: T,
    output: Option<Vector3<T>>,
}

impl<T: Real> LowPass3<T> {
    /// An unfiltered pass-through (τ = 0) without output, in `const` contexts.
    pub const fn blank() -> Self {
        Self {
            time_constant_s: T::ZERO,
            output: None,
        }
    }

    /// A filter with time constant `time_constant_s`, or `None` if it is negative, non-finite or
    /// above [`MAX_TIME_CONSTANT_S`].
    pub fn new(time_constant_s: T) -> Option<Self> {
        let ok = time_constant_s.is_finite_real()
            && time_constant_s >= T::zero()
            && time_constant_s <= T::cast_f64(MAX_TIME_CONSTANT_S);
        ok.then_some(Self {
            time_constant_s,
            output: None,
        })
    }

    /// The time constant (s).
    pub fn time_constant_s(&self) -> T {
        self.time_constant_s
    }

    /// The last output (`None` before the first finite sample or after [`Self::reset`]).
    pub fn output(&self) -> Option<Vector3<T>> {
        self.output
    }

    /// Forget the state: the next sample initialises the output.
    pub fn reset(&mut self) {
        self.output = None;
    }

    /// Filter one sample `x` taken `dt_s` after the previous one; returns the output.
    ///
    /// A non-finite sample is rejected: the previous output is held (zero before any finite
    /// sample). The first sample, a non-positive or non-finite `dt_s` after a reset, or a gap
    /// longer than [`MAX_SAMPLE_INTERVAL_S`] initialise the output on `x` (no start-up transient);
    /// a non-positive or non-finite `dt_s` otherwise holds the output.
    pub fn update(&mut self, x: &Vector3<T>, dt_s: T) -> Vector3<T> {
        if !x.iter().all(|v| v.is_finite_real()) {
            return self.output.unwrap_or_else(Vector3::zeros);
        }
        let dt_ok = dt_s.is_finite_real() && dt_s > T::zero();
        let y = match self.output {
            Some(prev) if self.time_constant_s > T::zero() => {
                if !dt_ok {
                    prev
                } else if dt_s > T::cast_f64(MAX_SAMPLE_INTERVAL_S) {
                    *x
                } else {
                    let alpha = dt_s / (self.time_constant_s + dt_s);
                    prev + (x - prev) * alpha
                }
            }
            _ => *x,
        };
        self.output = Some(y);
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_response_follows_backward_euler_and_reaches_the_input() {
        let mut f = LowPass3::<f64>::new(0.2).unwrap();
        let dt = 0.05;
        let alpha = dt / (0.2 + dt);
        assert_eq!(f.update(&Vector3::zeros(), dt), Vector3::zeros());
        let x = Vector3::new(1.0, -2.0, 0.5);
        for k in 1..=200 {
            let y = f.update(&x, dt);
            let expect = 1.0 - (1.0 - alpha).powi(k);
            assert!((y - x * expect).norm() < 1e-12, "k {k}: {y}");
        }
        assert!((f.output().unwrap() - x).norm() < 1e-12);
    }

    #[test]
    fn attenuates_the_alias_band_as_designed() {
        // Period-4 (z = i) and period-2 (z = -1) inputs at 20 Hz: steady amplitude
        // α / |1 − (1 − α) z^{-1}|.
        let dt = 0.05;
        let alpha: f64 = dt / (0.2 + dt);
        for (period, pattern) in [
            (4usize, [1.0, 1.0, -1.0, -1.0]),
            (2, [1.0, -1.0, 1.0, -1.0]),
        ] {
            let mut f = LowPass3::<f64>::new(0.2).unwrap();
            let mut peak: f64 = 0.0;
            for k in 0..400 {
                let y = f.update(&Vector3::new(pattern[k % 4], 0.0, 0.0), dt);
                if k >= 300 {
                    peak = peak.max(y.x.abs());
                }
            }
            let bound = if period == 2 {
                alpha / (2.0 - alpha)
            } else {
                // The ++−− square wave's fundamental (amplitude √2 at z = i, phase-shifted)
                // dominates; its gain is α/|1 + (1 − α) i|.
                2.0_f64.sqrt() * alpha / (1.0 + (1.0 - alpha).powi(2)).sqrt()
            };
            assert!(
                peak < 1.05 * bound && peak > 0.5 * bound,
                "period {period}: {peak} vs {bound}"
            );
            assert!(peak < 0.25, "period {period}: {peak}");
        }
    }

    #[test]
    fn rejects_bad_samples_and_configurations() {
        assert!(LowPass3::<f64>::new(-0.1).is_none());
        assert!(LowPass3::<f64>::new(f64::NAN).is_none());
        assert!(LowPass3::<f64>::new(11.0).is_none());
        let mut f = LowPass3::<f32>::new(0.2).unwrap();
        assert_eq!(
            f.update(&Vector3::new(f32::NAN, 0.0, 0.0), 0.05),
            Vector3::zeros()
        );
        let y0 = f.update(&Vector3::new(1.0, 1.0, 1.0), 0.05);
        assert_eq!(y0, Vector3::new(1.0, 1.0, 1.0));
        let held = f.update(&Vector3::new(f32::INFINITY, 0.0, 0.0), 0.05);
        assert_eq!(held, y0);
        assert_eq!(f.update(&Vector3::zeros(), f32::NAN), y0);
        assert_eq!(f.update(&Vector3::zeros(), -1.0), y0);
        // A long gap re-initialises on the input.
        assert_eq!(f.update(&Vector3::zeros(), 5.0), Vector3::zeros());
        // τ = 0 passes through.
        let mut p = LowPass3::<f64>::new(0.0).unwrap();
        p.update(&Vector3::new(3.0, 0.0, 0.0), 0.05);
        assert_eq!(p.update(&Vector3::new(-3.0, 0.0, 0.0), 0.05).x, -3.0);
    }
}
