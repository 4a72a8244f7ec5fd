//! The supervisor: health monitor, mode machine, safe law and allocator in one controller
//! stage.

use hal::messages::{ActuatorCommand, ControllerMode, SensorFrame, Telemetry, validity};
use hal::sequence::SequenceEvent;

use super::{
    CHANNEL_COUNT, HealthConfig, HealthConfigError, HealthMonitor, HealthReport, ModeConfig,
    ModeMachine, SafeLawStatus, SafeModeConfig, safe_mode_demand,
};
use crate::Real;
use crate::allocation::{
    AllocationConfig, AllocationReport, Allocator, CommandHeader, ControlDemand,
};
use crate::kept::Kept;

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
    /// Every threshold, gain and limit zero, in `const` contexts (storage, not a
    /// configuration [`Supervisor::new`] accepts).
    pub const fn zero() -> Self {
        let z = T::ZERO;
        Self {
            health: HealthConfig::zero(),
            modes: ModeConfig {
                hold_frames: 0,
                hold_budget_reset_frames: 0,
                recovery_frames: 0,
            },
            safe: SafeModeConfig {
                roll_gain: z,
                roll_rate_gain_s: z,
                aileron_limit_rad: z,
            },
            allocation: AllocationConfig::zero(),
        }
    }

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
    last_report: Kept<HealthReport>,
    last_good: Kept<(ActuatorCommand, AllocationReport<T>)>,
}

/// The empty [`Kept`] report's placeholder (never read).
const NO_REPORT: HealthReport = HealthReport {
    unhealthy_channels: 0,
    channel_faults: [0; CHANNEL_COUNT],
    frame_faults: 0,
    sequence: SequenceEvent::First,
    strain_station_healthy: 0,
    healthy_strain_stations: 0,
    frame_usable: false,
    healthy: false,
};

impl<T: Real> Supervisor<T> {
    /// Standby with a zero configuration and no history, in `const` contexts (storage,
    /// replaced before use).
    pub(crate) const fn blank() -> Self {
        Self {
            monitor: HealthMonitor::blank(),
            modes: ModeMachine::blank(),
            allocator: Allocator::blank(),
            safe: SupervisorConfig::zero().safe,
            last_report: Kept::empty(NO_REPORT),
            last_good: Kept::empty((ActuatorCommand::NEUTRAL, AllocationReport::zero())),
        }
    }

    /// A supervisor in Standby; fails on any invalid configuration part.
    pub fn new(config: SupervisorConfig<T>) -> Result<Self, HealthConfigError> {
        config.safe.validate()?;
        Ok(Self {
            monitor: HealthMonitor::new(config.health)?,
            modes: ModeMachine::new(config.modes),
            allocator: Allocator::new(config.allocation).map_err(HealthConfigError::Allocation)?,
            safe: config.safe,
            last_report: Kept::empty(NO_REPORT),
            last_good: Kept::empty((ActuatorCommand::NEUTRAL, AllocationReport::zero())),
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
        self.last_report.set(report);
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
        let report = self.last_report.copied().unwrap_or(HealthReport {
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
                    self.last_good.set((command, allocation));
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
            self.last_good.clear();
        }
        match (mode, self.last_good.copied()) {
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
