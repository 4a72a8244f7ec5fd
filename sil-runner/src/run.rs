//! `sil-runner run --mode inprocess`: the flight controller and the stand-in rigid plant
//! ([`crate::standin`]) in one process, no IPC, stepped in lockstep at the control rate.
//!
//! Per control step k (t_k = k / rate): scheduled events due by t_k are applied; the plant
//! produces the sensor frame of t_k; the controller answers it (timed with a monotonic clock);
//! truth, command, telemetry and sensor rows are recorded; termination conditions are checked;
//! the plant integrates to t_{k+1} holding the command. Steps k = 0 … N with N = end / period,
//! so the last row is at `end_time_s`.
//!
//! Altitudes: the controller's commanded altitude is the cg's (controller docs), while the
//! scenario's `mission.altitude_m` is on the same datum as `initial.position_i_m` (the root).
//! The runner commands h_c(cg) = z_cg(0) + (mission.altitude_m − z_root(0)), i.e. a climb of
//! `mission.altitude_m − z_root(0)` from the initial trim; altitude errors are h_cg − h_c.

use crate::recorder::{Recorder, TruthExtra};
use crate::scenario::{Mode, PathType, Scenario, Structure};
use crate::standin::{PLANT_NAME, SensorNoise, StandinPlant, Truth};
use fcs_core::Real;
use fcs_core::vehicle::{self, SeedController};
use hal::messages::command_flags;
use serde::Serialize;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Precision of the flight controller (the plant is always f64).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Precision {
    /// f32, as on the flight computer (`vehicle::step_seed_f32`).
    #[default]
    F32,
    /// f64.
    F64,
}

/// How to run a scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// Output directory (created).
    pub out_dir: PathBuf,
    /// Pacing; only [`Mode::Inprocess`] is implemented.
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
}

impl RunOptions {
    /// Defaults: in-process, 4 sub-steps, f32 controller, progress bar and plots on.
    pub fn new(out_dir: impl Into<PathBuf>) -> Self {
        Self {
            out_dir: out_dir.into(),
            mode: Mode::Inprocess,
            end_time_s: None,
            substeps: 4,
            precision: Precision::F32,
            progress: true,
            plots: true,
        }
    }
}

/// Why a run could not be made (bad input or environment; a diverging plant is an outcome).
#[derive(Debug)]
pub enum RunError {
    /// The mode needs the process harness, which does not exist yet.
    ModeNotImplemented(Mode),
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
            Self::ModeNotImplemented(m) => write!(
                f,
                "mode {m:?} is not implemented yet: needs the iceoryx2 process harness \
                 (use --mode inprocess)"
            ),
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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// Reached `end_time_s`.
    Completed,
    /// Stopped by `stop_when_centre_thrust_zero` (an expected outcome of the 3048-m case).
    Saturated,
    /// Non-finite state or an error limit exceeded.
    Diverged,
}

/// p50 / p99 / max of the controller step time (µs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Percentiles {
    /// Median (µs).
    pub p50: f64,
    /// 99th percentile (µs).
    pub p99: f64,
    /// Maximum (µs).
    pub max: f64,
}

/// Max |ΔR| after a time (circles).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct AfterValue {
    /// Start of the window (s).
    pub after_s: f64,
    /// max |ΔR| over t ≥ after_s (m).
    pub value_m: f64,
}

/// `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name (file stem).
    pub scenario: String,
    /// Scenario title.
    pub title: String,
    /// Plant flown: always the stand-in here.
    pub plant: &'static str,
    /// A reminder of what the plant is.
    pub plant_note: &'static str,
    /// Structure the scenario asked for (the stand-in flies the undeformed rigid wing for both).
    pub structure_requested: &'static str,
    /// Pacing mode.
    pub mode: &'static str,
    /// Controller precision.
    pub controller_precision: &'static str,
    /// How the run ended.
    pub outcome: Outcome,
    /// Why (human-readable; includes time and cause for diverged/saturated).
    pub reason: String,
    /// Simulated time reached (s).
    pub sim_time_s: f64,
    /// Wall-clock time of the loop (s).
    pub wall_time_s: f64,
    /// sim_time_s / wall_time_s.
    pub real_time_factor: f64,
    /// Commanded cg altitude (m).
    pub altitude_cmd_m: f64,
    /// h − h_c at the end (m).
    pub final_altitude_error_m: f64,
    /// max |h − h_c| over the run (m).
    pub max_abs_altitude_error_m: f64,
    /// ΔR at the end (circles, m).
    pub final_delta_r_m: Option<f64>,
    /// max |ΔR| over the second half of the run (circles).
    pub max_abs_delta_r_after_s: Option<AfterValue>,
    /// First time YAW_SATURATED was set (s).
    pub yaw_saturation_time_s: Option<f64>,
    /// Controller step time (µs), measured around `step()`.
    pub controller_step_us: Percentiles,
    /// Steps whose controller time exceeded the control period.
    pub deadline_misses: u64,
    /// IPC round trip (µs): none in-process.
    pub ipc_round_trip_us: Option<Percentiles>,
    /// Control steps recorded.
    pub steps: u64,
    /// Control rate (Hz).
    pub control_rate_hz: f64,
    /// RK4 sub-steps per control interval.
    pub substeps: usize,
}

/// The supported vehicle file.
pub const SEED_VEHICLE: &str = "vehicles/flying-wing.toml";

/// Run `scenario` (named `name`, for the summary) with `options`; writes the outputs into
/// `options.out_dir` and returns the summary (also written as `summary.json`).
pub fn run_scenario(
    scenario: &Scenario,
    name: &str,
    options: &RunOptions,
) -> Result<Summary, RunError> {
    match options.precision {
        Precision::F32 => run_generic::<f32>(scenario, name, options),
        Precision::F64 => run_generic::<f64>(scenario, name, options),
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

fn run_generic<T: Real>(
    scenario: &Scenario,
    name: &str,
    options: &RunOptions,
) -> Result<Summary, RunError> {
    if options.mode != Mode::Inprocess {
        return Err(RunError::ModeNotImplemented(options.mode));
    }
    let vehicle_ok = Path::new(&scenario.vehicle)
        .file_name()
        .is_some_and(|f| f == "flying-wing.toml");
    if !vehicle_ok {
        return Err(RunError::Unsupported {
            key: "vehicle".into(),
            message: format!(
                "\"{}\": only the seed vehicle \"{SEED_VEHICLE}\" is supported by the in-process \
                 stand-in plant",
                scenario.vehicle
            ),
        });
    }
    if (scenario.air_density_kg_m3 - 1.225).abs() > 1e-9 {
        return Err(RunError::Unsupported {
            key: "air_density_kg_m3".into(),
            message: "the stand-in plant and the seed controller fly sea level (1.225) only".into(),
        });
    }
    let end_time_s = options.end_time_s.unwrap_or(scenario.end_time_s);
    if !(end_time_s.is_finite() && end_time_s > 0.0) {
        return Err(RunError::Unsupported {
            key: "end_time_s".into(),
            message: format!("{end_time_s} is not a positive duration"),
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
    let (mut plant, _trim) = StandinPlant::trimmed(
        scenario.payload_kg,
        scenario.initial.speed_m_s,
        scenario.initial.position_i_m,
        scenario.initial_heading_rad(),
        period_ns,
        options.substeps,
        noise,
    )
    .map_err(|e| RunError::Setup(e.to_string()))?;

    // Commanded cg altitude (module docs).
    let z_cg0 = plant.truth().cg_position_i_m[2];
    let altitude_cmd_m = z_cg0 + (scenario.mission.altitude_m - scenario.initial.position_i_m[2]);
    let mut mission = scenario.mission_upload(1);
    mission.altitude_cmd_m = altitude_cmd_m as f32;
    // The GNSS origin stays at the inertial origin: the controller removes it from positions
    // and altitudes but not from the mission path, so any other origin shifts the path.
    let cfg = vehicle::seed_config::<T>(T::cast_f64(scenario.payload_kg))
        .map_err(|e| RunError::Setup(format!("seed config: {e:?}")))?;
    let mut ctl = SeedController::<T>::init(cfg, &mission)
        .map_err(|e| RunError::Setup(format!("controller init: {e:?}")))?;

    std::fs::create_dir_all(&options.out_dir)?;
    let mut rec = Recorder::create(&options.out_dir)?;
    let circle = circle_of(scenario);
    let delta_r = |t: &Truth| {
        circle.map(|(c, r)| {
            let [x, y, _] = t.cg_position_i_m;
            (x - c[0]).hypot(y - c[1]) - r
        })
    };

    let pb = if options.progress && std::io::stdout().is_terminal() {
        let pb = indicatif::ProgressBar::new(steps);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} steps  {elapsed_precise} (eta {eta})",
        ) {
            pb.set_style(style);
        }
        pb
    } else {
        indicatif::ProgressBar::hidden()
    };

    let mut events: Vec<_> = scenario.events.iter().collect();
    events.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    let mut next_event = 0usize;

    let mut step_us: Vec<f64> = Vec::with_capacity(steps as usize + 1);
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
    let mut plot_data = crate::plots::PlotData::new(scenario, altitude_cmd_m, z_cg0);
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
                    let mut up = *ctl.mission();
                    up.payload_mass_kg = m as f32;
                    up.mission_id = up.mission_id.wrapping_add(1);
                    if let Err(err) = ctl.upload_mission(&up) {
                        reason = format!("payload re-upload at t = {t_s} s refused: {err:?}");
                    }
                }
            }
        }
        if outcome == Outcome::Diverged {
            break;
        }
        let frame = plant.sensor_frame();
        let t0 = Instant::now();
        let out = ctl.step(&frame);
        let us = t0.elapsed().as_secs_f64() * 1e6;
        step_us.push(us);
        if us > period_s * 1e6 {
            deadline_misses += 1;
        }
        let truth = plant.truth();
        let alt_err = truth.cg_position_i_m[2] - altitude_cmd_m;
        let dr = delta_r(&truth);
        rec.row(
            &truth,
            &TruthExtra {
                altitude_cmd_m,
                altitude_error_m: alt_err,
                delta_r_m: dr,
            },
            &frame,
            &out.command,
            &out.telemetry,
        )?;
        recorded += 1;
        sim_time_s = t_s;
        plot_data.push(&truth, &out.command, dr);
        max_abs_alt = max_abs_alt.max(alt_err.abs());
        last_alt_err = alt_err;
        if let Some(d) = dr {
            last_dr = Some(d);
            dr_series.push((t_s, d));
        }
        if yaw_sat.is_none() && out.command.flags & command_flags::YAW_SATURATED != 0 {
            yaw_sat = Some(t_s);
        }
        if k % 64 == 0 {
            pb.set_position(k);
        }

        // Termination conditions, checked on the recorded step.
        let term = &scenario.termination;
        if term.stop_when_centre_thrust_zero && out.command.thrust_n[2] <= 0.0 {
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
        if let Err(e) = plant.advance(&out.command) {
            outcome = Outcome::Diverged;
            reason = format!(
                "{e} while integrating from t = {t_s} s to t = {} s; last good step t = {t_s} s",
                t_s + period_s
            );
            break;
        }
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
    let summary = Summary {
        scenario: name.to_string(),
        title: scenario.title.clone(),
        plant: PLANT_NAME,
        plant_note: "STAND-IN quasi-steady rigid model of the undeformed seed wing (the \
                     controller's own onboard model), not the aeroelastic plant: results are not \
                     the paper's flexible results",
        structure_requested: structure_name(scenario.structure),
        mode: "inprocess",
        controller_precision: match options.precision {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        },
        outcome,
        reason,
        sim_time_s,
        wall_time_s,
        real_time_factor: if wall_time_s > 0.0 {
            sim_time_s / wall_time_s
        } else {
            f64::INFINITY
        },
        altitude_cmd_m,
        final_altitude_error_m: last_alt_err,
        max_abs_altitude_error_m: max_abs_alt,
        final_delta_r_m: last_dr,
        max_abs_delta_r_after_s,
        yaw_saturation_time_s: yaw_sat,
        controller_step_us: percentiles(&mut step_us),
        deadline_misses,
        ipc_round_trip_us: None,
        steps: recorded,
        control_rate_hz: scenario.control_rate_hz,
        substeps: options.substeps,
    };
    let json = serde_json::to_string_pretty(&summary).map_err(std::io::Error::other)?;
    std::fs::write(options.out_dir.join("summary.json"), json + "\n")?;
    if options.plots {
        plot_data.write_all(&options.out_dir)?;
    }
    Ok(summary)
}
