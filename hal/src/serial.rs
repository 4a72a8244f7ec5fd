//! The hardware-abstraction traits implemented over a byte stream (UART, USB CDC, a radio modem)
//! with the [`crate::codec`] framing. One [`SerialLink`] carries every message kind in both
//! directions; what each end sends and accepts is decided by which traits it uses.

use crate::codec::{
    self, Accepts, AnyKind, AnyMessage, DecodeError, FrameReceiver, MAX_FRAME_LEN, WireMessage,
};
use crate::messages::{ActuatorCommand, BoardReport, MissionUpload, SensorFrame, Telemetry};
use crate::params::VehicleParams;
use crate::traits::{ActuatorSink, GroundLink, MonotonicClock, SensorSource};
use core::marker::PhantomData;

/// A non-blocking byte stream.
pub trait ByteStream {
    /// Driver error.
    type Error;
    /// The next received byte, or `None` if none is waiting.
    fn read_byte(&mut self) -> Result<Option<u8>, Self::Error>;
    /// Queue `bytes` for transmission.
    fn write_bytes(&mut self, bytes: &[u8]) -> Result<(), Self::Error>;
}

/// Upper bound on bytes consumed by one poll, so a flooding peer cannot stall the control loop.
pub const MAX_BYTES_PER_POLL: usize = 4 * MAX_FRAME_LEN;

/// Link statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LinkStats {
    /// Frames decoded.
    pub frames_ok: u64,
    /// Frames rejected (corrupted, truncated, wrong version ...).
    pub frames_rejected: u64,
    /// The most recent rejection.
    pub last_error: Option<DecodeError>,
    /// Messages replaced in their one-deep slot before being read.
    pub overwritten: u64,
}

/// Errors of a [`SerialLink`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LinkError<E> {
    /// The byte stream failed.
    Stream(E),
    /// The message could not be encoded (cannot happen for the contract's types).
    Encode(codec::EncodeError),
}

/// The traits of [`crate::traits`] over a [`ByteStream`]. Received messages wait in one-deep
/// slots per kind (the newest wins; overwrites are counted). `A` names the kinds this end
/// decodes ([`codec::FlightComputerKinds`] on a flight computer; others are rejected as
/// [`DecodeError::WrongKind`]).
pub struct SerialLink<S, C, A = AnyKind> {
    stream: S,
    clock: C,
    rx: FrameReceiver,
    sensor: Option<SensorFrame>,
    command: Option<ActuatorCommand>,
    mission: Option<MissionUpload>,
    telemetry: Option<Telemetry>,
    board: Option<BoardReport>,
    params: Option<VehicleParams>,
    /// Statistics since creation.
    pub stats: LinkStats,
    accepts: PhantomData<A>,
}

fn put<T>(slot: &mut Option<T>, value: T, overwritten: &mut u64) {
    if slot.replace(value).is_some() {
        *overwritten = overwritten.saturating_add(1);
    }
}

impl<S: ByteStream, C: MonotonicClock> SerialLink<S, C> {
    /// A link over `stream` that decodes every kind, timing waits with `clock`.
    pub fn new(stream: S, clock: C) -> Self {
        Self::accepting(stream, clock)
    }
}

impl<S: ByteStream, C: MonotonicClock, A: Accepts> SerialLink<S, C, A> {
    /// A link over `stream` that decodes the kinds of `A`, timing waits with `clock`.
    pub fn accepting(stream: S, clock: C) -> Self {
        Self {
            stream,
            clock,
            rx: FrameReceiver::new(),
            sensor: None,
            command: None,
            mission: None,
            telemetry: None,
            board: None,
            params: None,
            stats: LinkStats::default(),
            accepts: PhantomData,
        }
    }

    /// The underlying stream (e.g. to inspect a loopback in tests).
    pub fn stream_mut(&mut self) -> &mut S {
        &mut self.stream
    }

    /// Drain up to [`MAX_BYTES_PER_POLL`] received bytes into the message slots.
    pub fn poll(&mut self) -> Result<(), LinkError<S::Error>> {
        for _ in 0..MAX_BYTES_PER_POLL {
            let Some(byte) = self.stream.read_byte().map_err(LinkError::Stream)? else {
                break;
            };
            match self.rx.push_accepting::<A>(byte) {
                None => {}
                Some(Ok(message)) => {
                    self.stats.frames_ok = self.stats.frames_ok.saturating_add(1);
                    let ow = &mut self.stats.overwritten;
                    match message {
                        AnyMessage::SensorFrame(m) => put(&mut self.sensor, m, ow),
                        AnyMessage::ActuatorCommand(m) => put(&mut self.command, m, ow),
                        AnyMessage::MissionUpload(m) => put(&mut self.mission, m, ow),
                        AnyMessage::Telemetry(m) => put(&mut self.telemetry, m, ow),
                        AnyMessage::BoardReport(m) => put(&mut self.board, m, ow),
                        AnyMessage::VehicleParams(m) => put(&mut self.params, m, ow),
                    }
                }
                Some(Err(e)) => {
                    self.stats.frames_rejected = self.stats.frames_rejected.saturating_add(1);
                    self.stats.last_error = Some(e);
                }
            }
        }
        Ok(())
    }

    /// Encode and send any contract message.
    pub fn send<M: WireMessage>(&mut self, message: &M) -> Result<(), LinkError<S::Error>> {
        let mut frame = [0u8; MAX_FRAME_LEN];
        let n = codec::encode(message, &mut frame).map_err(LinkError::Encode)?;
        self.stream
            .write_bytes(frame.get(..n).unwrap_or(&[]))
            .map_err(LinkError::Stream)
    }

    /// Take a received actuator command (plant/ground side of the link).
    pub fn try_recv_actuator_command(
        &mut self,
    ) -> Result<Option<ActuatorCommand>, LinkError<S::Error>> {
        self.poll()?;
        Ok(self.command.take())
    }

    /// Take a received board report (ground side of the link).
    pub fn try_recv_board_report(&mut self) -> Result<Option<BoardReport>, LinkError<S::Error>> {
        self.poll()?;
        Ok(self.board.take())
    }

    /// Take a received vehicle parameter set (flight-computer side of the link).
    pub fn try_recv_vehicle_params(
        &mut self,
    ) -> Result<Option<VehicleParams>, LinkError<S::Error>> {
        self.poll()?;
        Ok(self.params.take())
    }

    /// Take received telemetry (ground side of the link).
    pub fn try_recv_telemetry(&mut self) -> Result<Option<Telemetry>, LinkError<S::Error>> {
        self.poll()?;
        Ok(self.telemetry.take())
    }
}

impl<S: ByteStream, C: MonotonicClock, A: Accepts> SensorSource for SerialLink<S, C, A> {
    type Error = LinkError<S::Error>;

    fn try_recv_sensor_frame(&mut self) -> Result<Option<SensorFrame>, Self::Error> {
        self.poll()?;
        Ok(self.sensor.take())
    }

    /// Polls until a frame arrives or the clock passes the deadline. A byte stream has no
    /// wake-up event of its own, so this spins on the clock; a flight port would sleep until
    /// the UART interrupt instead.
    fn wait_sensor_frame(&mut self, timeout_ns: u64) -> Result<Option<SensorFrame>, Self::Error> {
        let deadline = self.clock.now_ns().saturating_add(timeout_ns);
        loop {
            if let Some(frame) = self.try_recv_sensor_frame()? {
                return Ok(Some(frame));
            }
            if self.clock.now_ns() >= deadline {
                return Ok(None);
            }
        }
    }
}

impl<S: ByteStream, C: MonotonicClock, A: Accepts> ActuatorSink for SerialLink<S, C, A> {
    type Error = LinkError<S::Error>;

    fn send_actuator_command(&mut self, command: &ActuatorCommand) -> Result<(), Self::Error> {
        self.send(command)
    }
}

impl<S: ByteStream, C: MonotonicClock, A: Accepts> GroundLink for SerialLink<S, C, A> {
    type Error = LinkError<S::Error>;

    fn try_recv_mission(&mut self) -> Result<Option<MissionUpload>, Self::Error> {
        self.poll()?;
        Ok(self.mission.take())
    }

    fn send_telemetry(&mut self, telemetry: &Telemetry) -> Result<(), Self::Error> {
        self.send(telemetry)
    }
}
