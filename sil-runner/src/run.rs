//! `sil-runner run`: one scenario, flown by ONE loop body ([`fly`], the plant side) against ONE
//! controller side ([`crate::link::ControllerLink`]) in any pacing mode: in-process (controller
//! called directly), lockstep or realtime (controller in the flight-software process, reached
//! over iceoryx2; the loop then runs in the plant process, see [`crate::process`]).
//!
//! Per control step k (t_k = k / rate): scheduled events due by t_k are applied; the plant
//! produces the sensor frame of t_k; the controller side answers it (or not: late, lost); the
//! command applied over [t_k, t_k+1] is the answer, else the previous command held, else — once
//! `failsafe_after_periods` control periods passed without an answer — the plant's failsafe
//! command; truth, command, telemetry and sensor rows are recorded; termination conditions are
//! checked; the plant integrates to t_{k+1}. Steps k = 0 … N with N = end / period, so the last
//! row is at `end_time_s`. The rows of step k are written during step k + 1's exchange
//! ([`ControllerLink::exchange_overlapped`]: in lockstep after frame k + 1 is published, while
//! the flight software computes its answer), those of the last step after the loop: the files
//! are the same, row for row, as when each row is written at once.
//!
//! Altitudes: the controller's commanded altitude is the cg's (controller docs), while the
//! scenario's `mission.altitude_m` is on the same datum as `initial.position_i_m` (the root).
//! The runner commands h_c(cg) = z_cg(0) + (mission.altitude_m − z_root(0)), i.e. a climb of
//! `mission.altitude_m − z_root(0)` from the initial trim; altitude errors are h_cg − h_c.

use crate::faults::Faults;
use crate::link::{Answer, ControllerLink, InprocessLink, PlantLinkReport, TruthSample};
use crate::plant::{Plant, Truth};
use crate::recorder::{Recorder, TruthExtra};
use crate::scenario::{Mode, PathType, Scenario, Structure};
use crate::standin::{SensorNoise, StandinPlant};
use fcs_core::Real;
use fcs_core::controller::ConfigError;
use fcs_core::vehicle::{self, FlightController};
use hal::VehicleParams;
use hal::messages::command_flags;
use hal::{MissionUpload, Telemetry};
use serde::{Deserialize, Serialize};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Precision of the flight controller (the plant is always f64).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// f32, as on the flight computer (`vehicle::step_seed_f32`).
    #[default]
    F32,
    /// f64.
    F64,
}

pub use crate::scenario::PlantKind;

/// `summary.json` `plant` and `plant_note` of the plant `kind` builds for `structure`: the names
/// the plants report themselves ([`Plant::name`], [`Plant::note`]), known before any plant is
/// built, so a summary written for a run whose plant never reported (its process died) still
/// names the plant that was configured.
pub fn plant_identity(kind: PlantKind, structure: Structure) -> (&'static str, &'static str) {
    match (kind, structure) {
        (PlantKind::Standin, _) => (crate::standin::PLANT_NAME, crate::plant::STANDIN_NOTE),
        (PlantKind::Aeroelastic, Structure::Flexible) => (
            crate::aeroelastic::FLEXIBLE_NAME,
            crate::aeroelastic::FLEXIBLE_NOTE,
        ),
        (PlantKind::Aeroelastic, Structure::Deformed) => (
            crate::aeroelastic::DEFORMED_NAME,
            crate::aeroelastic::DEFORMED_NOTE,
        ),
    }
}

/// How to run a scenario (also handed to the child processes in `run.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunOptions {
    /// Output directory (created).
    pub out_dir: PathBuf,
    /// Pacing.
    pub mode: Mode,
    /// Override of the scenario's `end_time_s` (s).
    pub end_time_s: Option<f64>,
    /// RK4 sub-steps per control interval.
    pub substeps: usize,
    /// Controller precision.
    pub precision: Precision,
    /// Show a progress bar (only drawn when stdout is a terminal).
    pub progress: bool,
    /// Write the SVG plots.
    pub plots: bool,
    /// Which plant flies.
    pub plant: PlantKind,
    /// Test-only fault injection (process modes; docs/sil.md "Faults").
    pub faults: Faults,
    /// Wall-clock bound (s) on waiting for one answer in lockstep: breaks deadlocks only (a
    /// paused process must not trip it).
    pub deadlock_guard_s: f64,
    /// Control periods without an answer after which the plant applies its failsafe command
    /// (simulated time; the previous command is held until then).
    pub failsafe_after_periods: u32,
    /// Simulated time (s) the plant flies on after the flight software was lost (held command,
    /// then failsafe) before the run stops with `process_failed`.
    pub post_failure_s: f64,
    /// The `sil-runner` binary to re-execute as plant and flight software (default: the
    /// current executable; tests set `CARGO_BIN_EXE_sil-runner`).
    pub exe: Option<PathBuf>,
    /// PIL: the emulated board.
    pub board: crate::pil::Board,
    /// PIL: the firmware image (default: built from `hal/boards/mps2` for `board`).
    pub firmware: Option<PathBuf>,
}

impl RunOptions {
    /// Library defaults: in-process, the default plant ([`crate::scenario::DEFAULT_PLANT`]),
    /// 4 sub-steps, f32 controller, progress bar and plots on, no faults, 30-s deadlock guard,
    /// failsafe after 10 periods, 5 s flown after a lost controller. The command line starts
    /// from [`RunOptions::for_scenario`] instead.
    pub fn new(out_dir: impl Into<PathBuf>) -> Self {
        Self {
            out_dir: out_dir.into(),
            mode: Mode::Inprocess,
            end_time_s: None,
            substeps: 4,
            precision: Precision::F32,
            progress: true,
            plots: true,
            plant: crate::scenario::DEFAULT_PLANT,
            faults: Faults::default(),
            deadlock_guard_s: 30.0,
            failsafe_after_periods: 10,
            post_failure_s: 5.0,
            exe: None,
            board: crate::pil::Board::default(),
            firmware: None,
        }
    }

    /// [`RunOptions::new`] with the scenario's own `mode` and `plant` (what `sil-runner run`
    /// flies when `--mode` / `--plant` are not given).
    pub fn for_scenario(out_dir: impl Into<PathBuf>, scenario: &Scenario) -> Self {
        let mut o = Self::new(out_dir);
        o.mode = scenario.mode;
        o.plant = scenario.plant;
        o
    }
}

/// Why a run could not be made (bad input or environment; a diverging plant is an outcome).
#[derive(Debug)]
pub enum RunError {
    /// The scenario asks for something this runner cannot fly (with the key path).
    Unsupported {
        /// Key path in the scenario.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// Building the controller or the plant failed.
    Setup(String),
    /// Writing the outputs failed.
    Io(std::io::Error),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Unsupported { key, message } => write!(f, "{key}: {message}"),
            Self::Setup(m) => write!(f, "setup: {m}"),
            Self::Io(e) => write!(f, "output: {e}"),
        }
    }
}

impl std::error::Error for RunError {}

impl From<std::io::Error> for RunError {
    fn from(e: std::io::Error) -> Self {
        Self::Io(e)
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Reached `end_time_s`.
    Completed,
    /// Stopped by `stop_when_centre_thrust_zero` (an expected outcome of the 3048-m case).
    Saturated,
    /// Non-finite state or an error limit exceeded.
    Diverged,
    /// The flight software or the plant process failed (died, stopped answering); `reason`
    /// names the process and its exit status or signal.
    ProcessFailed,
    /// Stopped by SIGINT / SIGTERM (Ctrl-C) of the runner.
    Interrupted,
}

/// p50 / p99 / max of a duration (µs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Percentiles {
    /// Median (µs).
    pub p50: f64,
    /// 99th percentile (µs).
    pub p99: f64,
    /// Maximum (µs).
    pub max: f64,
}

/// Max |ΔR| after a time (circles).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AfterValue {
    /// Start of the window (s).
    pub after_s: f64,
    /// max |ΔR| over t ≥ after_s (m).
    pub value_m: f64,
}

/// How the flight software was lost and what the plant did about it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailsafeReport {
    /// Simulated time of the first frame the lost flight software did not answer (s).
    pub lost_at_s: Option<f64>,
    /// Cause as the plant saw it.
    pub cause: String,
    /// Simulated time the failsafe command was first applied (s), if it was.
    pub applied_at_s: Option<f64>,
    /// The failsafe command's thrusts (N) and flaps (rad), for the record.
    pub command: FailsafeCommand,
}

/// A failsafe command in plain numbers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailsafeCommand {
    /// Engine thrusts 0 … 4 (N).
    pub thrust_n: [f32; 5],
    /// Left flap (rad).
    pub flap_left_rad: f32,
    /// Right flap (rad).
    pub flap_right_rad: f32,
}

/// Exit of one child process (process modes).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProcessExit {
    /// Process id.
    pub pid: u32,
    /// Exit code, if it exited.
    pub exit_code: Option<i32>,
    /// Terminating signal, if it was killed.
    pub signal: Option<i32>,
    /// Human-readable status ("exited 0", "killed by signal 9 (SIGKILL)", "killed by the runner").
    pub status: String,
    /// Its stderr log in the output directory.
    pub log: String,
}

/// The processes of a lockstep / realtime run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProcessesReport {
    /// iceoryx2 run id (namespace prefix `flexwing_<run_id>_`).
    pub run_id: String,
    /// The plant process.
    pub plant: ProcessExit,
    /// The flight-software process.
    pub fcs: ProcessExit,
    /// CPU pinning of plant and flight software (realtime; lockstep: the placements and moves
    /// of `process::LockstepPinning`), or why there is none.
    pub pinning: String,
    /// Dead nodes cleaned up after the children exited.
    pub dead_nodes_cleaned: usize,
    /// Result of retiring the namespace ("retired" or the error).
    pub namespace: String,
    /// Wall time from spawning the children to their exit and the clean-up (s): the loop time
    /// (`wall_time_s`) plus start-up (spawn, trim, transport set-up) and shut-down.
    pub runner_wall_time_s: f64,
}

/// The flight-software process's view of the transport (`fcs_stats.json`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FcsReport {
    /// Sensor frames received (by `seq`).
    pub sensor_frames: crate::link::MonitorReport,
    /// Frames stepped.
    pub steps: u64,
    /// Frames skipped because their seq was not newer than the last stepped one.
    pub skipped_frames: u64,
    /// Missions accepted.
    pub missions: u64,
    /// Mission uploads refused by the controller.
    pub missions_refused: u64,
    /// Commands deliberately not sent / sent twice by fault injection.
    pub injected_dropped_commands: u64,
    /// Commands sent twice by fault injection.
    pub injected_duplicated_commands: u64,
    /// CPU pinning result.
    pub pinning: String,
}

/// Sequence monitors and transport counters of all three processes.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TransportReport {
    /// Plant side (commands, telemetry).
    pub plant: Option<PlantLinkReport>,
    /// Flight-software side (sensor frames); `None` when it could not report (killed).
    pub fcs: Option<FcsReport>,
    /// Runner side: telemetry received.
    pub runner_telemetry: Option<crate::link::MonitorReport>,
    /// Faults injected (test-only).
    pub faults_injected: Faults,
}

/// `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Scenario name (file stem).
    pub scenario: String,
    /// Scenario title.
    pub title: String,
    /// Plant flown.
    pub plant: String,
    /// A reminder of what the plant is.
    pub plant_note: String,
    /// Structure the scenario asked for (the stand-in flies the undeformed rigid wing for both).
    pub structure_requested: String,
    /// Pacing mode.
    pub mode: String,
    /// Controller precision.
    pub controller_precision: String,
    /// How the run ended.
    pub outcome: Outcome,
    /// Why (human-readable; includes time and cause for diverged/saturated).
    pub reason: String,
    /// Simulated time reached (s).
    pub sim_time_s: f64,
    /// Wall-clock time of the plant's stepping loop (s), in every mode (start-up and shut-down
    /// of the process modes are in `processes.runner_wall_time_s`); the runner's own time when
    /// the plant wrote no summary.
    pub wall_time_s: f64,
    /// sim_time_s / wall_time_s.
    pub real_time_factor: f64,
    /// Commanded cg altitude (m); `None` (null) when no step was recorded.
    pub altitude_cmd_m: Option<f64>,
    /// h − h_c at the last recorded step (m); `None` (null) when none was recorded.
    pub final_altitude_error_m: Option<f64>,
    /// max |h − h_c| over the recorded steps (m); `None` (null) when none was recorded.
    pub max_abs_altitude_error_m: Option<f64>,
    /// ΔR at the end (circles, m).
    pub final_delta_r_m: Option<f64>,
    /// max |ΔR| over the second half of the run (circles).
    pub max_abs_delta_r_after_s: Option<AfterValue>,
    /// First time YAW_SATURATED was set (s).
    pub yaw_saturation_time_s: Option<f64>,
    /// The vehicle file flown.
    #[serde(default)]
    pub vehicle: String,
    /// CRC of the vehicle parameter set the flight software reported flying in its last
    /// telemetry (`hal::VehicleParams::crc32`); `None` without telemetry.
    #[serde(default)]
    pub vehicle_params_crc32: Option<u32>,
    /// Controller step time (µs), measured around `step()`; `None` (null) when the flight
    /// software's figures are lost (never zeros standing for a measurement).
    pub controller_step_us: Option<Percentiles>,
    /// Steps whose answer missed its deadline: controller time over the control period, or
    /// (realtime) no answer within the answer budget.
    pub deadline_misses: u64,
    /// IPC round trip (µs): frame published → command received, minus the controller's own
    /// step time and the plant's own work overlapped with the wait (lockstep row writing,
    /// `ControllerLink::exchange_overlapped`); none in-process.
    pub ipc_round_trip_us: Option<Percentiles>,
    /// Frames without an answer (late, dropped, or after the controller was lost).
    pub unanswered_frames: u64,
    /// Set when the flight software was lost.
    pub failsafe: Option<FailsafeReport>,
    /// Process exits (process modes).
    pub processes: Option<ProcessesReport>,
    /// Sequence monitors (process modes).
    pub transport: Option<TransportReport>,
    /// Control steps recorded.
    pub steps: u64,
    /// Control rate (Hz).
    pub control_rate_hz: f64,
    /// RK4 sub-steps per control interval.
    pub substeps: usize,
    /// PIL: what was measured on the emulated flight processor (`None` in the other modes).
    #[serde(default)]
    pub target: Option<crate::pil::TargetReport>,
}

/// Run `scenario` (named `name`, for the summary) with `options`; writes the outputs into
/// `options.out_dir` and returns the summary (also written as `summary.json`).
pub fn run_scenario(
    scenario: &Scenario,
    name: &str,
    options: &RunOptions,
) -> Result<Summary, RunError> {
    match options.mode {
        Mode::Inprocess => match options.precision {
            Precision::F32 => run_inprocess::<f32>(scenario, name, options),
            Precision::F64 => run_inprocess::<f64>(scenario, name, options),
        },
        Mode::Lockstep | Mode::Realtime => crate::process::run_processes(scenario, name, options),
        Mode::Pil => crate::pil::run(scenario, name, options),
    }
}

fn run_inprocess<T: Real>(
    scenario: &Scenario,
    name: &str,
    options: &RunOptions,
) -> Result<Summary, RunError> {
    let mut prep = prepare(scenario, options)?;
    let ctl = init_controller::<T>(&prep.vehicle.params, scenario, &prep.mission)?;
    let mut link = InprocessLink::new(ctl);
    fly(scenario, name, options, &mut prep, &mut link)
}

/// The flight controller as the flight software initialises it for the vehicle `params` and
/// `mission`.
pub fn init_controller<T: Real>(
    params: &VehicleParams,
    scenario: &Scenario,
    mission: &MissionUpload,
) -> Result<FlightController<T>, RunError> {
    let mut cfg = vehicle::flight_config::<T>(params, T::cast_f32(mission.payload_mass_kg))
        .map_err(refusal)?;
    if let Some(tau_s) = scenario.controller.mass_estimation_time_constant_s {
        cfg.mass_estimator.time_constant_s = T::cast_f64(tau_s);
    }
    FlightController::<T>::init(cfg, mission).map_err(refusal)
}

/// A refusal of the flight software, named by the scenario key it comes from.
fn refusal(e: ConfigError) -> RunError {
    let key = match e {
        ConfigError::Mission | ConfigError::Guidance => "mission",
        ConfigError::Path(_) => "mission.path",
        ConfigError::Trim => "mission.speed_m_s",
        ConfigError::MassEstimator | ConfigError::RateFilter => "controller",
        _ => "vehicle",
    };
    RunError::Unsupported {
        key: key.into(),
        message: format!(
            "the flight software refuses it: {} (code {}, {e:?})",
            ConfigError::describe_code(e.code()),
            e.code()
        ),
    }
}

/// `sil-runner check`: everything `run` does before the first step — the scenario, the vehicle
/// and its parameter set, the plant's trim, the mission and the controller's initialisation —
/// without flying or writing anything.
pub fn check_setup(scenario: &Scenario) -> Result<(), RunError> {
    let options = RunOptions::for_scenario(std::env::temp_dir(), scenario);
    let prep = prepare(scenario, &options)?;
    init_controller::<f32>(&prep.vehicle.params, scenario, &prep.mission).map(|_| ())
}

/// Name of a controller precision in summaries.
pub fn precision_name(p: Precision) -> &'static str {
    match p {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    }
}

fn structure_name(s: Structure) -> &'static str {
    match s {
        Structure::Flexible => "flexible",
        Structure::Deformed => "deformed",
    }
}

fn percentiles(v: &mut [f64]) -> Percentiles {
    if v.is_empty() {
        return Percentiles {
            p50: 0.0,
            p99: 0.0,
            max: 0.0,
        };
    }
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    Percentiles {
        p50: at(0.5),
        p99: at(0.99),
        max: v[v.len() - 1],
    }
}

/// Circle centre and radius of the scenario's path, if it is a circle.
fn circle_of(s: &Scenario) -> Option<([f64; 2], f64)> {
    let p = &s.mission.path;
    match p.kind {
        PathType::Circle => Some((p.centre_i_m?, p.radius_m?)),
        _ => None,
    }
}

/// A scenario made ready to fly: the plant at its initial state, the mission to upload, and the
/// step schedule. Built identically by the runner (for the mission) and the plant process.
pub struct Prepared {
    /// The vehicle: its file and the flight software's parameter set.
    pub vehicle: crate::onboard::Vehicle,
    /// The plant at t = 0.
    pub plant: Box<dyn Plant>,
    /// The mission uploaded before the first frame (mission id 1, h_c of the cg).
    pub mission: MissionUpload,
    /// Commanded cg altitude (m).
    pub altitude_cmd_m: f64,
    /// cg altitude at t = 0 (m).
    pub z_cg0_m: f64,
    /// Control period (ns).
    pub period_ns: u64,
    /// Last step index N (steps 0 … N are flown).
    pub steps: u64,
    /// End time (s).
    pub end_time_s: f64,
}

/// Check what the plant and controller can fly, build the plant and the initial mission.
pub fn prepare(scenario: &Scenario, options: &RunOptions) -> Result<Prepared, RunError> {
    let vehicle = crate::onboard::load_vehicle(scenario)?;
    let end_time_s = options.end_time_s.unwrap_or(scenario.end_time_s);
    if !(end_time_s.is_finite()
        && end_time_s > 0.0
        && end_time_s <= crate::scenario::MAX_END_TIME_S)
    {
        return Err(RunError::Unsupported {
            key: "end_time_s".into(),
            message: format!(
                "{end_time_s} is not a duration in (0, {}] s",
                crate::scenario::MAX_END_TIME_S
            ),
        });
    }
    let period_ns = (1e9 / scenario.control_rate_hz).round() as u64;
    let period_s = period_ns as f64 * 1e-9;
    let steps = (end_time_s / period_s).round() as u64;

    let s = &scenario.sensors;
    let noise = SensorNoise {
        seed: s.seed,
        curvature_per_m: s.curvature_noise_per_m,
        gyro_rad_s: s.gyro_noise_rad_s,
        accel_m_s2: s.accel_noise_m_s2,
        gnss_position_m: s.gnss_position_noise_m,
        gnss_velocity_m_s: s.gnss_velocity_noise_m_s,
    };
    let plant: Box<dyn Plant> = match options.plant {
        PlantKind::Standin => Box::new(
            StandinPlant::trimmed(
                &vehicle.params,
                scenario.payload_kg,
                scenario.initial.speed_m_s,
                scenario.initial.position_i_m,
                scenario.initial_heading_rad(),
                period_ns,
                options.substeps,
                noise,
            )
            .map_err(|e| RunError::Setup(e.to_string()))?
            .0,
        ),
        PlantKind::Aeroelastic => {
            let (veh, m, v, r, chi) = (
                &vehicle,
                scenario.payload_kg,
                scenario.initial.speed_m_s,
                scenario.initial.position_i_m,
                scenario.initial_heading_rad(),
            );
            let (n, sub, noise) = (period_ns, options.substeps, &scenario.sensors);
            let err =
                |e: crate::plant::PlantFault| RunError::Setup(format!("aeroelastic plant: {e}"));
            match scenario.structure {
                Structure::Flexible => Box::new(
                    crate::aeroelastic::FlexiblePlant::trimmed(veh, m, v, r, chi, n, sub, noise)
                        .map_err(err)?,
                ),
                Structure::Deformed => Box::new(
                    crate::aeroelastic::DeformedPlant::trimmed(veh, m, v, r, chi, n, sub, noise)
                        .map_err(err)?,
                ),
            }
        }
    };

    // Commanded cg altitude (module docs).
    let z_cg0_m = plant.truth().cg_position_i_m[2];
    let altitude_cmd_m = z_cg0_m + (scenario.mission.altitude_m - scenario.initial.position_i_m[2]);
    let mut mission = scenario.mission_upload(1);
    mission.altitude_cmd_m = altitude_cmd_m as f32;
    // The GNSS origin stays at the inertial origin: the controller removes it from positions
    // and altitudes but not from the mission path, so any other origin shifts the path.
    Ok(Prepared {
        vehicle,
        plant,
        mission,
        altitude_cmd_m,
        z_cg0_m,
        period_ns,
        steps,
        end_time_s,
    })
}

/// Progress bar over the control steps, drawn only when asked and stdout is a terminal.
pub fn progress_bar(show: bool, steps: u64) -> indicatif::ProgressBar {
    if show && std::io::stdout().is_terminal() {
        let pb = indicatif::ProgressBar::new(steps);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} steps  {elapsed_precise} (eta {eta})",
        ) {
            pb.set_style(style);
        }
        pb
    } else {
        indicatif::ProgressBar::hidden()
    }
}

/// Write `summary.json` into `dir`.
pub fn write_summary(dir: &Path, summary: &Summary) -> std::io::Result<()> {
    let json = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)?;
    std::fs::write(dir.join("summary.json"), json + "\n")
}

/// One control step's CSV rows, recorded but not yet written.
struct PendingRow {
    truth: Truth,
    extra: TruthExtra,
    frame: hal::SensorFrame,
    command: hal::ActuatorCommand,
    telemetry: Telemetry,
}

/// Write the pending rows, if any (the first error is kept in `error`).
fn write_pending(
    rec: &mut Recorder,
    pending: &mut Option<PendingRow>,
    error: &mut Option<std::io::Error>,
) {
    if let Some(p) = pending.take()
        && let Err(e) = rec.row(&p.truth, &p.extra, &p.frame, &p.command, &p.telemetry)
    {
        error.get_or_insert(e);
    }
}

/// THE loop body of every mode (module docs): flies `prep` against `link`, writes the CSVs,
/// `summary.json` and (if asked) the plots into `options.out_dir`, and returns the summary.
/// In process modes this runs in the plant process; the runner completes the summary.
pub fn fly(
    scenario: &Scenario,
    name: &str,
    options: &RunOptions,
    prep: &mut Prepared,
    link: &mut dyn ControllerLink,
) -> Result<Summary, RunError> {
    let plant = prep.plant.as_mut();
    let (altitude_cmd_m, steps, end_time_s) = (prep.altitude_cmd_m, prep.steps, prep.end_time_s);
    let period_s = prep.period_ns as f64 * 1e-9;
    std::fs::create_dir_all(&options.out_dir)?;
    let mut rec = Recorder::create(&options.out_dir, prep.vehicle.params.stations().len())?;
    let circle = circle_of(scenario);
    let delta_r = |t: &Truth| {
        circle.map(|(c, r)| {
            let [x, y, _] = t.cg_position_i_m;
            (x - c[0]).hypot(y - c[1]) - r
        })
    };
    // In the plant process the runner draws the progress bar.
    let pb = progress_bar(options.progress && link.report().is_none(), steps);

    let mut events: Vec<_> = scenario.events.iter().collect();
    events.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    let mut next_event = 0usize;
    let mut mission = prep.mission;

    // Grown as the run goes (bounded by the end-time limit), not reserved by step count.
    let mut step_us: Vec<f64> = Vec::new();
    let mut ipc_us: Vec<f64> = Vec::new();
    let mut deadline_misses = 0u64;
    let mut yaw_sat: Option<f64> = None;
    let mut max_abs_alt = 0.0f64;
    let mut last_alt_err = 0.0f64;
    let mut last_dr: Option<f64> = None;
    let mut dr_series: Vec<(f64, f64)> = Vec::new();
    let mut outcome = Outcome::Completed;
    let mut reason = format!("reached end_time_s = {end_time_s} s");
    let mut sim_time_s = 0.0;
    let mut recorded = 0u64;
    let mut plot_data =
        crate::plots::PlotData::new(scenario, plant.name(), altitude_cmd_m, prep.z_cg0_m);
    // Command held before the first answer: the plant's failsafe (the trim).
    let mut held = plant.failsafe_command();
    let mut telemetry = Telemetry::default();
    let mut unanswered_run = 0u32;
    let mut unanswered = 0u64;
    let mut controller_alive = true;
    let mut failsafe: Option<FailsafeReport> = None;
    let mut failed_since: Option<f64> = None;
    // The recorded step whose CSV rows are not written yet, and a failed write.
    let mut pending: Option<PendingRow> = None;
    let mut write_error: Option<std::io::Error> = None;
    let wall = Instant::now();

    for k in 0..=steps {
        let t_s = plant.time_s();
        while next_event < events.len() && events[next_event].time_s <= t_s + 1e-9 {
            let e = events[next_event];
            next_event += 1;
            if let Some(m) = e.payload_kg {
                if let Err(err) = plant.set_payload(m) {
                    outcome = Outcome::Diverged;
                    reason = format!("payload step to {m} kg at t = {t_s} s failed: {err}");
                    break;
                }
                if e.notify_controller {
                    mission.payload_mass_kg = m as f32;
                    mission.mission_id = mission.mission_id.wrapping_add(1);
                    if let Err(err) = link.upload_mission(&mission) {
                        reason = format!("payload re-upload at t = {t_s} s refused: {err}");
                    }
                }
            }
        }
        if outcome == Outcome::Diverged {
            break;
        }
        let frame = plant.sensor_frame();
        // The previous step's rows are written while the controller side computes this
        // frame's answer (lockstep: after the frame is published; module docs).
        let mut flush = || write_pending(&mut rec, &mut pending, &mut write_error);
        let answer = if controller_alive {
            link.exchange_overlapped(&frame, &mut flush)
        } else {
            flush();
            link.idle_tick();
            Answer::Late
        };
        if let Some(e) = write_error.take() {
            return Err(e.into());
        }
        match answer {
            Answer::Command {
                command,
                telemetry: tel,
                transport_ns,
            } => {
                if tel.answers_seq == frame.seq {
                    let us = f64::from(tel.step_duration_ns) * 1e-3;
                    step_us.push(us);
                    if us > period_s * 1e6 {
                        deadline_misses += 1;
                    }
                }
                if let Some(ns) = transport_ns {
                    ipc_us.push(ns as f64 * 1e-3);
                }
                telemetry = tel;
                unanswered_run = 0;
                // A latched failsafe stays (docs/sil.md).
                if failsafe.as_ref().is_none_or(|f| f.applied_at_s.is_none()) {
                    held = command;
                }
            }
            Answer::Late => {
                unanswered += 1;
                unanswered_run += 1;
                if controller_alive {
                    deadline_misses += 1;
                }
            }
            Answer::Lost(cause) => {
                unanswered += 1;
                unanswered_run += 1;
                controller_alive = false;
                failed_since = Some(t_s);
                failsafe = Some(FailsafeReport {
                    lost_at_s: Some(t_s),
                    cause: cause.to_string(),
                    applied_at_s: None,
                    command: FailsafeCommand::default_of(&plant.failsafe_command()),
                });
            }
        }
        if unanswered_run > options.failsafe_after_periods
            && failsafe.as_ref().is_none_or(|f| f.applied_at_s.is_none())
        {
            // Too long without an answer (simulated time): latch the failsafe command.
            held = plant.failsafe_command();
            let f = failsafe.get_or_insert_with(|| FailsafeReport {
                lost_at_s: None,
                cause: format!(
                    "no answer for {} consecutive control periods",
                    options.failsafe_after_periods + 1
                ),
                applied_at_s: None,
                command: FailsafeCommand::default_of(&held),
            });
            f.applied_at_s = Some(t_s);
            failed_since.get_or_insert(t_s);
        }
        let truth = plant.truth();
        let alt_err = truth.cg_position_i_m[2] - altitude_cmd_m;
        let dr = delta_r(&truth);
        pending = Some(PendingRow {
            truth,
            extra: TruthExtra {
                altitude_cmd_m,
                altitude_error_m: alt_err,
                delta_r_m: dr,
            },
            frame,
            command: held,
            telemetry,
        });
        link.publish_truth(&TruthSample {
            seq: frame.seq,
            flags: 0,
            time_s: t_s,
            cg_position_i_m: truth.cg_position_i_m,
            euler_mi_rad: truth.euler_mi_rad,
            airspeed_m_s: truth.airspeed_m_s,
            altitude_error_m: alt_err,
            delta_r_m: dr.unwrap_or(f64::NAN),
        });
        recorded += 1;
        sim_time_s = t_s;
        plot_data.push(&truth, &held, dr);
        max_abs_alt = max_abs_alt.max(alt_err.abs());
        last_alt_err = alt_err;
        if let Some(d) = dr {
            last_dr = Some(d);
            dr_series.push((t_s, d));
        }
        if yaw_sat.is_none() && held.flags & command_flags::YAW_SATURATED != 0 {
            yaw_sat = Some(t_s);
        }
        if k % 64 == 0 {
            pb.set_position(k);
        }

        // Termination conditions, checked on the recorded step.
        if let Some(field) = truth.first_non_finite() {
            outcome = Outcome::Diverged;
            reason = format!("the plant's state became non-finite ({field}) at t = {t_s} s");
            break;
        }
        let term = &scenario.termination;
        if let Some(t_fail) = failed_since
            && t_s - t_fail >= options.post_failure_s - 1e-9
        {
            let f = failsafe.as_ref().map_or(String::new(), |f| f.cause.clone());
            outcome = Outcome::ProcessFailed;
            reason = format!(
                "{f} (at t = {t_fail} s); the plant held the last command for {} control \
                 periods, then applied the failsafe (trim) command{}, and stopped at t = {t_s} s",
                options.failsafe_after_periods,
                failsafe
                    .as_ref()
                    .and_then(|f| f.applied_at_s)
                    .map_or(String::new(), |a| format!(" at t = {a} s"))
            );
            break;
        }
        if term.stop_when_centre_thrust_zero && held.thrust_n[2] <= 0.0 {
            outcome = Outcome::Saturated;
            reason = format!(
                "centre engine commanded thrust reached zero at t = {t_s} s (yaw control \
                 saturated{})",
                yaw_sat.map_or(String::new(), |y| format!(" since t = {y} s"))
            );
            break;
        }
        if let (Some(lim), Some(d)) = (term.max_abs_delta_r_m, dr)
            && d.abs() > lim
        {
            outcome = Outcome::Diverged;
            reason = format!("|delta R| = {} m exceeded {lim} m at t = {t_s} s", d.abs());
            break;
        }
        if let Some(lim) = term.max_abs_altitude_error_m
            && alt_err.abs() > lim
        {
            outcome = Outcome::Diverged;
            reason = format!(
                "|h - h_c| = {} m exceeded {lim} m at t = {t_s} s",
                alt_err.abs()
            );
            break;
        }
        if k == steps {
            break;
        }
        if let Err(e) = plant.advance(&held) {
            outcome = Outcome::Diverged;
            reason = format!(
                "{e} while integrating from t = {t_s} s to t = {} s; last good step t = {t_s} s",
                t_s + period_s
            );
            break;
        }
    }
    write_pending(&mut rec, &mut pending, &mut write_error);
    if let Some(e) = write_error.take() {
        return Err(e.into());
    }
    pb.finish_and_clear();
    let wall_time_s = wall.elapsed().as_secs_f64();

    let max_abs_delta_r_after_s = circle.map(|_| {
        let after_s = 0.5 * sim_time_s;
        let value_m = dr_series
            .iter()
            .filter(|(t, _)| *t >= after_s)
            .fold(0.0f64, |m, (_, d)| m.max(d.abs()));
        AfterValue { after_s, value_m }
    });
    let report = link.report();
    let summary = Summary {
        scenario: name.to_string(),
        title: scenario.title.clone(),
        plant: plant.name().into(),
        plant_note: plant.note().into(),
        structure_requested: structure_name(scenario.structure).into(),
        mode: link.mode_name().into(),
        controller_precision: precision_name(options.precision).into(),
        outcome,
        reason,
        sim_time_s,
        wall_time_s,
        real_time_factor: if wall_time_s > 0.0 {
            sim_time_s / wall_time_s
        } else {
            f64::INFINITY
        },
        altitude_cmd_m: Some(altitude_cmd_m),
        final_altitude_error_m: (recorded > 0).then_some(last_alt_err),
        max_abs_altitude_error_m: (recorded > 0).then_some(max_abs_alt),
        final_delta_r_m: last_dr,
        max_abs_delta_r_after_s,
        yaw_saturation_time_s: yaw_sat,
        vehicle: scenario.vehicle.clone(),
        vehicle_params_crc32: (telemetry.params_crc32 != 0).then_some(telemetry.params_crc32),
        controller_step_us: (!step_us.is_empty()).then(|| percentiles(&mut step_us)),
        deadline_misses,
        ipc_round_trip_us: report.map(|_| percentiles(&mut ipc_us)),
        unanswered_frames: unanswered,
        failsafe,
        processes: None,
        transport: report.map(|r| TransportReport {
            plant: Some(r),
            faults_injected: options.faults,
            ..TransportReport::default()
        }),
        steps: recorded,
        control_rate_hz: scenario.control_rate_hz,
        substeps: options.substeps,
        target: link.target().transpose()?,
    };
    write_summary(&options.out_dir, &summary)?;
    if options.plots {
        plot_data.write_all(&options.out_dir)?;
    }
    Ok(summary)
}

impl FailsafeCommand {
    /// The numbers of `c`.
    pub fn default_of(c: &hal::ActuatorCommand) -> Self {
        Self {
            thrust_n: c.thrust_n,
            flap_left_rad: c.flap_left_rad,
            flap_right_rad: c.flap_right_rad,
        }
    }
}
