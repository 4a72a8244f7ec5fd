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
//! (7) and [`MAX_STRAIN_STATIONS`] (48); no function panics.

mod modes;
mod monitor;
mod safe_law;
mod supervisor;

pub use modes::{ModeConfig, ModeMachine};
pub use monitor::{
    CHANNEL_COUNT, Channel, HealthConfig, HealthConfigError, HealthMonitor, HealthReport, Range,
    fault, frame_fault,
};
pub use safe_law::{SafeLawStatus, SafeModeConfig, roll_angle_from_quaternion, safe_mode_demand};
pub use supervisor::{Assessment, Supervisor, SupervisorConfig, SupervisorOutput};

// Named only in documentation.
#[cfg(doc)]
use crate::allocation::Allocator;
#[cfg(doc)]
use hal::messages::{MAX_STRAIN_STATIONS, SensorFrame, validity};
#[cfg(doc)]
use hal::sequence::SequenceMonitor;
