//! The input monitor: per-channel checks (validity bits, non-finite values, plausibility
//! ranges, stuck values) and frame-level checks (sequence numbers, time stamps, age) of a
//! [`SensorFrame`], reported as a [`HealthReport`].

use hal::messages::{MAX_STRAIN_STATIONS, SensorFrame, validity};
use hal::sequence::{SequenceEvent, SequenceMonitor};

use crate::Real;
use crate::allocation::AllocationConfigError;

// Named only in documentation.
#[cfg(doc)]
use super::{ModeConfig, SafeModeConfig};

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
    /// Every threshold zero, in `const` contexts (storage, not a configuration
    /// [`HealthMonitor::new`] accepts).
    pub const fn zero() -> Self {
        let z = T::ZERO;
        let r = Range { min: z, max: z };
        Self {
            required_channels: 0,
            imu_rate_abs_max_rad_s: z,
            imu_accel_abs_max_m_s2: z,
            attitude_norm_tolerance: z,
            gnss_horizontal_abs_max_m: z,
            gnss_altitude_m: r,
            gnss_velocity_abs_max_m_s: z,
            airspeed_m_s: r,
            alpha_abs_max_rad: z,
            beta_abs_max_rad: z,
            curvature_abs_max_per_m: z,
            arc_length_abs_max_m: z,
            axial_strain_abs_max: z,
            temperature_k: r,
            expected_strain_stations: 0,
            min_healthy_strain_stations: 0,
            stuck_frames: [0; CHANNEL_COUNT],
            stuck_min_speed_m_s: z,
            max_seq_gap: 0,
            max_frame_interval_ns: 0,
            max_age_ns: 0,
            resync_frames: 0,
        }
    }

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
    pub strain_station_healthy: u64,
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
    /// is bit `j` of [`Self::strain_station_healthy`]; entries beyond the frame's capacity are `false`. Assumes
    /// the onboard geometry's station `j` is the frame's station `j` (set
    /// `expected_strain_stations = NS` so that a different count is reported as malformed).
    pub fn station_valid<const NS: usize>(&self) -> [bool; NS] {
        let mut out = [false; NS];
        for (j, v) in out.iter_mut().enumerate().take(MAX_STRAIN_STATIONS) {
            *v = self.strain_station_healthy & (1u64 << j) != 0;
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
    /// A zero configuration that has seen nothing, in `const` contexts (storage, replaced
    /// before use).
    pub(crate) const fn blank() -> Self {
        Self {
            config: HealthConfig::zero(),
            sequence: SequenceMonitor::new(),
            last_time_ns: None,
            previous: None,
            repeats: [0; CHANNEL_COUNT],
            out_of_order_run: 0,
            resyncs: 0,
        }
    }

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
    fn check_strain_stations(&self, frame: &SensorFrame) -> (u64, u32) {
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
        let mut healthy = 0u64;
        let mut prev_s: Option<f32> = None;
        let rows = st
            .arc_length_m
            .iter()
            .zip(st.curvature_b_per_m.iter())
            .zip(st.axial_strain.iter())
            .zip(st.temperature_k.iter())
            .take(n);
        for (j, (((s, k), g), temp)) in rows.enumerate() {
            let bit = 1u64 << j;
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
