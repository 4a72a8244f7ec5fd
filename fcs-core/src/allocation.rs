//! Control allocation: common and differential thrust, symmetric and differential flap,
//! saturation, rate limits and the final command guard.
//!
//! The dynamic inversion (paper Fig. 4) produces four generalised controls, [`ControlDemand`]:
//! the common thrust per engine `T`, the differential-thrust step `ΔT`, the elevator (symmetric
//! flap) `δe` and the aileron (differential flap) `δa`. This module turns them into the seven
//! actuator commands of [`ActuatorCommand`] (paper §II, Fig. 1; `docs/NOTATION.md`):
//!
//! * engine `i ∈ {−2, …, 2}` counted from the left tip (message index `k = i + 2`) gets
//!   `T + i·ΔT` — zero differential at the centre, integral multiples outward; `ΔT > 0` pushes the
//!   right wing forward and yaws the aircraft left;
//! * left flap `δe − δa`, right flap `δe + δa`, both positive trailing edge **down**; `δa > 0`
//!   lowers the right flap, lifts the right wing and rolls left.
//!
//! ## Priority when limits bind (see `docs/theory/controller.md, Part D`)
//!
//! 1. A non-finite demand component is replaced by the value applied at the previous step (or by
//!    the trim value `T_trim`, `0`, `δe_trim`, `0` before the first step).
//! 2. `T` is clipped to `[0, T_max]`: total thrust `5T` (speed and climb) has priority over yaw.
//! 3. `ΔT` is clipped to `|ΔT| ≤ T/2`, so that no engine is asked for negative thrust (the paper's
//!    yaw-control saturation, §IV.C.2: an outboard engine at zero), then to
//!    `|ΔT| ≤ (T_max − T)/2` so that no engine exceeds `T_max`. Both keep the total thrust `5T`.
//! 4. `δe` is clipped to `±(δ_max − δa_reserve)` (pitch has priority over roll, but a configured
//!    roll authority is always reserved), then `δa` to `±(δ_max − |δe|)`, so that both sections
//!    stay inside `±δ_max` with the elevator exactly as clipped.
//! 5. Optional per-step rate limits move each actuator at most a configured amount from the
//!    previously emitted command (a convex step, so position limits stay satisfied).
//! 6. [`sanitize`] makes every field of the emitted message finite and within the limits.
//!
//! Flags ([`hal::messages::command_flags`]): `THRUST_SATURATED` when `T` was clipped, `ΔT` hit the
//! `T_max` bound, a thrust rate limit bound or the guard changed a thrust; `FLAP_SATURATED` when
//! `δe` or `δa` was clipped, a flap rate limit bound or the guard changed a flap;
//! `YAW_SATURATED` when the applied `|ΔT| ≥ T/2` (an outboard engine at zero thrust, which
//! includes `T = 0`). Replacing a non-finite demand component sets the saturation flag of its
//! actuator group; the precise cause is in [`AllocationReport::detail`] ([`detail`] bits).
//!
//! Everything is allocation-free, loop-bounded (five engines, two flaps), panic-free and generic
//! over [`Real`].

use hal::messages::{ActuatorCommand, ControllerMode, ENGINE_COUNT, command_flags};

use crate::Real;

/// Engine offsets `i = k − 2` of message index `k` (paper §II: `i ∈ {−2, …, 2}` from the left
/// tip).
pub const ENGINE_OFFSETS: [i32; ENGINE_COUNT] = [-2, -1, 0, 1, 2];

/// Detailed causes of clipping and replacement, reported in [`AllocationReport::detail`] (the
/// command flags only carry the coarse saturation bits).
pub mod detail {
    /// The common thrust demand was NaN or infinite and was replaced.
    pub const THRUST_NON_FINITE: u32 = 1 << 0;
    /// The differential thrust demand was NaN or infinite and was replaced.
    pub const DELTA_THRUST_NON_FINITE: u32 = 1 << 1;
    /// The elevator demand was NaN or infinite and was replaced.
    pub const ELEVATOR_NON_FINITE: u32 = 1 << 2;
    /// The aileron demand was NaN or infinite and was replaced.
    pub const AILERON_NON_FINITE: u32 = 1 << 3;
    /// `T < 0` was raised to zero.
    pub const THRUST_CLIPPED_LOW: u32 = 1 << 4;
    /// `T > T_max` was lowered to `T_max`.
    pub const THRUST_CLIPPED_HIGH: u32 = 1 << 5;
    /// `|ΔT|` was clipped to `T/2` (yaw saturation: an outboard engine at zero).
    pub const DELTA_THRUST_CLIPPED_ZERO: u32 = 1 << 6;
    /// `|ΔT|` was clipped to `(T_max − T)/2` (an outboard engine at `T_max`).
    pub const DELTA_THRUST_CLIPPED_MAX: u32 = 1 << 7;
    /// `δe` was clipped to `±(δ_max − δa_reserve)`.
    pub const ELEVATOR_CLIPPED: u32 = 1 << 8;
    /// `δa` was clipped to `±(δ_max − |δe|)`.
    pub const AILERON_CLIPPED: u32 = 1 << 9;
    /// At least one engine was held back by the thrust rate limit.
    pub const THRUST_RATE_LIMITED: u32 = 1 << 10;
    /// At least one flap section was held back by the flap rate limit.
    pub const FLAP_RATE_LIMITED: u32 = 1 << 11;
    /// The final guard replaced a non-finite field of the message.
    pub const GUARD_NON_FINITE: u32 = 1 << 12;
    /// The final guard clamped a finite field of the message into its limits.
    pub const GUARD_CLAMPED: u32 = 1 << 13;
}

/// The generalised controls of the moment and force inversions (paper Eqs. 14, 15).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ControlDemand<T> {
    /// Common thrust per engine `T` (N), from the force inversion.
    pub thrust_common_n: T,
    /// Differential-thrust step `ΔT` (N): engine `i` gets `T + i·ΔT`.
    pub delta_thrust_n: T,
    /// Elevator (symmetric flap) `δe` (rad), positive trailing edge down.
    pub elevator_rad: T,
    /// Aileron (differential flap) `δa` (rad): right flap `δe + δa`, left flap `δe − δa`.
    pub aileron_rad: T,
}

impl<T: Real> From<crate::model::Controls<T>> for ControlDemand<T> {
    /// The inversion's controls (`ndi::NdiOutput::controls`), field by field.
    fn from(c: crate::model::Controls<T>) -> Self {
        Self {
            thrust_common_n: c.thrust_n,
            delta_thrust_n: c.delta_thrust_n,
            elevator_rad: c.elevator_rad,
            aileron_rad: c.aileron_rad,
        }
    }
}

impl<T: Real> ControlDemand<T> {
    /// True if all four components are finite.
    pub fn is_finite(&self) -> bool {
        self.thrust_common_n.is_finite_real()
            && self.delta_thrust_n.is_finite_real()
            && self.elevator_rad.is_finite_real()
            && self.aileron_rad.is_finite_real()
    }

    /// The trim demand of a configuration: `T_trim`, no differential thrust, `δe_trim`, no
    /// aileron.
    pub fn trim(config: &AllocationConfig<T>) -> Self {
        Self {
            thrust_common_n: config.trim_thrust_n,
            delta_thrust_n: T::zero(),
            elevator_rad: config.trim_elevator_rad,
            aileron_rad: T::zero(),
        }
    }
}

/// Actuator values of one step in the controller's scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Actuators<T> {
    /// Engine thrusts (N), index `k = i + 2` (0 left tip, 2 centre, 4 right tip).
    pub thrust_n: [T; ENGINE_COUNT],
    /// Left flap section (rad), positive trailing edge down.
    pub flap_left_rad: T,
    /// Right flap section (rad), positive trailing edge down.
    pub flap_right_rad: T,
}

impl<T: Real> Actuators<T> {
    /// Read the actuator fields of a message (exact: f32 → `T`).
    pub fn from_command(cmd: &ActuatorCommand) -> Self {
        let mut thrust_n = [T::zero(); ENGINE_COUNT];
        for (t, c) in thrust_n.iter_mut().zip(cmd.thrust_n.iter()) {
            *t = T::cast_f32(*c);
        }
        Self {
            thrust_n,
            flap_left_rad: T::cast_f32(cmd.flap_left_rad),
            flap_right_rad: T::cast_f32(cmd.flap_right_rad),
        }
    }
}

/// Actuator limits, trim and rate limits (a vehicle-file quantity; seed values in
/// [`AllocationConfig::seed`]). Check with [`AllocationConfig::validate`]; [`Allocator::new`]
/// refuses an invalid configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AllocationConfig<T> {
    /// Largest thrust of one engine `T_max` (N); finite and `> 0`. The lower limit is 0 (no
    /// reverse thrust).
    pub thrust_max_n: T,
    /// Deflection limit of each flap section `δ_max` (rad): `|δ| ≤ δ_max`; finite and `> 0`.
    pub flap_limit_rad: T,
    /// Aileron authority kept free when the elevator demand is large (rad): `δe` is clipped to
    /// `±(δ_max − reserve)`; in `[0, δ_max]`.
    pub aileron_reserve_rad: T,
    /// Largest change of one engine's thrust between consecutive emitted commands (N per
    /// step); `None` for no rate limit, else finite and `> 0`.
    pub thrust_rate_limit_n_per_step: Option<T>,
    /// Largest change of one flap section between consecutive emitted commands (rad per step);
    /// `None` for no rate limit, else finite and `> 0`.
    pub flap_rate_limit_rad_per_step: Option<T>,
    /// Trim thrust per engine (N), in `[0, T_max]`: replaces a non-finite thrust demand before
    /// the first step, is the standby / safe-mode thrust and the guard's replacement value.
    pub trim_thrust_n: T,
    /// Trim elevator (rad), `|δe_trim| ≤ δ_max`: same roles for the flaps.
    pub trim_elevator_rad: T,
}

/// Which field of an [`AllocationConfig`] is invalid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AllocationConfigError {
    /// `thrust_max_n` not finite or not positive.
    ThrustMax,
    /// `flap_limit_rad` not finite or not positive.
    FlapLimit,
    /// `aileron_reserve_rad` not in `[0, flap_limit_rad]`.
    AileronReserve,
    /// `thrust_rate_limit_n_per_step` is `Some` of a non-finite or non-positive value.
    ThrustRateLimit,
    /// `flap_rate_limit_rad_per_step` is `Some` of a non-finite or non-positive value.
    FlapRateLimit,
    /// `trim_thrust_n` not in `[0, thrust_max_n]`.
    TrimThrust,
    /// `trim_elevator_rad` not in `[−flap_limit_rad, flap_limit_rad]`.
    TrimElevator,
}

impl<T: Real> AllocationConfig<T> {
    /// Every limit zero and no rate limit, in `const` contexts (storage, not a configuration
    /// [`Allocator::new`] accepts).
    pub const fn zero() -> Self {
        let z = T::ZERO;
        Self {
            thrust_max_n: z,
            flap_limit_rad: z,
            aileron_reserve_rad: z,
            thrust_rate_limit_n_per_step: None,
            flap_rate_limit_rad_per_step: None,
            trim_thrust_n: z,
            trim_elevator_rad: z,
        }
    }

    /// Project values for the seed vehicle (choices; the paper states no limits): `T_max = 200 N`
    /// per engine (≈ 5× the 37.4-N trim thrust of reference §1.5, equal to the inversion's
    /// `ndi::NdiConfig::seed` bound on `T`), `δ_max = 0.35 rad` (20°),
    /// aileron reserve 0.05 rad, no rate limits, trim thrust 37.4 N, trim elevator 0.1 rad
    /// (≈ 5.8°, reference §1.5; the runner should overwrite both trims with the plant's trim).
    pub fn seed() -> Self {
        Self {
            thrust_max_n: T::cast_f64(200.0),
            flap_limit_rad: T::cast_f64(0.35),
            aileron_reserve_rad: T::cast_f64(0.05),
            thrust_rate_limit_n_per_step: None,
            flap_rate_limit_rad_per_step: None,
            trim_thrust_n: T::cast_f64(37.4),
            trim_elevator_rad: T::cast_f64(0.1),
        }
    }

    /// Check every field (first error found, in field order).
    pub fn validate(&self) -> Result<(), AllocationConfigError> {
        let zero = T::zero();
        let pos = |x: T| x.is_finite_real() && x > zero;
        if !pos(self.thrust_max_n) {
            return Err(AllocationConfigError::ThrustMax);
        }
        if !pos(self.flap_limit_rad) {
            return Err(AllocationConfigError::FlapLimit);
        }
        let r = self.aileron_reserve_rad;
        if !(r.is_finite_real() && r >= zero && r <= self.flap_limit_rad) {
            return Err(AllocationConfigError::AileronReserve);
        }
        if let Some(x) = self.thrust_rate_limit_n_per_step
            && !pos(x)
        {
            return Err(AllocationConfigError::ThrustRateLimit);
        }
        if let Some(x) = self.flap_rate_limit_rad_per_step
            && !pos(x)
        {
            return Err(AllocationConfigError::FlapRateLimit);
        }
        let t = self.trim_thrust_n;
        if !(t.is_finite_real() && t >= zero && t <= self.thrust_max_n) {
            return Err(AllocationConfigError::TrimThrust);
        }
        let e = self.trim_elevator_rad;
        if !(e.is_finite_real() && e.abs() <= self.flap_limit_rad) {
            return Err(AllocationConfigError::TrimElevator);
        }
        Ok(())
    }
}

/// What the allocation did in one step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct AllocationReport<T> {
    /// The generalised controls after replacement and position limits (steps 1–4), i.e. what
    /// the actuators are driven toward.
    pub applied: ControlDemand<T>,
    /// Bits of [`command_flags`] set by the allocation (saturation bits only).
    pub flags: u32,
    /// Bits of [`detail`].
    pub detail: u32,
}

/// `x` clipped to `[lo, hi]` (`lo ≤ hi` finite) and whether it moved. A NaN `x` gives `lo`.
impl<T: Real> AllocationReport<T> {
    /// Nothing applied and no flag, in `const` contexts.
    pub const fn zero() -> Self {
        let z = T::ZERO;
        Self {
            applied: ControlDemand {
                thrust_common_n: z,
                delta_thrust_n: z,
                elevator_rad: z,
                aileron_rad: z,
            },
            flags: 0,
            detail: 0,
        }
    }
}

fn clip<T: Real>(x: T, lo: T, hi: T) -> (T, bool) {
    if x < lo {
        (lo, true)
    } else if x > hi {
        (hi, true)
    } else if x >= lo {
        (x, false)
    } else {
        (lo, true)
    }
}

/// The exact mixing of paper §II without any limit: engine `i` gets `T + i·ΔT`, left flap
/// `δe − δa`, right flap `δe + δa`. Non-finite inputs propagate (use [`limit_demand`] first).
pub fn mix<T: Real>(demand: &ControlDemand<T>) -> Actuators<T> {
    let mut thrust_n = [T::zero(); ENGINE_COUNT];
    for (t, i) in thrust_n.iter_mut().zip(ENGINE_OFFSETS.iter()) {
        *t = demand.thrust_common_n + T::cast_f64(f64::from(*i)) * demand.delta_thrust_n;
    }
    Actuators {
        thrust_n,
        flap_left_rad: demand.elevator_rad - demand.aileron_rad,
        flap_right_rad: demand.elevator_rad + demand.aileron_rad,
    }
}

/// Steps 1–4 of the module's priority list: replace non-finite components by `fallback`'s, then
/// clip `T`, `ΔT`, `δe`, `δa` in that order. Returns the limited demand (its [`mix`] satisfies
/// every position limit up to rounding) with flags and detail bits. `fallback` must be finite
/// (a non-finite fallback component is replaced by the trim value). `config` is assumed valid
/// ([`AllocationConfig::validate`]); an invalid one still gives finite output for finite limits.
pub fn limit_demand<T: Real>(
    demand: &ControlDemand<T>,
    fallback: &ControlDemand<T>,
    config: &AllocationConfig<T>,
) -> AllocationReport<T> {
    let zero = T::zero();
    let half = T::cast_f64(0.5);
    let trim = ControlDemand::trim(config);
    let mut flags = 0u32;
    let mut det = 0u32;
    let pick = |x: T, fb: T, tr: T| {
        if x.is_finite_real() {
            (x, false)
        } else if fb.is_finite_real() {
            (fb, true)
        } else {
            (tr, true)
        }
    };
    let (t, r1) = pick(
        demand.thrust_common_n,
        fallback.thrust_common_n,
        trim.thrust_common_n,
    );
    let (dt, r2) = pick(
        demand.delta_thrust_n,
        fallback.delta_thrust_n,
        trim.delta_thrust_n,
    );
    let (de, r3) = pick(
        demand.elevator_rad,
        fallback.elevator_rad,
        trim.elevator_rad,
    );
    let (da, r4) = pick(demand.aileron_rad, fallback.aileron_rad, trim.aileron_rad);
    for (replaced, bit) in [
        (r1, detail::THRUST_NON_FINITE),
        (r2, detail::DELTA_THRUST_NON_FINITE),
        (r3, detail::ELEVATOR_NON_FINITE),
        (r4, detail::AILERON_NON_FINITE),
    ] {
        if replaced {
            det |= bit;
        }
    }
    if r1 || r2 {
        flags |= command_flags::THRUST_SATURATED;
    }
    if r3 || r4 {
        flags |= command_flags::FLAP_SATURATED;
    }
    if r1 || r2 || r3 || r4 {
        flags |= command_flags::INPUT_SANITIZED;
    }

    // Thrust: total thrust first, then the differential.
    let t_max = config.thrust_max_n;
    let (t, t_clipped) = clip(t, zero, t_max);
    if t_clipped {
        flags |= command_flags::THRUST_SATURATED;
        det |= if t <= zero {
            detail::THRUST_CLIPPED_LOW
        } else {
            detail::THRUST_CLIPPED_HIGH
        };
    }
    let low_bound = t * half;
    let high_bound = (t_max - t) * half;
    let (dt, c_low) = clip(dt, -low_bound, low_bound);
    if c_low {
        det |= detail::DELTA_THRUST_CLIPPED_ZERO;
    }
    let (dt, c_high) = clip(dt, -high_bound, high_bound);
    if c_high {
        det |= detail::DELTA_THRUST_CLIPPED_MAX;
        flags |= command_flags::THRUST_SATURATED;
    }
    if dt.abs() >= low_bound {
        flags |= command_flags::YAW_SATURATED;
    }

    // Flaps: elevator first (keeping the aileron reserve), then the aileron.
    let lim = config.flap_limit_rad;
    let reserve = clip(config.aileron_reserve_rad, zero, lim).0;
    let e_lim = lim - reserve;
    let (de, c_e) = clip(de, -e_lim, e_lim);
    let a_lim = lim - de.abs();
    let (da, c_a) = clip(da, -a_lim, a_lim);
    if c_e {
        det |= detail::ELEVATOR_CLIPPED;
    }
    if c_a {
        det |= detail::AILERON_CLIPPED;
    }
    if c_e || c_a {
        flags |= command_flags::FLAP_SATURATED;
    }
    AllocationReport {
        applied: ControlDemand {
            thrust_common_n: t,
            delta_thrust_n: dt,
            elevator_rad: de,
            aileron_rad: da,
        },
        flags,
        detail: det,
    }
}

/// Move `x` at most `rate` from `prev`; returns the value and whether the limit bound.
fn rate_step<T: Real>(x: T, prev: T, rate: Option<T>) -> (T, bool) {
    match rate {
        Some(r) if r.is_finite_real() && r > T::zero() => clip(x, prev - r, prev + r),
        _ => (x, false),
    }
}

/// What the final guard changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct SanitizeReport {
    /// Bits of [`command_flags`] to add (`THRUST_SATURATED` / `FLAP_SATURATED`).
    pub flags: u32,
    /// Bits of [`detail`] (`GUARD_NON_FINITE`, `GUARD_CLAMPED`).
    pub detail: u32,
    /// Number of fields that were non-finite.
    pub non_finite_fields: u32,
    /// Number of finite fields clamped into their limits.
    pub clamped_fields: u32,
}

/// The final guard every emitted command passes through: each thrust is made finite and put in
/// `[0, T_max]`, each flap finite and in `[−δ_max, δ_max]` (limits rounded to f32 as the message
/// is). A NaN or infinite thrust becomes the trim thrust, a non-finite flap the trim elevator
/// (both clipped to the limits). Total for any input, also for an invalid `config`: a
/// non-finite or negative `T_max` or `δ_max` is treated as 0, a non-finite trim as 0.
pub fn sanitize<T: Real>(
    cmd: &ActuatorCommand,
    config: &AllocationConfig<T>,
) -> (ActuatorCommand, SanitizeReport) {
    let repair_limit = |x: T| {
        let v = x.as_f32();
        if v.is_finite() && v > 0.0 { v } else { 0.0 }
    };
    let t_max = repair_limit(config.thrust_max_n);
    let d_max = repair_limit(config.flap_limit_rad);
    let finite_or_zero = |x: T| {
        let v = x.as_f32();
        if v.is_finite() { v } else { 0.0 }
    };
    let t_safe = clip(finite_or_zero(config.trim_thrust_n), 0.0, t_max).0;
    let d_safe = clip(finite_or_zero(config.trim_elevator_rad), -d_max, d_max).0;
    let mut out = *cmd;
    let mut rep = SanitizeReport::default();
    let mut guard = |v: &mut f32, lo: f32, hi: f32, safe: f32, flag: u32| {
        if !v.is_finite() {
            *v = safe;
            rep.non_finite_fields += 1;
            rep.detail |= detail::GUARD_NON_FINITE;
            rep.flags |= flag | command_flags::INPUT_SANITIZED;
        } else {
            let (c, moved) = clip(*v, lo, hi);
            if moved {
                *v = c;
                rep.clamped_fields += 1;
                rep.detail |= detail::GUARD_CLAMPED;
                rep.flags |= flag;
            }
        }
    };
    for t in out.thrust_n.iter_mut() {
        guard(t, 0.0, t_max, t_safe, command_flags::THRUST_SATURATED);
    }
    guard(
        &mut out.flap_left_rad,
        -d_max,
        d_max,
        d_safe,
        command_flags::FLAP_SATURATED,
    );
    guard(
        &mut out.flap_right_rad,
        -d_max,
        d_max,
        d_safe,
        command_flags::FLAP_SATURATED,
    );
    out.flags |= rep.flags;
    (out, rep)
}

/// Header fields of an emitted command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct CommandHeader {
    /// `seq` of the answered sensor frame.
    pub answers_seq: u32,
    /// `time_ns` of the answered sensor frame.
    pub time_ns: u64,
    /// Mode that produced the command.
    pub mode: ControllerMode,
    /// Extra [`command_flags`] bits to carry (e.g. the inversion's `NEWTON_NOT_CONVERGED`).
    pub flags: u32,
}

/// The stateful allocator: configuration plus the previously emitted actuator values (for the
/// rate limits) and the previously applied demand (the replacement for non-finite components).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Allocator<T> {
    config: AllocationConfig<T>,
    previous: Option<Actuators<T>>,
    last_applied: Option<ControlDemand<T>>,
}

impl<T: Real> Allocator<T> {
    /// A zero configuration without history, in `const` contexts (storage, replaced before
    /// use).
    pub(crate) const fn blank() -> Self {
        Self {
            config: AllocationConfig::zero(),
            previous: None,
            last_applied: None,
        }
    }

    /// A new allocator with no history; fails on an invalid configuration.
    pub fn new(config: AllocationConfig<T>) -> Result<Self, AllocationConfigError> {
        config.validate()?;
        Ok(Self {
            config,
            previous: None,
            last_applied: None,
        })
    }

    /// The (validated) configuration.
    pub fn config(&self) -> &AllocationConfig<T> {
        &self.config
    }

    /// Replace the trim (common thrust per engine N, symmetric flap rad) flown in Standby and
    /// used as the fallback of non-finite demands; an invalid trim is refused and the old one
    /// kept. The history (rate limits) is kept.
    pub fn set_trim(&mut self, thrust_n: T, elevator_rad: T) -> Result<(), AllocationConfigError> {
        let mut c = self.config;
        c.trim_thrust_n = thrust_n;
        c.trim_elevator_rad = elevator_rad;
        c.validate()?;
        self.config = c;
        Ok(())
    }

    /// Forget the history: the next command is not rate-limited and non-finite demand
    /// components fall back to trim.
    pub fn reset(&mut self) {
        self.previous = None;
        self.last_applied = None;
    }

    /// The actuator values of the last emitted command, if any.
    pub fn previous(&self) -> Option<&Actuators<T>> {
        self.previous.as_ref()
    }

    /// Allocate one demand: steps 1–6 of the module documentation. The returned command is
    /// finite and within limits for any input; its flags are `header.flags` plus the saturation
    /// flags of this step.
    pub fn allocate(
        &mut self,
        demand: &ControlDemand<T>,
        header: &CommandHeader,
    ) -> (ActuatorCommand, AllocationReport<T>) {
        let fallback = self
            .last_applied
            .unwrap_or_else(|| ControlDemand::trim(&self.config));
        let mut report = limit_demand(demand, &fallback, &self.config);
        self.last_applied = Some(report.applied);
        let target = mix(&report.applied);
        let header = CommandHeader {
            flags: header.flags | report.flags,
            ..*header
        };
        let (cmd, flags, det) = self.emit_inner(&target, &header);
        report.flags |= flags;
        report.detail |= det;
        (cmd, report)
    }

    /// Emit given actuator values (e.g. a held command): rate limits (step 5) and the guard
    /// (step 6) only. Returns the command and the [`detail`] bits of what was changed.
    pub fn emit(
        &mut self,
        target: &Actuators<T>,
        header: &CommandHeader,
    ) -> (ActuatorCommand, u32) {
        let (cmd, _, det) = self.emit_inner(target, header);
        (cmd, det)
    }

    fn emit_inner(
        &mut self,
        target: &Actuators<T>,
        header: &CommandHeader,
    ) -> (ActuatorCommand, u32, u32) {
        let mut flags = 0u32;
        let mut det = 0u32;
        let mut act = *target;
        if let Some(prev) = self.previous {
            let tr = self.config.thrust_rate_limit_n_per_step;
            let fr = self.config.flap_rate_limit_rad_per_step;
            let mut t_limited = false;
            for (t, p) in act.thrust_n.iter_mut().zip(prev.thrust_n.iter()) {
                let (v, b) = rate_step(*t, *p, tr);
                *t = v;
                t_limited |= b;
            }
            let (l, bl) = rate_step(act.flap_left_rad, prev.flap_left_rad, fr);
            let (r, br) = rate_step(act.flap_right_rad, prev.flap_right_rad, fr);
            act.flap_left_rad = l;
            act.flap_right_rad = r;
            if t_limited {
                flags |= command_flags::THRUST_SATURATED;
                det |= detail::THRUST_RATE_LIMITED;
            }
            if bl || br {
                flags |= command_flags::FLAP_SATURATED;
                det |= detail::FLAP_RATE_LIMITED;
            }
        }
        let mut thrust_n = [0.0f32; ENGINE_COUNT];
        for (m, t) in thrust_n.iter_mut().zip(act.thrust_n.iter()) {
            *m = t.as_f32();
        }
        let raw = ActuatorCommand {
            answers_seq: header.answers_seq,
            flags: header.flags | flags,
            time_ns: header.time_ns,
            flap_left_rad: act.flap_left_rad.as_f32(),
            flap_right_rad: act.flap_right_rad.as_f32(),
            thrust_n,
            mode: header.mode,
        };
        let (cmd, rep) = sanitize(&raw, &self.config);
        self.previous = Some(Actuators::from_command(&cmd));
        (cmd, flags | rep.flags, det | rep.detail)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_handles_nan() {
        assert_eq!(clip(f64::NAN, -1.0, 1.0), (-1.0, true));
        assert_eq!(clip(0.5f64, -1.0, 1.0), (0.5, false));
        assert_eq!(clip(2.0f32, -1.0, 1.0), (1.0, true));
    }

    #[test]
    fn controls_convert_field_by_field() {
        let c = crate::model::Controls {
            thrust_n: 1.0f64,
            delta_thrust_n: 2.0,
            elevator_rad: 3.0,
            aileron_rad: 4.0,
        };
        let d = ControlDemand::from(c);
        assert_eq!(
            (
                d.thrust_common_n,
                d.delta_thrust_n,
                d.elevator_rad,
                d.aileron_rad
            ),
            (1.0, 2.0, 3.0, 4.0)
        );
    }

    #[test]
    fn seed_config_is_valid() {
        assert_eq!(AllocationConfig::<f32>::seed().validate(), Ok(()));
        assert_eq!(AllocationConfig::<f64>::seed().validate(), Ok(()));
    }
}
