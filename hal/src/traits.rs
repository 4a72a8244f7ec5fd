//! Hardware-abstraction traits.
//!
//! The flight software's executive loop is written once against these traits. The SIL host
//! wrapper implements them over iceoryx2 (feature `host`), a flight-computer port over its
//! drivers (DMA'd sensor buses, PWM/ESC outputs, a telemetry UART through [`crate::serial`]).
//! All methods are non-panicking and allocation-free; errors are the implementer's typed errors.

use crate::messages::{ActuatorCommand, MissionUpload, SensorFrame, Telemetry};

/// Source of sensor frames (plant over IPC in SIL; sensor drivers on the flight computer).
pub trait SensorSource {
    /// Transport or driver error.
    type Error;
    /// Return the next frame if one has arrived, without blocking.
    fn try_recv_sensor_frame(&mut self) -> Result<Option<SensorFrame>, Self::Error>;
    /// Block until a frame arrives or `timeout_ns` passes (on the implementer's clock); `Ok(None)`
    /// on timeout. The host implementation sleeps on an iceoryx2 event, a flight implementation
    /// waits for the sensor-bus interrupt.
    fn wait_sensor_frame(&mut self, timeout_ns: u64) -> Result<Option<SensorFrame>, Self::Error>;
}

/// Sink for actuator commands (plant over IPC in SIL; flap servos and engine controllers).
pub trait ActuatorSink {
    /// Transport or driver error.
    type Error;
    /// Send one command; it is applied until the next one (zero-order hold).
    fn send_actuator_command(&mut self, command: &ActuatorCommand) -> Result<(), Self::Error>;
}

/// Monotonic time base of the flight software.
pub trait MonotonicClock {
    /// Nanoseconds since an arbitrary epoch; never decreases.
    fn now_ns(&self) -> u64;
}

/// Link to the ground station: mission uploads in, telemetry out.
pub trait GroundLink {
    /// Transport or driver error.
    type Error;
    /// Return a newly uploaded mission, if any, without blocking.
    fn try_recv_mission(&mut self) -> Result<Option<MissionUpload>, Self::Error>;
    /// Send one telemetry record (best effort: a link may drop records under load).
    fn send_telemetry(&mut self, telemetry: &Telemetry) -> Result<(), Self::Error>;
}
