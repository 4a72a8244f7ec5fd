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
use crate::link::{Answer, ControllerLink, InprocessLink, TruthSample};
use crate::numfmt::{approx, exact, time_s};
use crate::output::OutputError;
use crate::plant::{Plant, Truth};
use crate::recorder::{Recorder, TruthExtra};
use crate::scenario::{Mode, PathType, Scenario, Structure};
use crate::standin::{SensorNoise, StandinPlant};
use crate::summary::percentiles;
pub use crate::summary::{
    AfterValue, FailsafeCommand, FailsafeReport, FcsReport, Outcome, Percentiles, ProcessExit,
    ProcessesReport, Summary, TransportReport, write_summary,
};
use fcs_core::Real;
use fcs_core::controller::ConfigError;
use fcs_core::vehicle::{self, FlightController};
use hal::VehicleParams;
use hal::messages::command_flags;
use hal::{MissionUpload, Telemetry};
use serde::{Deserialize, Serialize};
use std::io::IsTerminal;
use std::path::PathBuf;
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
            substeps: crate::limits::DEFAULT_SUBSTEPS,
            precision: Precision::F32,
            progress: true,
            plots: true,
            plant: crate::scenario::DEFAULT_PLANT,
            faults: Faults::default(),
            deadlock_guard_s: crate::limits::DEFAULT_DEADLOCK_GUARD_S,
            failsafe_after_periods: crate::limits::DEFAULT_FAILSAFE_AFTER_PERIODS,
            post_failure_s: crate::limits::DEFAULT_POST_FAILURE_S,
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
    /// The output directory could not be created, locked or written (names the file).
    Output(crate::output::OutputError),
    /// A stop request (SIGINT, SIGTERM, the runner's death) ended a child process's set-up.
    Interrupted(String),
}

impl RunError {
    /// The exit status of `sil-runner run` for this error (`crate::summary::EXIT_*`).
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Unsupported { .. } | Self::Setup(_) => crate::summary::EXIT_BAD_INPUT,
            Self::Output(_) => crate::summary::EXIT_IO_ERROR,
            Self::Interrupted(_) => crate::summary::EXIT_INTERRUPTED,
        }
    }
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Unsupported { key, message } => write!(f, "{key}: {message}"),
            Self::Setup(m) => write!(f, "setup: {m}"),
            Self::Output(e) => write!(f, "output {e}"),
            Self::Interrupted(m) => write!(f, "interrupted: {m}"),
        }
    }
}

impl std::error::Error for RunError {}

impl From<crate::output::OutputError> for RunError {
    fn from(e: crate::output::OutputError) -> Self {
        Self::Output(e)
    }
}

/// Claim the output directory ([`crate::output::OutputDir::claim`]: lock, clear the previous
/// run's files) and write `summary.json` with outcome `running`; the lock is held while the
/// returned guard lives.
pub fn claim_output(
    scenario: &Scenario,
    name: &str,
    options: &RunOptions,
) -> Result<crate::output::OutputDir, RunError> {
    let out = crate::output::OutputDir::claim(&options.out_dir)?;
    let mut s = crate::process::failed_summary(
        scenario,
        name,
        options,
        format!("running (runner pid {})", std::process::id()),
    );
    s.outcome = Outcome::Running;
    write_summary(out.path(), &s)?;
    Ok(out)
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
    let _out = claim_output(scenario, name, options)?;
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

/// `sil-runner check`: everything `run` does with `options` before the first step — the
/// options' ranges, the scenario, the vehicle and its parameter set, the plant's trim, the
/// mission and the controller's initialisation — without flying or writing anything.
pub fn check_setup(scenario: &Scenario, options: &RunOptions) -> Result<(), RunError> {
    let prep = prepare(scenario, options)?;
    match options.precision {
        Precision::F32 => {
            init_controller::<f32>(&prep.vehicle.params, scenario, &prep.mission).map(|_| ())
        }
        Precision::F64 => {
            init_controller::<f64>(&prep.vehicle.params, scenario, &prep.mission).map(|_| ())
        }
    }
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
    crate::limits::check_options(options, scenario)?;
    let end_time_s = options.end_time_s.unwrap_or(scenario.end_time_s);
    // The scenario's own end time was checked on load; a scenario built in code is checked
    // here, under its key.
    let steps =
        crate::limits::end_time_steps(end_time_s, scenario.control_rate_hz).map_err(|message| {
            RunError::Unsupported {
                key: "end_time_s".into(),
                message,
            }
        })?;
    let vehicle = crate::onboard::load_vehicle(scenario)?;
    let period_ns = (1e9 / scenario.control_rate_hz).round() as u64;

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
    error: &mut Option<OutputError>,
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
    let created = std::fs::create_dir_all(&options.out_dir)
        .map_err(|e| OutputError::new(&options.out_dir, "cannot create the output directory", &e))
        .and_then(|()| Recorder::create(&options.out_dir, prep.vehicle.params.stations().len()));
    let mut rec = match created {
        Ok(r) => r,
        Err(e) => {
            // Nothing flown: the summary says why, if it can be written at all.
            let mut s = crate::process::failed_summary(scenario, name, options, e.to_string());
            s.outcome = Outcome::IoError;
            return match write_summary(&options.out_dir, &s) {
                Ok(()) => Ok(s),
                Err(_) => Err(e.into()),
            };
        }
    };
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
    let mut reason = format!("reached end_time_s = {} s", time_s(end_time_s));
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
    let mut write_error: Option<OutputError> = None;
    // The first failed write of an output: the run stops with `io_error` naming it.
    let mut output_error: Option<OutputError> = None;
    let wall = Instant::now();

    for k in 0..=steps {
        let t_s = plant.time_s();
        if crate::interrupt::requested().is_some() || crate::interrupt::runner_died().is_some() {
            outcome = Outcome::Interrupted;
            reason = format!(
                "{} at t = {} s{}",
                crate::interrupt::reason(),
                time_s(t_s),
                if recorded > 0 {
                    format!("; last recorded step t = {} s", time_s(sim_time_s))
                } else {
                    "; no step recorded".into()
                }
            );
            break;
        }
        while next_event < events.len() && events[next_event].time_s <= t_s + 1e-9 {
            let e = events[next_event];
            next_event += 1;
            if let Some(m) = e.payload_kg {
                if let Err(err) = plant.set_payload(m) {
                    outcome = Outcome::Diverged;
                    reason = format!(
                        "payload step to {} kg at t = {} s failed: {err}",
                        exact(m),
                        time_s(t_s)
                    );
                    break;
                }
                if e.notify_controller {
                    mission.payload_mass_kg = m as f32;
                    mission.mission_id = mission.mission_id.wrapping_add(1);
                    if let Err(err) = link.upload_mission(&mission) {
                        reason =
                            format!("payload re-upload at t = {} s refused: {err}", time_s(t_s));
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
            outcome = Outcome::IoError;
            reason = format!(
                "{e} (at t = {} s); every CSV keeps its {}",
                time_s(t_s),
                rec.extent()
            );
            output_error = Some(e);
            break;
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
            reason = format!(
                "the plant's state became non-finite ({field}) at t = {} s",
                time_s(t_s)
            );
            break;
        }
        let term = &scenario.termination;
        if let Some(t_fail) = failed_since
            && t_s - t_fail >= options.post_failure_s - 1e-9
        {
            let f = failsafe.as_ref().map_or(String::new(), |f| f.cause.clone());
            outcome = Outcome::ProcessFailed;
            reason = format!(
                "{f} (at t = {} s); the plant held the last command for {} control periods, \
                 then applied the failsafe (trim) command{}, and stopped at t = {} s",
                time_s(t_fail),
                options.failsafe_after_periods,
                failsafe
                    .as_ref()
                    .and_then(|f| f.applied_at_s)
                    .map_or(String::new(), |a| format!(" at t = {} s", time_s(a))),
                time_s(t_s)
            );
            break;
        }
        if term.stop_when_centre_thrust_zero && held.thrust_n[2] <= 0.0 {
            outcome = Outcome::Saturated;
            reason = format!(
                "centre engine commanded thrust reached zero at t = {} s (yaw control \
                 saturated{})",
                time_s(t_s),
                yaw_sat.map_or(String::new(), |y| format!(" since t = {} s", time_s(y)))
            );
            break;
        }
        if let (Some(lim), Some(d)) = (term.max_abs_delta_r_m, dr)
            && d.abs() > lim
        {
            outcome = Outcome::Diverged;
            reason = format!(
                "|delta R| = {} m exceeded {} m at t = {} s",
                approx(d.abs()),
                exact(lim),
                time_s(t_s)
            );
            break;
        }
        if let Some(lim) = term.max_abs_altitude_error_m
            && alt_err.abs() > lim
        {
            outcome = Outcome::Diverged;
            reason = format!(
                "|h - h_c| = {} m exceeded {} m at t = {} s",
                approx(alt_err.abs()),
                exact(lim),
                time_s(t_s)
            );
            break;
        }
        if k == steps {
            break;
        }
        if let Err(e) = plant.advance(&held) {
            outcome = Outcome::Diverged;
            reason = format!(
                "{e} while integrating from t = {} s to t = {} s; last good step t = {} s",
                time_s(t_s),
                time_s(t_s + period_s),
                time_s(t_s)
            );
            break;
        }
    }
    write_pending(&mut rec, &mut pending, &mut write_error);
    if let Some(e) = write_error.take() {
        reason = format!(
            "{e}; every CSV keeps its {}; the flight itself ended: {reason}",
            rec.extent()
        );
        outcome = Outcome::IoError;
        output_error = Some(e);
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
    let mut summary = Summary {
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
    // The plots before the final summary: the summary is the last file a run completes.
    if options.plots
        && output_error.is_none()
        && let Err(e) = plot_data.write_all(&options.out_dir)
    {
        let e = OutputError::new(&options.out_dir, "cannot write the plots", &e);
        summary.reason = format!("{e}; the flight itself ended: {}", summary.reason);
        summary.outcome = Outcome::IoError;
        output_error = Some(e);
    }
    match write_summary(&options.out_dir, &summary) {
        Ok(()) => Ok(summary),
        // The first failure is the one to report (a full disk fails the summary too).
        Err(e) => Err(output_error.unwrap_or(e).into()),
    }
}
