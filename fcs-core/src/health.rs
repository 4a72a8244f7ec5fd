//! Input-channel health monitoring and the Normal → HoldLast → Safe mode logic.
//!
//! Three layers, each usable on its own (`docs/theory/controller.md, Part D`):
//!
//! * [`HealthMonitor`] validates every input channel of a [`SensorFrame`] — validity bits,
//!   non-finite values, configured plausibility ranges, bit-identical ("stuck") values on channels
//!   that must vary — and the frame as a whole: sequence gaps, duplicates and reordering
//!   ([`SequenceMonitor`]), time stamps that do not advance or jump, and (if the caller has a
//!   clock on the sensor time base) sample age. Output: a [`HealthReport`] with the per-channel
//!   unhealthy bitmask in the bit layout of [`validity`] (for telemetry) and the detailed causes.
//! * [`ModeMachine`]: Standby → Normal; Normal → HoldLast (the last good command is held for at
//!   most `hold_frames` frames) → Safe; Safe → Normal only after `recovery_frames` consecutive
//!   healthy frames.
//! * [`Supervisor`] ties both to the [`Allocator`]: in Normal it allocates the inversion's demand,
//!   in HoldLast it re-emits the last good command, in Safe it flies the wings-level law
//!   ([`safe_mode_demand`]), in Standby it holds trim. Every emitted command passes through
//!   [`crate::allocation::sanitize`].
//!
//! Fixed-size state (one previous frame, a few counters), loops bounded by the channel count
//! (7) and [`MAX_STRAIN_STATIONS`] (32); no function panics.

use hal::messages::{
    ActuatorCommand, ControllerMode, MAX_STRAIN_STATIONS, SensorFrame, Telemetry, validity,
};
use hal::sequence::{SequenceEvent, SequenceMonitor};

use crate::Real;
use crate::allocation::{
    AllocationConfig, AllocationConfigError, AllocationReport, Allocator, CommandHeader,
    ControlDemand,
};

/// Number of input channels (bits of [`validity`]).
pub const CHANNEL_COUNT: usize = 7;

/// Input channels of a [`SensorFrame`], in the bit order of [`validity`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// Strain-sensor array ([`validity::STRAIN`]).
    Strain = 0,
    /// IMU angular rate ([`validity::IMU_RATE`]).
    ImuRate = 1,
    /// IMU specific force ([`validity::IMU_ACCEL`]).
    ImuAccel = 2,
    /// Attitude quaternion ([`validity::ATTITUDE`]).
    Attitude = 3,
    /// GNSS position ([`validity::GNSS_POSITION`]).
    GnssPosition = 4,
    /// GNSS velocity ([`validity::GNSS_VELOCITY`]).
    GnssVelocity = 5,
    /// Air data ([`validity::AIR_DATA`]).
    AirData = 6,
}

impl Channel {
    /// All channels in bit order.
    pub const ALL: [Channel; CHANNEL_COUNT] = [
        Channel::Strain,
        Channel::ImuRate,
        Channel::ImuAccel,
        Channel::Attitude,
        Channel::GnssPosition,
        Channel::GnssVelocity,
        Channel::AirData,
    ];

    /// Index into per-channel arrays (`0..CHANNEL_COUNT`).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The channel's bit in [`validity`].
    pub const fn bit(self) -> u32 {
        1 << (self as u32)
    }
}

/// Per-channel fault bits of [`HealthReport::channel_faults`].
pub mod fault {
    /// The channel's validity bit was clear.
    pub const INVALID: u32 = 1 << 0;
    /// A value was NaN or infinite (strain: at a station in use).
    pub const NON_FINITE: u32 = 1 << 1;
    /// A value was outside its configured range (strain: at a station in use).
    pub const OUT_OF_RANGE: u32 = 1 << 2;
    /// The channel's values were bit-identical for the configured number of consecutive frames.
    pub const STUCK: u32 = 1 << 3;
    /// Strain only: station count above capacity or different from the expected count, or arc
    /// lengths not strictly increasing.
    pub const MALFORMED: u32 = 1 << 4;
    /// Strain only: fewer healthy stations than required.
    pub const TOO_FEW_STATIONS: u32 = 1 << 5;
    /// Strain only: some station in use was invalid or faulty (excluded; the channel may still be
    /// healthy).
    pub const STATION_EXCLUDED: u32 = 1 << 6;
}

/// Frame-level fault bits of [`HealthReport::frame_faults`].
pub mod frame_fault {
    /// Sequence numbers were skipped (any gap; informational).
    pub const SEQ_GAP: u32 = 1 << 0;
    /// More sequence numbers skipped than tolerated (`max_seq_gap`): the frame is not used.
    pub const SEQ_GAP_EXCEEDED: u32 = 1 << 1;
    /// The same sequence number as the previous frame: not used.
    pub const SEQ_DUPLICATE: u32 = 1 << 2;
    /// An older sequence number (reordered or replayed): not used.
    pub const SEQ_STALE: u32 = 1 << 3;
    /// `time_ns` not greater than that of the last accepted frame: not used.
    pub const TIME_NOT_ADVANCING: u32 = 1 << 4;
    /// `time_ns` advanced by more than `max_frame_interval_ns`: not used.
    pub const TIME_INTERVAL_EXCEEDED: u32 = 1 << 5;
    /// `now_ns − time_ns > max_age_ns`: not used.
    pub const AGE_EXCEEDED: u32 = 1 << 6;
    /// `time_ns` is later than the caller's `now_ns`: not used.
    pub const TIME_AHEAD_OF_CLOCK: u32 = 1 << 7;
    /// The monitor resynchronised to a restarted stream before this frame (informational; see
    /// `HealthConfig::resync_frames`).
    pub const RESYNCED: u32 = 1 << 8;
    /// Bits that make the whole frame unusable.
    pub const DISQUALIFYING: u32 = SEQ_GAP_EXCEEDED
        | SEQ_DUPLICATE
        | SEQ_STALE
        | TIME_NOT_ADVANCING
        | TIME_INTERVAL_EXCEEDED
        | AGE_EXCEEDED
        | TIME_AHEAD_OF_CLOCK;
}

/// An inclusive range `[min, max]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range<T> {
    /// Smallest accepted value.
    pub min: T,
    /// Largest accepted value.
    pub max: T,
}

impl<T: Real> Range<T> {
    /// `[min, max]` from f64 values.
    pub fn new(min: f64, max: f64) -> Self {
        Self {
            min: T::cast_f64(min),
            max: T::cast_f64(max),
        }
    }

    /// True if `x` is finite and in the range.
    pub fn contains(&self, x: T) -> bool {
        x.is_finite_real() && x >= self.min && x <= self.max
    }

    fn is_valid(&self) -> bool {
        self.min.is_finite_real() && self.max.is_finite_real() && self.min <= self.max
    }
}

/// Configuration of the input checks (seed values in [`HealthConfig::seed`]). Ranges are
/// plausibility bounds for the seed vehicle, not sensor full scales.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HealthConfig<T> {
    /// Channels (bits of [`validity`]) whose health is required for Normal mode. Unrequired
    /// channels are still checked and reported.
    pub required_channels: u32,
    /// `|ω_k| ≤` this for each IMU rate component (rad/s).
    pub imu_rate_abs_max_rad_s: T,
    /// `|f_k| ≤` this for each specific-force component (m/s²).
    pub imu_accel_abs_max_m_s2: T,
    /// `| |q| − 1 | ≤` this for the attitude quaternion.
    pub attitude_norm_tolerance: T,
    /// `|X|, |Y| ≤` this for the GNSS position (m).
    pub gnss_horizontal_abs_max_m: T,
    /// Accepted GNSS altitude Z (m).
    pub gnss_altitude_m: Range<T>,
    /// `|v_k| ≤` this for each GNSS velocity component (m/s).
    pub gnss_velocity_abs_max_m_s: T,
    /// Accepted true airspeed (m/s).
    pub airspeed_m_s: Range<T>,
    /// `|α| ≤` this (rad).
    pub alpha_abs_max_rad: T,
    /// `|β| ≤` this (rad).
    pub beta_abs_max_rad: T,
    /// `|κ_k| ≤` this for each elastic curvature component of a station (1/m).
    pub curvature_abs_max_per_m: T,
    /// `|s| ≤` this for each station arc length (m).
    pub arc_length_abs_max_m: T,
    /// `|γ11| ≤` this for each station's axial strain.
    pub axial_strain_abs_max: T,
    /// Accepted station temperature (K).
    pub temperature_k: Range<T>,
    /// Expected `station_count` (the onboard geometry's station count); 0 accepts any count up
    /// to [`MAX_STRAIN_STATIONS`].
    pub expected_strain_stations: u32,
    /// Fewer healthy stations than this make the strain channel unhealthy (at least 1 is used).
    pub min_healthy_strain_stations: u32,
    /// Per channel (index [`Channel::index`]): a channel whose values are bit-identical in this
    /// many consecutive frames is stuck; 0 disables the check for that channel.
    pub stuck_frames: [u32; CHANNEL_COUNT],
    /// Stuck checks run only "while flying": GNSS horizontal speed or airspeed at least this
    /// (m/s); the GNSS-position check needs the ground speed itself (a headwind equal to the
    /// airspeed legitimately freezes the position). Below it the repeat counters are reset. The
    /// position check's frame count must exceed the number of control frames per GNSS update.
    pub stuck_min_speed_m_s: T,
    /// Largest tolerated number of missing sequence numbers before a frame; more makes the frame
    /// unusable (any gap is still reported).
    pub max_seq_gap: u32,
    /// Largest accepted `time_ns` increment between accepted frames (ns); 0 disables the check.
    /// Must allow for `max_seq_gap` missing frames.
    pub max_frame_interval_ns: u64,
    /// Largest accepted age `now_ns − time_ns` when the caller passes `now_ns` (ns); 0 disables.
    pub max_age_ns: u64,
    /// After this many consecutive frames rejected as `SEQ_STALE` or `TIME_NOT_ADVANCING` the
    /// sensor stream is taken to have restarted (sequence number or time base reset, e.g. a
    /// sensor-processor reboot): the monitor forgets its history and accepts the next frame as
    /// the first of a new stream ([`frame_fault::RESYNCED`]). 0 never resynchronises (a restart
    /// then keeps every later frame unusable).
    pub resync_frames: u32,
}

/// Which field of a [`HealthConfig`] or [`ModeConfig`] / [`SafeModeConfig`] is invalid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HealthConfigError {
    /// A bound is non-finite or negative, or a range is empty.
    Range,
    /// `expected_strain_stations` or `min_healthy_strain_stations` above capacity, or the
    /// minimum above the expected count.
    StrainStations,
    /// `stuck_min_speed_m_s` non-finite or negative.
    StuckSpeed,
    /// A safe-mode gain or limit is non-finite or negative.
    SafeMode,
    /// The allocation configuration is invalid.
    Allocation(AllocationConfigError),
}

impl<T: Real> HealthConfig<T> {
    /// Seed-vehicle values (project choices, documented in `docs/theory/controller.md, Part D`):
    /// rates ≤ 2 rad/s, specific force ≤ 50 m/s², quaternion norm within 1 %, |X|, |Y| ≤ 1000 km,
    /// Z in [−1 km, 30 km], velocity ≤ 100 m/s, airspeed in [0, 60] m/s, |α|, |β| ≤ 0.6 rad,
    /// |κ| ≤ 0.2 1/m, |s| ≤ 40 m, |γ11| ≤ 0.01, temperature in [150, 400] K, any station count,
    /// at least 1 healthy station, stuck after 100 frames for the GNSS position only (others
    /// off, see [`HealthConfig::with_hardware_stuck_checks`]) while the ground speed is at least
    /// 2 m/s, gaps up to 4 frames tolerated, stream resynchronisation after 10 rejected frames,
    /// no interval or age checks (the control period is the runner's setting). Every channel
    /// except the accelerometer (unused by the control law) is required.
    pub fn seed() -> Self {
        let mut stuck_frames = [0u32; CHANNEL_COUNT];
        for ch in [Channel::GnssPosition] {
            if let Some(s) = stuck_frames.get_mut(ch.index()) {
                *s = 100;
            }
        }
        Self {
            required_channels: validity::ALL & !validity::IMU_ACCEL,
            imu_rate_abs_max_rad_s: T::cast_f64(2.0),
            imu_accel_abs_max_m_s2: T::cast_f64(50.0),
            attitude_norm_tolerance: T::cast_f64(0.01),
            gnss_horizontal_abs_max_m: T::cast_f64(1.0e6),
            gnss_altitude_m: Range::new(-1000.0, 30000.0),
            gnss_velocity_abs_max_m_s: T::cast_f64(100.0),
            airspeed_m_s: Range::new(0.0, 60.0),
            alpha_abs_max_rad: T::cast_f64(0.6),
            beta_abs_max_rad: T::cast_f64(0.6),
            curvature_abs_max_per_m: T::cast_f64(0.2),
            arc_length_abs_max_m: T::cast_f64(40.0),
            axial_strain_abs_max: T::cast_f64(0.01),
            temperature_k: Range::new(150.0, 400.0),
            expected_strain_stations: 0,
            min_healthy_strain_stations: 1,
            stuck_frames,
            stuck_min_speed_m_s: T::cast_f64(2.0),
            max_seq_gap: 4,
            max_frame_interval_ns: 0,
            max_age_ns: 0,
            resync_frames: 10,
        }
    }

    /// Also check the IMU rate and the strain array for stuck values (`n` identical frames).
    /// Right for hardware, whose sensors always carry noise; in a noise-free simulation a
    /// converged steady flight can repeat these values bit for bit and would trip the check.
    pub fn with_hardware_stuck_checks(mut self, n: u32) -> Self {
        for ch in [Channel::ImuRate, Channel::Strain] {
            if let Some(s) = self.stuck_frames.get_mut(ch.index()) {
                *s = n;
            }
        }
        self
    }

    /// Check every field.
    pub fn validate(&self) -> Result<(), HealthConfigError> {
        let nonneg = |x: T| x.is_finite_real() && x >= T::zero();
        let bounds_ok = [
            self.imu_rate_abs_max_rad_s,
            self.imu_accel_abs_max_m_s2,
            self.attitude_norm_tolerance,
            self.gnss_horizontal_abs_max_m,
            self.gnss_velocity_abs_max_m_s,
            self.alpha_abs_max_rad,
            self.beta_abs_max_rad,
            self.curvature_abs_max_per_m,
            self.arc_length_abs_max_m,
            self.axial_strain_abs_max,
        ]
        .iter()
        .all(|x| nonneg(*x));
        let ranges_ok = self.gnss_altitude_m.is_valid()
            && self.airspeed_m_s.is_valid()
            && self.temperature_k.is_valid();
        if !(bounds_ok && ranges_ok) {
            return Err(HealthConfigError::Range);
        }
        let cap = MAX_STRAIN_STATIONS as u32;
        if self.expected_strain_stations > cap
            || self.min_healthy_strain_stations > cap
            || (self.expected_strain_stations > 0
                && self.min_healthy_strain_stations > self.expected_strain_stations)
        {
            return Err(HealthConfigError::StrainStations);
        }
        if !nonneg(self.stuck_min_speed_m_s) {
            return Err(HealthConfigError::StuckSpeed);
        }
        Ok(())
    }
}

/// Result of checking one frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HealthReport {
    /// A set bit marks an unusable channel (bit layout of [`validity`]); all bits are set when
    /// the frame as a whole is unusable. Goes to `Telemetry::unhealthy_channels`.
    pub unhealthy_channels: u32,
    /// Per channel ([`Channel::index`]): bits of [`fault`] found in this frame.
    pub channel_faults: [u32; CHANNEL_COUNT],
    /// Bits of [`frame_fault`].
    pub frame_faults: u32,
    /// How the frame's sequence number related to the previous ones.
    pub sequence: SequenceEvent,
    /// Bit `j`: station `j` is in use, flagged valid, finite and in range (pass this to the
    /// shape reconstruction as the station validity).
    pub strain_station_healthy: u32,
    /// Number of set bits of `strain_station_healthy`.
    pub healthy_strain_stations: u32,
    /// No disqualifying frame fault.
    pub frame_usable: bool,
    /// The frame is usable and every required channel is healthy: Normal mode may use it.
    pub healthy: bool,
}

impl HealthReport {
    /// True if the channel is usable in this frame.
    pub fn channel_healthy(&self, channel: Channel) -> bool {
        self.unhealthy_channels & channel.bit() == 0
    }

    /// The fault bits of one channel.
    pub fn faults(&self, channel: Channel) -> u32 {
        self.channel_faults
            .get(channel.index())
            .copied()
            .unwrap_or(0)
    }

    /// Per-station validity for the shape estimator (`shape::ShapeEstimator::update`): entry `j`
    /// is bit `j` of [`Self::strain_station_healthy`]; entries beyond 32 are `false`. Assumes
    /// the onboard geometry's station `j` is the frame's station `j` (set
    /// `expected_strain_stations = NS` so that a different count is reported as malformed).
    pub fn station_valid<const NS: usize>(&self) -> [bool; NS] {
        let mut out = [false; NS];
        for (j, v) in out.iter_mut().enumerate().take(MAX_STRAIN_STATIONS) {
            *v = self.strain_station_healthy & (1u32 << j) != 0;
        }
        out
    }
}

/// Stateful input monitor: sequence monitor, last accepted time stamp, the previous new frame
/// and the stuck-repeat counters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HealthMonitor<T> {
    config: HealthConfig<T>,
    sequence: SequenceMonitor,
    last_time_ns: Option<u64>,
    previous: Option<SensorFrame>,
    repeats: [u32; CHANNEL_COUNT],
    out_of_order_run: u32,
    resyncs: u32,
}

/// Bits of an f32 slice equal to those of another (bit-identical, so `NaN` patterns compare too).
fn same_bits_f32<'a>(
    a: impl IntoIterator<Item = &'a f32>,
    b: impl IntoIterator<Item = &'a f32>,
) -> bool {
    a.into_iter()
        .zip(b)
        .all(|(x, y)| x.to_bits() == y.to_bits())
}

/// Whether the values of `channel` are bit-identical in two frames.
fn channel_repeated(channel: Channel, a: &SensorFrame, b: &SensorFrame) -> bool {
    match channel {
        Channel::Strain => {
            let n = a.strain.station_count as usize;
            a.strain.station_count == b.strain.station_count
                && a.strain
                    .curvature_b_per_m
                    .iter()
                    .zip(b.strain.curvature_b_per_m.iter())
                    .take(n)
                    .all(|(x, y)| same_bits_f32(x, y))
        }
        Channel::ImuRate => same_bits_f32(&a.imu.angular_rate_r_rad_s, &b.imu.angular_rate_r_rad_s),
        Channel::ImuAccel => {
            same_bits_f32(&a.imu.specific_force_r_m_s2, &b.imu.specific_force_r_m_s2)
        }
        Channel::Attitude => same_bits_f32(&a.imu.attitude_q_ir, &b.imu.attitude_q_ir),
        Channel::GnssPosition => a
            .gnss
            .position_i_m
            .iter()
            .zip(b.gnss.position_i_m.iter())
            .all(|(x, y)| x.to_bits() == y.to_bits()),
        Channel::GnssVelocity => same_bits_f32(&a.gnss.velocity_i_m_s, &b.gnss.velocity_i_m_s),
        Channel::AirData => {
            a.air.airspeed_m_s.to_bits() == b.air.airspeed_m_s.to_bits()
                && a.air.alpha_rad.to_bits() == b.air.alpha_rad.to_bits()
                && a.air.beta_rad.to_bits() == b.air.beta_rad.to_bits()
        }
    }
}

impl<T: Real> HealthMonitor<T> {
    /// A monitor that has seen no frame; fails on an invalid configuration.
    pub fn new(config: HealthConfig<T>) -> Result<Self, HealthConfigError> {
        config.validate()?;
        Ok(Self {
            config,
            sequence: SequenceMonitor::new(),
            last_time_ns: None,
            previous: None,
            repeats: [0; CHANNEL_COUNT],
            out_of_order_run: 0,
            resyncs: 0,
        })
    }

    /// The (validated) configuration.
    pub fn config(&self) -> &HealthConfig<T> {
        &self.config
    }

    /// Stream statistics (frames received, missing, duplicates, stale) since the last
    /// resynchronisation.
    pub fn sequence_monitor(&self) -> &SequenceMonitor {
        &self.sequence
    }

    /// Number of resynchronisations to a restarted stream.
    pub fn resync_count(&self) -> u32 {
        self.resyncs
    }

    /// Check one frame. `now_ns` is the caller's clock on the sensor time base, if it has one
    /// (enables the age check). Never panics; every input gives a report.
    pub fn assess(&mut self, frame: &SensorFrame, now_ns: Option<u64>) -> HealthReport {
        let cfg = self.config;
        let mut frame_faults = 0u32;

        // A restarted stream: forget the history and start over with this frame.
        if cfg.resync_frames > 0 && self.out_of_order_run >= cfg.resync_frames {
            self.sequence = SequenceMonitor::new();
            self.last_time_ns = None;
            self.previous = None;
            self.repeats = [0; CHANNEL_COUNT];
            self.out_of_order_run = 0;
            self.resyncs = self.resyncs.saturating_add(1);
            frame_faults |= frame_fault::RESYNCED;
        }

        // Sequence.
        let sequence = self.sequence.observe(frame.seq);
        let new_frame = match sequence {
            SequenceEvent::Duplicate => {
                frame_faults |= frame_fault::SEQ_DUPLICATE;
                false
            }
            SequenceEvent::Stale => {
                frame_faults |= frame_fault::SEQ_STALE;
                false
            }
            SequenceEvent::Gap { missing } => {
                frame_faults |= frame_fault::SEQ_GAP;
                if missing > cfg.max_seq_gap {
                    frame_faults |= frame_fault::SEQ_GAP_EXCEEDED;
                }
                true
            }
            SequenceEvent::First | SequenceEvent::InOrder => true,
        };

        // Time stamps (only for frames with a new sequence number).
        if new_frame {
            match self.last_time_ns {
                Some(last) if frame.time_ns <= last => {
                    frame_faults |= frame_fault::TIME_NOT_ADVANCING;
                }
                Some(last) => {
                    let dt = frame.time_ns - last;
                    if cfg.max_frame_interval_ns > 0 && dt > cfg.max_frame_interval_ns {
                        frame_faults |= frame_fault::TIME_INTERVAL_EXCEEDED;
                    }
                    self.last_time_ns = Some(frame.time_ns);
                }
                None => self.last_time_ns = Some(frame.time_ns),
            }
        }
        if let Some(now) = now_ns
            && cfg.max_age_ns > 0
        {
            if frame.time_ns > now {
                frame_faults |= frame_fault::TIME_AHEAD_OF_CLOCK;
            } else if now - frame.time_ns > cfg.max_age_ns {
                frame_faults |= frame_fault::AGE_EXCEEDED;
            }
        }

        if frame_faults & (frame_fault::SEQ_STALE | frame_fault::TIME_NOT_ADVANCING) != 0 {
            self.out_of_order_run = self.out_of_order_run.saturating_add(1);
        } else {
            self.out_of_order_run = 0;
        }

        // Channel contents.
        let mut channel_faults = [0u32; CHANNEL_COUNT];
        for ch in Channel::ALL {
            let f = self.check_values(ch, frame);
            let invalid = if frame.valid & ch.bit() == 0 {
                fault::INVALID
            } else {
                0
            };
            if let Some(slot) = channel_faults.get_mut(ch.index()) {
                *slot = f | invalid;
            }
        }
        let (station_healthy, station_faults) = self.check_strain_stations(frame);
        let healthy_strain_stations = station_healthy.count_ones();
        if let Some(slot) = channel_faults.get_mut(Channel::Strain.index()) {
            *slot |= station_faults;
            if healthy_strain_stations < cfg.min_healthy_strain_stations.max(1) {
                *slot |= fault::TOO_FEW_STATIONS;
            }
        }

        // Stuck values, only for new frames while flying.
        if new_frame {
            let (moving, flying) = self.moving_and_flying(frame);
            if let Some(prev) = self.previous {
                for ch in Channel::ALL {
                    let n = cfg.stuck_frames.get(ch.index()).copied().unwrap_or(0);
                    let (Some(rep), Some(slot)) = (
                        self.repeats.get_mut(ch.index()),
                        channel_faults.get_mut(ch.index()),
                    ) else {
                        continue;
                    };
                    let gate = if ch == Channel::GnssPosition {
                        moving
                    } else {
                        flying
                    };
                    if n == 0 || !gate || !channel_repeated(ch, frame, &prev) {
                        *rep = 0;
                    } else {
                        *rep = rep.saturating_add(1);
                        // `rep` repeats mean `rep + 1` identical frames.
                        if rep.saturating_add(1) >= n {
                            *slot |= fault::STUCK;
                        }
                    }
                }
            }
            self.previous = Some(*frame);
        }

        // Which faults make a channel unusable.
        let mut unhealthy = 0u32;
        for ch in Channel::ALL {
            let f = channel_faults.get(ch.index()).copied().unwrap_or(0);
            let fatal = match ch {
                Channel::Strain => {
                    fault::INVALID | fault::STUCK | fault::MALFORMED | fault::TOO_FEW_STATIONS
                }
                _ => u32::MAX,
            };
            if f & fatal != 0 {
                unhealthy |= ch.bit();
            }
        }
        let frame_usable = frame_faults & frame_fault::DISQUALIFYING == 0;
        if !frame_usable {
            unhealthy = validity::ALL;
        }
        HealthReport {
            unhealthy_channels: unhealthy,
            channel_faults,
            frame_faults,
            sequence,
            strain_station_healthy: if frame_usable { station_healthy } else { 0 },
            healthy_strain_stations: if frame_usable {
                healthy_strain_stations
            } else {
                0
            },
            frame_usable,
            healthy: frame_usable && unhealthy & cfg.required_channels == 0,
        }
    }

    /// Gates of the stuck checks: (moving: finite GNSS horizontal speed at least
    /// `stuck_min_speed_m_s`; flying: moving or finite airspeed at least that).
    fn moving_and_flying(&self, frame: &SensorFrame) -> (bool, bool) {
        let v_min = self.config.stuck_min_speed_m_s;
        let [vx, vy, _] = frame.gnss.velocity_i_m_s;
        let vg = T::cast_f32(vx).fhypot(T::cast_f32(vy));
        let va = T::cast_f32(frame.air.airspeed_m_s);
        let moving = vg.is_finite_real() && vg >= v_min;
        (moving, moving || (va.is_finite_real() && va >= v_min))
    }

    /// Non-finite and range faults of one non-strain channel (strain: see
    /// [`Self::check_strain_stations`]).
    fn check_values(&self, ch: Channel, frame: &SensorFrame) -> u32 {
        let cfg = &self.config;
        let abs_le = |x: f32, lim: T| T::cast_f32(x).abs() <= lim;
        let vec_faults = |v: &[f32], lim: T| {
            if v.iter().any(|x| !x.is_finite()) {
                fault::NON_FINITE
            } else if v.iter().all(|x| abs_le(*x, lim)) {
                0
            } else {
                fault::OUT_OF_RANGE
            }
        };
        match ch {
            Channel::Strain => 0,
            Channel::ImuRate => {
                vec_faults(&frame.imu.angular_rate_r_rad_s, cfg.imu_rate_abs_max_rad_s)
            }
            Channel::ImuAccel => {
                vec_faults(&frame.imu.specific_force_r_m_s2, cfg.imu_accel_abs_max_m_s2)
            }
            Channel::Attitude => {
                let q = &frame.imu.attitude_q_ir;
                if q.iter().any(|x| !x.is_finite()) {
                    fault::NON_FINITE
                } else {
                    let n2 = q
                        .iter()
                        .fold(T::zero(), |acc, x| acc + T::cast_f32(*x) * T::cast_f32(*x));
                    let n = n2.fsqrt();
                    if n.is_finite_real() && (n - T::one()).abs() <= cfg.attitude_norm_tolerance {
                        0
                    } else {
                        fault::OUT_OF_RANGE
                    }
                }
            }
            Channel::GnssPosition => {
                let p = &frame.gnss.position_i_m;
                if p.iter().any(|x| !x.is_finite()) {
                    return fault::NON_FINITE;
                }
                let [x, y, z] = *p;
                let h = cfg.gnss_horizontal_abs_max_m;
                let ok = T::cast_f64(x).abs() <= h
                    && T::cast_f64(y).abs() <= h
                    && cfg.gnss_altitude_m.contains(T::cast_f64(z));
                if ok { 0 } else { fault::OUT_OF_RANGE }
            }
            Channel::GnssVelocity => {
                vec_faults(&frame.gnss.velocity_i_m_s, cfg.gnss_velocity_abs_max_m_s)
            }
            Channel::AirData => {
                let a = &frame.air;
                if !(a.airspeed_m_s.is_finite()
                    && a.alpha_rad.is_finite()
                    && a.beta_rad.is_finite())
                {
                    return fault::NON_FINITE;
                }
                let ok = cfg.airspeed_m_s.contains(T::cast_f32(a.airspeed_m_s))
                    && abs_le(a.alpha_rad, cfg.alpha_abs_max_rad)
                    && abs_le(a.beta_rad, cfg.beta_abs_max_rad);
                if ok { 0 } else { fault::OUT_OF_RANGE }
            }
        }
    }

    /// Per-station checks of the strain array: returns the healthy-station mask and the channel
    /// fault bits (`NON_FINITE`, `OUT_OF_RANGE`, `STATION_EXCLUDED`, `MALFORMED`).
    fn check_strain_stations(&self, frame: &SensorFrame) -> (u32, u32) {
        let cfg = &self.config;
        let st = &frame.strain;
        let mut faults = 0u32;
        let cap = MAX_STRAIN_STATIONS as u32;
        if st.station_count > cap
            || (cfg.expected_strain_stations > 0
                && st.station_count != cfg.expected_strain_stations)
        {
            faults |= fault::MALFORMED;
        }
        let n = st.station_count.min(cap) as usize;
        let mut healthy = 0u32;
        let mut prev_s: Option<f32> = None;
        let rows = st
            .arc_length_m
            .iter()
            .zip(st.curvature_b_per_m.iter())
            .zip(st.axial_strain.iter())
            .zip(st.temperature_k.iter())
            .take(n);
        for (j, (((s, k), g), temp)) in rows.enumerate() {
            let bit = 1u32 << j;
            let mut f = 0u32;
            let finite = s.is_finite()
                && k.iter().all(|x| x.is_finite())
                && g.is_finite()
                && temp.is_finite();
            if !finite {
                f |= fault::NON_FINITE;
            } else {
                let in_range = T::cast_f32(*s).abs() <= cfg.arc_length_abs_max_m
                    && k.iter()
                        .all(|x| T::cast_f32(*x).abs() <= cfg.curvature_abs_max_per_m)
                    && T::cast_f32(*g).abs() <= cfg.axial_strain_abs_max
                    && cfg.temperature_k.contains(T::cast_f32(*temp));
                if !in_range {
                    f |= fault::OUT_OF_RANGE;
                }
                // Stations must be sorted by arc length (hal contract).
                if let Some(p) = prev_s
                    && *s <= p
                {
                    faults |= fault::MALFORMED;
                }
                prev_s = Some(*s);
            }
            if st.station_valid & bit == 0 {
                f |= fault::STATION_EXCLUDED;
            }
            if f == 0 {
                healthy |= bit;
            } else {
                faults |= f | fault::STATION_EXCLUDED;
            }
        }
        (healthy, faults)
    }
}

/// Frame counts of the mode logic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModeConfig {
    /// N: at most this many consecutive frames in HoldLast; the next unhealthy frame enters
    /// Safe. 0 goes to Safe on the first unhealthy frame.
    pub hold_frames: u32,
    /// Healthy frames in Normal after which the hold budget is refilled (so that intermittent
    /// faults, alternating bad and good frames, still end in Safe after N held frames); values
    /// below 1 are treated as 1.
    pub hold_budget_reset_frames: u32,
    /// M: consecutive healthy frames needed to leave Safe (and Standby) for Normal; values below
    /// 1 are treated as 1.
    pub recovery_frames: u32,
}

impl ModeConfig {
    /// Project values: hold 5 frames, refill the budget after 50 healthy frames, recover after
    /// 50 healthy frames (at a 10-Hz control rate: 0.5 s, 5 s, 5 s).
    pub const SEED: Self = Self {
        hold_frames: 5,
        hold_budget_reset_frames: 50,
        recovery_frames: 50,
    };
}

/// The mode state machine (`docs/theory/controller.md, Part D`, "Mode logic").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModeMachine {
    config: ModeConfig,
    mode: ControllerMode,
    /// Frames held since the budget was last refilled.
    held: u32,
    /// Consecutive healthy frames (recovery run in Safe/Standby, refill run in Normal).
    healthy_run: u32,
}

impl ModeMachine {
    /// A machine in Standby.
    pub const fn new(config: ModeConfig) -> Self {
        Self {
            config,
            mode: ControllerMode::Standby,
            held: 0,
            healthy_run: 0,
        }
    }

    /// Current mode.
    pub fn mode(&self) -> ControllerMode {
        self.mode
    }

    /// Frames held since the hold budget was last refilled.
    pub fn held_frames(&self) -> u32 {
        self.held
    }

    /// Current run of consecutive healthy frames.
    pub fn healthy_run(&self) -> u32 {
        self.healthy_run
    }

    /// The configuration.
    pub fn config(&self) -> &ModeConfig {
        &self.config
    }

    /// Advance by one frame. `engaged`: a mission is active (otherwise Standby). Returns the new
    /// mode.
    pub fn step(&mut self, healthy: bool, engaged: bool) -> ControllerMode {
        let recovery = self.config.recovery_frames.max(1);
        if !engaged {
            self.mode = ControllerMode::Standby;
            self.held = 0;
            self.healthy_run = if healthy {
                self.healthy_run.saturating_add(1)
            } else {
                0
            };
            return self.mode;
        }
        match self.mode {
            ControllerMode::Standby | ControllerMode::Safe => {
                if healthy {
                    self.healthy_run = self.healthy_run.saturating_add(1);
                    if self.healthy_run >= recovery {
                        self.mode = ControllerMode::Normal;
                        self.held = 0;
                        self.healthy_run = 0;
                    }
                } else {
                    self.healthy_run = 0;
                }
            }
            ControllerMode::Normal | ControllerMode::HoldLast => {
                if healthy {
                    self.mode = ControllerMode::Normal;
                    self.healthy_run = self.healthy_run.saturating_add(1);
                    if self.healthy_run >= self.config.hold_budget_reset_frames.max(1) {
                        self.held = 0;
                    }
                } else {
                    self.fault();
                }
            }
        }
        self.mode
    }

    /// Count a fault in the current frame while in Normal or HoldLast (an unhealthy input, or an
    /// inversion that gave nothing usable): HoldLast if the hold budget allows, else Safe. No
    /// effect in Standby or Safe except resetting the healthy run.
    pub fn fault(&mut self) -> ControllerMode {
        self.healthy_run = 0;
        if matches!(self.mode, ControllerMode::Normal | ControllerMode::HoldLast) {
            if self.held < self.config.hold_frames {
                self.held += 1;
                self.mode = ControllerMode::HoldLast;
            } else {
                self.mode = ControllerMode::Safe;
            }
        }
        self.mode
    }
}

/// Gains of the safe-mode wings-level law (project choices).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafeModeConfig<T> {
    /// `K_φ` (rad of aileron per rad of roll), ≥ 0.
    pub roll_gain: T,
    /// `K_p` (rad of aileron per rad/s of roll rate), ≥ 0.
    pub roll_rate_gain_s: T,
    /// `|δa| ≤` this in safe mode (rad), ≥ 0.
    pub aileron_limit_rad: T,
}

impl<T: Real> SafeModeConfig<T> {
    /// `K_φ = 2`, `K_p = 0.5 s`, `|δa| ≤ 0.2 rad` (project choices). Strip theory for the seed
    /// wing (`docs/theory/controller.md, Part D`, "Safe-mode law") gives a roll inertia of
    /// 2.9e5 kg m², roll damping 3.7e6 N m s and aileron moment 3.0e5 N m/rad: the roll mode is
    /// first order (0.08 s) and this law levels the wing with a time constant ≈ 6.5 s, at most
    /// 0.015 rad/s of roll rate while the aileron is limited.
    pub fn seed() -> Self {
        Self {
            roll_gain: T::cast_f64(2.0),
            roll_rate_gain_s: T::cast_f64(0.5),
            aileron_limit_rad: T::cast_f64(0.2),
        }
    }

    /// Check the gains.
    pub fn validate(&self) -> Result<(), HealthConfigError> {
        let ok = [
            self.roll_gain,
            self.roll_rate_gain_s,
            self.aileron_limit_rad,
        ]
        .iter()
        .all(|x| x.is_finite_real() && *x >= T::zero());
        if ok {
            Ok(())
        } else {
            Err(HealthConfigError::SafeMode)
        }
    }
}

/// Which feedback the safe-mode law used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct SafeLawStatus {
    /// The roll-angle term was used (attitude healthy).
    pub used_roll_angle: bool,
    /// The roll-rate term was used (IMU rate healthy).
    pub used_roll_rate: bool,
    /// `|δa|` was limited.
    pub aileron_limited: bool,
}

/// Roll angle φ (3-1-2, about body axis 2, right wing down positive) from the attitude
/// quaternion `q_ir` (R → I): with the third row of C^{IR} (inertial Z in R components)
/// `z_r = (2(xz − wy), 2(yz + wx), 1 − 2(x² + y²))`, φ = atan2(−z_r1, z_r3). Returns `None` for a
/// non-finite or zero quaternion; finite for every finite input (atan2(0, 0) = 0 at ±90° pitch).
pub fn roll_angle_from_quaternion<T: Real>(q_ir: &[f32; 4]) -> Option<T> {
    let [w, x, y, z] = q_ir.map(T::cast_f32);
    let n2 = w * w + x * x + y * y + z * z;
    if !n2.is_finite_real() || n2 <= T::cast_f64(1.0e-12) {
        return None;
    }
    let two = T::cast_f64(2.0);
    // Normalise implicitly: both arguments scale with |q|².
    let z1 = two * (x * z - w * y);
    let z3 = n2 - two * (x * x + y * y);
    let phi = (-z1).fatan2(z3);
    if phi.is_finite_real() {
        Some(phi)
    } else {
        None
    }
}

/// The safe-mode demand: wings level with `δa = sat(K_φ φ + K_p p)` (p = roll rate, the IMU rate
/// about body axis 2); each term only if its channel (attitude, IMU rate) is healthy in
/// `report`, `δa = 0` if neither is; trim elevator, trim thrust per engine, no differential
/// thrust. `δa > 0` lowers the right flap and rolls left, so a right-wing-down roll (φ > 0) is
/// levelled. Finite for every input.
pub fn safe_mode_demand<T: Real>(
    safe: &SafeModeConfig<T>,
    allocation: &AllocationConfig<T>,
    frame: &SensorFrame,
    report: &HealthReport,
) -> (ControlDemand<T>, SafeLawStatus) {
    let mut status = SafeLawStatus::default();
    let mut da = T::zero();
    if report.channel_healthy(Channel::Attitude)
        && let Some(phi) = roll_angle_from_quaternion::<T>(&frame.imu.attitude_q_ir)
    {
        da += safe.roll_gain * phi;
        status.used_roll_angle = true;
    }
    let [_, p, _] = frame.imu.angular_rate_r_rad_s;
    let p = T::cast_f32(p);
    if report.channel_healthy(Channel::ImuRate) && p.is_finite_real() {
        da += safe.roll_rate_gain_s * p;
        status.used_roll_rate = true;
    }
    let lim = safe.aileron_limit_rad;
    if !da.is_finite_real() {
        da = T::zero();
        status.aileron_limited = true;
    } else if da > lim {
        da = lim;
        status.aileron_limited = true;
    } else if da < -lim {
        da = -lim;
        status.aileron_limited = true;
    }
    (
        ControlDemand {
            thrust_common_n: allocation.trim_thrust_n,
            delta_thrust_n: T::zero(),
            elevator_rad: allocation.trim_elevator_rad,
            aileron_rad: da,
        },
        status,
    )
}

/// Everything the [`Supervisor`] needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupervisorConfig<T> {
    /// Input checks.
    pub health: HealthConfig<T>,
    /// Mode frame counts.
    pub modes: ModeConfig,
    /// Safe-mode law.
    pub safe: SafeModeConfig<T>,
    /// Actuator limits and trim.
    pub allocation: AllocationConfig<T>,
}

impl<T: Real> SupervisorConfig<T> {
    /// All seed values.
    pub fn seed() -> Self {
        Self {
            health: HealthConfig::seed(),
            modes: ModeConfig::SEED,
            safe: SafeModeConfig::seed(),
            allocation: AllocationConfig::seed(),
        }
    }
}

/// Health and mode of one frame, from [`Supervisor::assess`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Assessment {
    /// Input checks.
    pub report: HealthReport,
    /// Mode for this frame (may still become HoldLast or Safe in [`Supervisor::command`] if the
    /// inversion gives nothing usable).
    pub mode: ControllerMode,
}

/// What [`Supervisor::command`] emitted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupervisorOutput<T> {
    /// The command (finite, within limits, `mode` set).
    pub command: ActuatorCommand,
    /// The mode that produced it.
    pub mode: ControllerMode,
    /// Allocation report (for HoldLast: the applied demand of the held command, flags and
    /// detail of re-emission).
    pub allocation: AllocationReport<T>,
    /// Safe-law feedback used (Safe mode, and HoldLast without a held command).
    pub safe_law: Option<SafeLawStatus>,
    /// The Normal-mode demand was missing or non-finite and was counted as a fault.
    pub demand_rejected: bool,
}

impl<T: Real> SupervisorOutput<T> {
    /// Copy what this stage knows into a telemetry record: `answers_seq`, `time_ns`, `mode`,
    /// `command_flags` and `unhealthy_channels` (from `report`, normally the frame's
    /// [`Assessment::report`]). The inversion fields are left to the caller.
    pub fn write_telemetry(&self, report: &HealthReport, telemetry: &mut Telemetry) {
        telemetry.answers_seq = self.command.answers_seq;
        telemetry.time_ns = self.command.time_ns;
        telemetry.mode = self.mode;
        telemetry.command_flags = self.command.flags;
        telemetry.unhealthy_channels = report.unhealthy_channels;
    }
}

/// Health monitor + mode machine + allocator: the last stage of every controller step.
///
/// Per frame: [`Supervisor::assess`] (checks, mode); if the mode is Normal run the estimators,
/// guidance and inversion; then [`Supervisor::command`] with their demand (or `None`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Supervisor<T> {
    monitor: HealthMonitor<T>,
    modes: ModeMachine,
    allocator: Allocator<T>,
    safe: SafeModeConfig<T>,
    last_report: Option<HealthReport>,
    last_good: Option<(ActuatorCommand, AllocationReport<T>)>,
}

impl<T: Real> Supervisor<T> {
    /// A supervisor in Standby; fails on any invalid configuration part.
    pub fn new(config: SupervisorConfig<T>) -> Result<Self, HealthConfigError> {
        config.safe.validate()?;
        Ok(Self {
            monitor: HealthMonitor::new(config.health)?,
            modes: ModeMachine::new(config.modes),
            allocator: Allocator::new(config.allocation).map_err(HealthConfigError::Allocation)?,
            safe: config.safe,
            last_report: None,
            last_good: None,
        })
    }

    /// Current mode.
    pub fn mode(&self) -> ControllerMode {
        self.modes.mode()
    }

    /// The mode machine (counters for telemetry and tests).
    pub fn mode_machine(&self) -> &ModeMachine {
        &self.modes
    }

    /// The input monitor.
    pub fn monitor(&self) -> &HealthMonitor<T> {
        &self.monitor
    }

    /// The allocator.
    pub fn allocator(&self) -> &Allocator<T> {
        &self.allocator
    }

    /// Replace the trim flown in Standby ([`Allocator::set_trim`]); the mode machine and the
    /// monitor are untouched.
    pub fn set_trim(
        &mut self,
        thrust_n: T,
        elevator_rad: T,
    ) -> Result<(), crate::allocation::AllocationConfigError> {
        self.allocator.set_trim(thrust_n, elevator_rad)
    }

    /// Check a frame and advance the mode machine. `engaged`: a mission is active.
    pub fn assess(
        &mut self,
        frame: &SensorFrame,
        now_ns: Option<u64>,
        engaged: bool,
    ) -> Assessment {
        let report = self.monitor.assess(frame, now_ns);
        let mode = self.modes.step(report.healthy, engaged);
        self.last_report = Some(report);
        Assessment { report, mode }
    }

    /// Emit the command answering `frame` in the current mode. `normal_demand` is the
    /// inversion's output (used in Normal only); `None` or a non-finite component in Normal is
    /// counted as a fault (HoldLast, or Safe when the hold budget is spent). `extra_flags`
    /// (e.g. `NEWTON_NOT_CONVERGED`) are carried into the command.
    pub fn command(
        &mut self,
        frame: &SensorFrame,
        normal_demand: Option<&ControlDemand<T>>,
        extra_flags: u32,
    ) -> SupervisorOutput<T> {
        let report = self.last_report.unwrap_or(HealthReport {
            unhealthy_channels: validity::ALL,
            channel_faults: [0; CHANNEL_COUNT],
            frame_faults: 0,
            sequence: SequenceEvent::First,
            strain_station_healthy: 0,
            healthy_strain_stations: 0,
            frame_usable: false,
            healthy: false,
        });
        let mut demand_rejected = false;
        if self.modes.mode() == ControllerMode::Normal {
            match normal_demand {
                Some(d) if d.is_finite() => {
                    let header = self.header(frame, ControllerMode::Normal, extra_flags);
                    let (command, allocation) = self.allocator.allocate(d, &header);
                    self.last_good = Some((command, allocation));
                    return SupervisorOutput {
                        command,
                        mode: ControllerMode::Normal,
                        allocation,
                        safe_law: None,
                        demand_rejected: false,
                    };
                }
                _ => {
                    demand_rejected = true;
                    self.modes.fault();
                }
            }
        }
        let mode = self.modes.mode();
        if matches!(mode, ControllerMode::Safe | ControllerMode::Standby) {
            // A command from before Safe/Standby is no longer "the last good command": HoldLast
            // right after recovery flies the safe law until Normal has produced a new one.
            self.last_good = None;
        }
        match (mode, self.last_good) {
            (ControllerMode::HoldLast, Some((held, held_report))) => {
                let keep = held.flags
                    & (hal::messages::command_flags::THRUST_SATURATED
                        | hal::messages::command_flags::FLAP_SATURATED
                        | hal::messages::command_flags::YAW_SATURATED);
                let header = self.header(frame, mode, extra_flags | keep);
                let target = crate::allocation::Actuators::from_command(&held);
                let (command, det) = self.allocator.emit(&target, &header);
                SupervisorOutput {
                    command,
                    mode,
                    allocation: AllocationReport {
                        applied: held_report.applied,
                        flags: command.flags,
                        detail: det,
                    },
                    safe_law: None,
                    demand_rejected,
                }
            }
            (ControllerMode::Standby, _) => {
                let header = self.header(frame, mode, extra_flags);
                let trim = ControlDemand::trim(self.allocator.config());
                let (command, allocation) = self.allocator.allocate(&trim, &header);
                SupervisorOutput {
                    command,
                    mode,
                    allocation,
                    safe_law: None,
                    demand_rejected,
                }
            }
            // Safe, or HoldLast with nothing to hold: the wings-level law.
            _ => {
                let (demand, law) =
                    safe_mode_demand(&self.safe, self.allocator.config(), frame, &report);
                let header = self.header(frame, mode, extra_flags);
                let (command, allocation) = self.allocator.allocate(&demand, &header);
                SupervisorOutput {
                    command,
                    mode,
                    allocation,
                    safe_law: Some(law),
                    demand_rejected,
                }
            }
        }
    }

    fn header(&self, frame: &SensorFrame, mode: ControllerMode, flags: u32) -> CommandHeader {
        CommandHeader {
            answers_seq: frame.seq,
            time_ns: frame.time_ns,
            mode,
            flags,
        }
    }
}
