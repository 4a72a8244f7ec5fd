//! The flight computer's executive: the loop a board runs around the controller, written once
//! against the `hal` serial link so every board (the PIL emulator boards, flight hardware)
//! shares it and the host can test it.
//!
//! Protocol on the link (one [`SerialLink`] carries every message both ways):
//!
//! ```text
//! ground ─► VehicleParams            the vehicle: checked and held (once, before the first mission)
//! board  ─► BoardReport              WaitingForMission, or ParamsRefused (refusal_code)
//! ground ─► MissionUpload            the first one initialises the controller
//! board  ─► BoardReport              Running (init_ticks), or MissionRefused (refusal_code)
//! ground ─► [MissionUpload] SensorFrame k
//! board  ─► Telemetry k, BoardReport k, ActuatorCommand k      (the command last)
//! ```
//!
//! Until the controller is initialised the board answers every frame in Standby: telemetry
//! with `params_crc32` 0 (unconfigured) or the held set's CRC, its report (state and refusal
//! code) and a neutral command. Once flying, the parameter set is locked: another set is
//! refused ([`ConfigError::ConfigLocked`]), the same one acknowledged.
//!
//! A mission received before a frame is applied before that frame is stepped (the serial
//! stream keeps the order, so the result is deterministic). Frames that are not newer than the
//! last stepped one are ignored. The command goes last so a ground side woken by it finds the
//! telemetry and the report of the same step already there.
//!
//! The board supplies a tick counter ([`TickCounter`]) and a stack probe ([`StackProbe`]); the
//! executive measures the controller's init and step in ticks and reports them with the stack
//! peak in a [`BoardReport`] after every step (`docs/porting.md`).

use crate::controller::ConfigError;
use crate::vehicle::{FlightController, flight_config};
use hal::codec::Accepts;
use hal::serial::{ByteStream, LinkError, SerialLink};
use hal::traits::{ActuatorSink, GroundLink, MonotonicClock, SensorSource};
use hal::{
    ActuatorCommand, BoardReport, BoardState, ControllerMode, MissionUpload, SensorFrame,
    Telemetry, VehicleParams,
};

/// A free-running tick counter of the board (cycle counter, SysTick, a hardware timer).
pub trait TickCounter {
    /// A reading of the counter.
    type Mark: Copy;
    /// Read the counter now.
    fn mark(&self) -> Self::Mark;
    /// Ticks from `since` to now (correct for intervals shorter than the counter's wrap).
    fn ticks_since(&self, since: Self::Mark) -> u32;
    /// Tick rate (Hz).
    fn hz(&self) -> u32;
}

/// Measures the deepest stack use since reset (e.g. by painting the stack at reset).
pub trait StackProbe {
    /// Deepest stack use so far (bytes).
    fn peak_bytes(&mut self) -> u32;
    /// Size of the stack region (bytes).
    fn size_bytes(&self) -> u32;
}

/// What one [`Executive::service`] call did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Serviced {
    /// Nothing was waiting.
    Idle,
    /// A vehicle parameter set was accepted.
    Configured,
    /// A frame was answered in Standby: no controller yet.
    AnsweredStandby,
    /// A first mission initialised the controller.
    Initialised,
    /// A mission was refused (at initialisation or as a replacement).
    Refused(u32),
    /// One sensor frame was stepped and answered.
    Stepped,
}

/// The executive's state around one f32 seed controller.
pub struct Executive<'c, K: TickCounter, P: StackProbe> {
    controller: &'c mut FlightController<f32>,
    params: Option<VehicleParams>,
    counter: K,
    probe: P,
    report: BoardReport,
    mission_id: u32,
    last_seq: Option<u32>,
}

impl<'c, K: TickCounter, P: StackProbe> Executive<'c, K, P> {
    /// An executive that configures `controller` in place when the first mission arrives
    /// (static storage on a board, [`FlightController::unconfigured`]: the controller, 39 KB in
    /// f32, never lives on the stack). Whatever `controller` held is dropped from use.
    pub fn new(controller: &'c mut FlightController<f32>, counter: K, probe: P) -> Self {
        controller.unconfigure();
        let report = BoardReport {
            clock_hz: counter.hz(),
            stack_size_bytes: probe.size_bytes(),
            ..BoardReport::default()
        };
        Self {
            controller,
            params: None,
            counter,
            probe,
            report,
            mission_id: 0,
            last_seq: None,
        }
    }

    /// The latest report (also sent over the link).
    pub fn report(&self) -> &BoardReport {
        &self.report
    }

    /// Serve the link once: take a parameter set, initialise on the first mission, apply
    /// replacement missions, step a waiting sensor frame and answer it. Never blocks; a board
    /// calls it in its main loop.
    pub fn service<S: ByteStream, C: MonotonicClock, A: Accepts>(
        &mut self,
        link: &mut SerialLink<S, C, A>,
    ) -> Result<Serviced, LinkError<S::Error>> {
        if let Some(params) = link.try_recv_vehicle_params()? {
            let outcome = self.configure(&params);
            link.send(&self.report)?;
            return Ok(outcome);
        }
        let mission = link.try_recv_mission()?;
        self.report.frames_rejected = u32::try_from(link.stats.frames_rejected).unwrap_or(u32::MAX);
        if !self.controller.is_configured() {
            if let Some(mission) = mission {
                let outcome = self.initialise(&mission);
                link.send(&self.report)?;
                return Ok(outcome);
            }
            let Some(frame) = link.try_recv_sensor_frame()? else {
                return Ok(Serviced::Idle);
            };
            self.answer_standby(link, &frame)?;
            return Ok(Serviced::AnsweredStandby);
        }
        let mut outcome = Serviced::Idle;
        if let Some(m) = mission
            && m.mission_id != self.mission_id
        {
            match self.controller.upload_mission(&m) {
                Ok(()) => self.mission_id = m.mission_id,
                Err(e) => {
                    self.refuse(e);
                    outcome = Serviced::Refused(e.code());
                }
            }
        }
        let Some(frame) = link.try_recv_sensor_frame()? else {
            return Ok(outcome);
        };
        if let Some(last) = self.last_seq
            && frame.seq.wrapping_sub(last).wrapping_sub(1) >= 1 << 31
        {
            return Ok(outcome);
        }
        self.last_seq = Some(frame.seq);
        let t0 = self.counter.mark();
        let out = self.controller.step(&frame);
        let ticks = self.counter.ticks_since(t0);
        let mut telemetry = out.telemetry;
        telemetry.step_duration_ns = ticks_to_ns(ticks, self.report.clock_hz);
        self.report.answers_seq = frame.seq;
        self.report.step_ticks = ticks;
        self.report.steps = self.report.steps.saturating_add(1);
        self.report.stack_peak_bytes = self.probe.peak_bytes();
        link.send_telemetry(&telemetry)?;
        link.send(&self.report)?;
        link.send_actuator_command(&out.command)?;
        Ok(Serviced::Stepped)
    }

    /// Hold a parameter set that passes its checks; before the first mission only.
    fn configure(&mut self, params: &VehicleParams) -> Serviced {
        if self.controller.is_configured() {
            if self.params.is_some_and(|p| p.crc32 == params.crc32) {
                return Serviced::Configured;
            }
            self.refuse(ConfigError::ConfigLocked);
            return Serviced::Refused(ConfigError::ConfigLocked.code());
        }
        match params.check() {
            Ok(()) => {
                self.params = Some(*params);
                self.report.state = BoardState::WaitingForMission;
                self.report.refusal_code = 0;
                Serviced::Configured
            }
            Err(e) => {
                let e = ConfigError::Params(e);
                self.params = None;
                self.refuse(e);
                self.report.state = BoardState::ParamsRefused;
                Serviced::Refused(e.code())
            }
        }
    }

    /// Answer a frame without a controller: Standby telemetry, the report, a neutral command.
    fn answer_standby<S: ByteStream, C: MonotonicClock, A: Accepts>(
        &mut self,
        link: &mut SerialLink<S, C, A>,
        frame: &SensorFrame,
    ) -> Result<(), LinkError<S::Error>> {
        let telemetry = Telemetry {
            answers_seq: frame.seq,
            time_ns: frame.time_ns,
            mode: ControllerMode::Standby,
            params_crc32: self.params.map_or(0, |p| p.crc32),
            ..Telemetry::ZERO
        };
        let command = ActuatorCommand {
            answers_seq: frame.seq,
            time_ns: frame.time_ns,
            ..ActuatorCommand::NEUTRAL
        };
        self.report.answers_seq = frame.seq;
        link.send_telemetry(&telemetry)?;
        link.send(&self.report)?;
        link.send_actuator_command(&command)
    }

    #[inline(never)]
    fn initialise(&mut self, mission: &MissionUpload) -> Serviced {
        let Some(params) = self.params else {
            self.refuse(ConfigError::Unconfigured);
            return Serviced::Refused(ConfigError::Unconfigured.code());
        };
        let t0 = self.counter.mark();
        let result = flight_config::<f32>(&params, mission.payload_mass_kg)
            .and_then(|cfg| self.controller.configure(&cfg, mission));
        let ticks = self.counter.ticks_since(t0);
        match result {
            Ok(()) => {
                self.mission_id = mission.mission_id;
                self.report.state = BoardState::Running;
                self.report.init_ticks = ticks;
                self.report.stack_peak_bytes = self.probe.peak_bytes();
                Serviced::Initialised
            }
            Err(e) => {
                self.refuse(e);
                self.report.state = BoardState::MissionRefused;
                self.report.stack_peak_bytes = self.probe.peak_bytes();
                Serviced::Refused(e.code())
            }
        }
    }

    fn refuse(&mut self, e: ConfigError) {
        self.report.refusal_code = e.code();
        self.report.missions_refused = self.report.missions_refused.saturating_add(1);
    }
}

/// `ticks` of a `hz` clock in ns, saturating (0 for a clock without a rate).
fn ticks_to_ns(ticks: u32, hz: u32) -> u32 {
    if hz == 0 {
        return 0;
    }
    // In f32 on the FPU rather than by a 64-bit division (no soft divide routine in the
    // image): 1e-7 relative, far below the tick itself. The cast saturates.
    (ticks as f32 * (1e9 / hz as f32)) as u32
}
