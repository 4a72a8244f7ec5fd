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
//! ([`crate::link::ControllerLink::exchange_overlapped`]: in lockstep after frame k + 1 is
//! published, while the flight software computes its answer), those of the last step after the
//! loop: the files are the same, row for row, as when each row is written at once.
//!
//! Altitudes: the controller's commanded altitude is the cg's (controller docs), while the
//! scenario's `mission.altitude_m` is on the same datum as `initial.position_i_m` (the root).
//! The runner commands h_c(cg) = z_cg(0) + (mission.altitude_m − z_root(0)), i.e. a climb of
//! `mission.altitude_m − z_root(0)` from the initial trim; altitude errors are h_cg − h_c.

use crate::faults::Faults;
pub use crate::fly::fly;
use crate::link::InprocessLink;
use crate::plant::Plant;
use crate::scenario::{Mode, PathType, Scenario, Structure};
use crate::standin::{SensorNoise, StandinPlant};
pub use crate::summary::{
    AfterValue, FailsafeCommand, FailsafeReport, FcsReport, Outcome, Percentiles, ProcessExit,
    ProcessesReport, Summary, TransportReport, write_summary,
};
use fcs_core::Real;
use fcs_core::controller::ConfigError;
use fcs_core::vehicle::{self, FlightController};
use hal::MissionUpload;
use hal::VehicleParams;
use serde::{Deserialize, Serialize};
use std::io::IsTerminal;
use std::path::PathBuf;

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

pub(crate) fn structure_name(s: Structure) -> &'static str {
    match s {
        Structure::Flexible => "flexible",
        Structure::Deformed => "deformed",
    }
}

/// Circle centre and radius of the scenario's path, if it is a circle.
pub(crate) fn circle_of(s: &Scenario) -> Option<([f64; 2], f64)> {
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
