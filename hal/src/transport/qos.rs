//! Quality of service, explicit per service and per pacing mode.
//!
//! iceoryx2's defaults (subscriber buffer 2, no history, overflow silently replaces the oldest
//! sample) suit neither mode of a SIL run, so every service states its QoS here.

use std::time::Duration;

/// How the plant and the flight software are paced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PacingMode {
    /// The plant publishes frame k and waits for the command answering k before integrating the
    /// next control interval: deterministic, nothing may ever be dropped.
    #[default]
    Lockstep,
    /// The plant runs against the wall clock; a late reader gets the newest data, old samples are
    /// overwritten (and the loss is counted through the sequence numbers).
    Realtime,
}

/// Which buffered sample a receive returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReceivePolicy {
    /// The oldest buffered sample (every sample is consumed in order).
    Fifo,
    /// The newest buffered sample; older buffered samples are consumed too (each is still seen
    /// by the sequence monitor) and counted as superseded.
    Newest,
}

/// QoS of one channel (a publish–subscribe service and its event service).
///
/// When a service already exists, opening it requires at least these capacities and exactly the
/// same overflow behaviour; a plant in lockstep and a flight software in realtime mode therefore
/// fail to connect instead of silently mixing semantics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChannelQos {
    /// Samples each subscriber can hold before overflow or back-pressure.
    pub buffer_size: usize,
    /// Samples a publisher keeps for subscribers that connect later (0: none).
    pub history_size: usize,
    /// `true`: a full subscriber buffer drops its oldest sample (newest wins). `false`: the
    /// publisher retries until the subscriber makes room (never drops), bounded by `send_guard`.
    pub safe_overflow: bool,
    /// Wall-clock bound of a send blocked by a full subscriber buffer (only without
    /// `safe_overflow`); after it the send fails instead of deadlocking a run.
    pub send_guard: Duration,
    /// Publishers the service supports.
    pub max_publishers: usize,
    /// Subscribers the service supports (e.g. the flight software plus a recorder).
    pub max_subscribers: usize,
    /// Nodes (processes) that may open the service.
    pub max_nodes: usize,
    /// Which buffered sample a receive returns.
    pub receive: ReceivePolicy,
}

impl ChannelQos {
    /// Lockstep stream: a 64-deep FIFO (lockstep keeps at most one frame in flight, so 64 is
    /// ample), no overflow: a full buffer blocks the sender for up to 10 s instead of dropping.
    pub const fn lockstep_stream() -> Self {
        Self {
            buffer_size: 64,
            history_size: 0,
            safe_overflow: false,
            send_guard: Duration::from_secs(10),
            max_publishers: 2,
            max_subscribers: 4,
            max_nodes: 8,
            receive: ReceivePolicy::Fifo,
        }
    }

    /// Realtime control stream: a 2-deep buffer, the oldest sample is overwritten, a receive
    /// returns the newest sample.
    pub const fn realtime_stream() -> Self {
        Self {
            buffer_size: 2,
            history_size: 0,
            safe_overflow: true,
            send_guard: Duration::ZERO,
            max_publishers: 2,
            max_subscribers: 4,
            max_nodes: 8,
            receive: ReceivePolicy::Newest,
        }
    }

    /// Realtime record stream (telemetry): newest wins on overflow, but 64 deep so that a
    /// recorder polling at a few hertz loses nothing at control rates of a few hundred hertz.
    pub const fn realtime_record() -> Self {
        Self {
            buffer_size: 64,
            receive: ReceivePolicy::Fifo,
            ..Self::realtime_stream()
        }
    }

    /// Mission uploads: the publisher keeps the last mission as history, so a flight software
    /// that starts after the upload still receives it; a receive returns the newest mission (a
    /// new upload replaces the active one). Overflow follows the pacing mode.
    pub const fn mission(mode: PacingMode) -> Self {
        let base = match mode {
            PacingMode::Lockstep => Self::lockstep_stream(),
            PacingMode::Realtime => Self::realtime_stream(),
        };
        Self {
            buffer_size: 4,
            history_size: 1,
            receive: ReceivePolicy::Newest,
            ..base
        }
    }

    /// The same QoS with another receive policy (a local choice of the subscriber; it does not
    /// affect the service).
    pub const fn with_receive(self, receive: ReceivePolicy) -> Self {
        Self { receive, ..self }
    }
}

/// The QoS of the four contract services for one pacing mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TransportQos {
    /// The pacing mode these settings implement.
    pub mode: PacingMode,
    /// Sensor frames, plant → flight software.
    pub sensor: ChannelQos,
    /// Actuator commands, flight software → plant.
    pub command: ChannelQos,
    /// Mission uploads, runner → flight software.
    pub mission: ChannelQos,
    /// Telemetry, flight software → runner.
    pub telemetry: ChannelQos,
}

impl TransportQos {
    /// The settings of `mode`: lockstep is lossless FIFO everywhere (with history for the
    /// mission); realtime uses 2-deep newest-wins control streams and a 64-deep telemetry
    /// buffer.
    pub const fn for_mode(mode: PacingMode) -> Self {
        match mode {
            PacingMode::Lockstep => Self {
                mode,
                sensor: ChannelQos::lockstep_stream(),
                command: ChannelQos::lockstep_stream(),
                mission: ChannelQos::mission(mode),
                telemetry: ChannelQos::lockstep_stream(),
            },
            PacingMode::Realtime => Self {
                mode,
                sensor: ChannelQos::realtime_stream(),
                command: ChannelQos::realtime_stream(),
                mission: ChannelQos::mission(mode),
                telemetry: ChannelQos::realtime_record(),
            },
        }
    }
}

impl Default for TransportQos {
    fn default() -> Self {
        Self::for_mode(PacingMode::Lockstep)
    }
}
