//! `sil-runner`: software-in-the-loop orchestration of the flight-control stack.
//!
//! * `sil-runner check SCENARIO...` validates scenario files.
//! * `sil-runner run SCENARIO [--out DIR] [--mode inprocess|lockstep|realtime]
//!   [--plant standin|aeroelastic]` flies one scenario in the scenario's `mode` and against its
//!   `plant` unless the options say otherwise (docs/scenarios.md; the default plant is
//!   `sil_runner::scenario::DEFAULT_PLANT`), and writes CSVs, `summary.json` and SVG plots
//!   (docs/sil.md). Lockstep and realtime re-execute this binary as `sil-runner plant` and
//!   `sil-runner fcs` (two processes over iceoryx2). Exit code 0 for `completed` and `saturated`, 1 for `diverged`, 2 for bad input,
//!   3 for `process_failed`, 130 for `interrupted`.
//! * `sil-runner plant|fcs --run-id ID --config DIR/run.json`: the two child processes
//!   (started by `run`; by hand as described in docs/sil.md).

use clap::{Parser, Subcommand, ValueEnum};
use sil_runner::pil::Board;
use sil_runner::run::{Outcome, Precision, RunError, RunOptions, run_scenario};
use sil_runner::scenario::{Mode, PlantKind, Scenario};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "sil-runner",
    about = "SIL orchestration for the flexible-flying-wing flight-control stack",
    after_help = "Exit status of run and check: 0 completed or saturated (check: every file \
                  valid); 1 diverged; 2 bad input (scenario, vehicle, options; the key path is \
                  printed) or an output error; 3 a process failed; 130 interrupted. campaign: 0 \
                  when every run matches its expectation (docs/campaigns.md)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Plant on the command line.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum CliPlant {
    /// Stand-in quasi-steady rigid plant (the controller's own model).
    Standin,
    /// sil-plant's aeroelastic wing: flexible, or its frozen trimmed shape for
    /// structure = "deformed".
    Aeroelastic,
}

/// Controller precision on the command line.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum CliPrecision {
    /// f32, as the flight build.
    F32,
    /// f64.
    F64,
}

#[derive(Subcommand)]
enum Command {
    /// Parse and validate scenario files; every problem is reported with its key path.
    Check {
        /// Scenario files.
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
    },
    /// Fly one scenario (mode and plant: the options if given, else the scenario's keys).
    Run {
        /// Scenario file.
        scenario: PathBuf,
        /// Output directory (default `runs/<scenario name>`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Pacing mode (default: the scenario's `mode`, itself lockstep by default).
        #[arg(long, value_enum)]
        mode: Option<Mode>,
        /// Override the scenario's end time (s).
        #[arg(long)]
        end_time_s: Option<f64>,
        /// RK4 sub-steps of the plant per control interval.
        #[arg(long, default_value_t = 4)]
        substeps: usize,
        /// Controller precision.
        #[arg(long, value_enum, default_value_t = CliPrecision::F32)]
        precision: CliPrecision,
        /// Do not write the SVG plots.
        #[arg(long)]
        no_plots: bool,
        /// Plant: the stand-in rigid model or the aeroelastic wing (default: the scenario's
        /// `plant`, itself `aeroelastic` by default).
        #[arg(long, value_enum)]
        plant: Option<CliPlant>,
        /// TEST ONLY: inject a fault, KIND=SEQ[:MS] (repeatable): drop-frame, duplicate-frame,
        /// duplicate-command, drop-command, delay=SEQ:MS, hang, kill, kill-plant (docs/sil.md
        /// "Faults").
        #[arg(long, value_name = "KIND=SEQ")]
        inject: Vec<String>,
        /// Lockstep wall-clock deadlock guard per answer (s); only breaks deadlocks.
        #[arg(long, default_value_t = 30.0)]
        deadlock_guard_s: f64,
        /// Control periods without an answer before the plant applies its failsafe command.
        #[arg(long, default_value_t = 10)]
        failsafe_after_periods: u32,
        /// Simulated seconds flown after losing the flight software before stopping.
        #[arg(long, default_value_t = 5.0)]
        post_failure_s: f64,
        /// PIL (`--mode pil`): the emulated board.
        #[arg(long, value_enum, default_value_t = Board::default())]
        board: Board,
        /// PIL: the firmware image (default: built from hal/boards/mps2 for the board).
        #[arg(long)]
        firmware: Option<PathBuf>,
    },
    /// Child process: the plant (started by `run --mode lockstep|realtime`).
    Plant {
        /// iceoryx2 run id (namespace `flexwing_<ID>_`).
        #[arg(long)]
        run_id: String,
        /// The run's `run.json` (written by the runner into the output directory).
        #[arg(long)]
        config: PathBuf,
    },
    /// Child process: the flight software (started by `run --mode lockstep|realtime`).
    Fcs {
        /// iceoryx2 run id (namespace `flexwing_<ID>_`).
        #[arg(long)]
        run_id: String,
        /// The run's `run.json`.
        #[arg(long)]
        config: PathBuf,
        /// Take the initial mission from `run.json` instead of waiting for a runner's upload
        /// (for starting the two processes by hand).
        #[arg(long)]
        mission_from_config: bool,
    },
    /// Run a matrix of scenarios in parallel processes; one table of outcomes.
    Campaign(sil_runner::campaign::CampaignArgs),
}

fn main() -> ExitCode {
    // A closed stdout (`sil-runner run … | head -1`) ends the process quietly, as for any CLI,
    // instead of a panic in `println!`; the runner prints only after it has cleaned up.
    // SAFETY: restoring the default disposition of a signal.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    match cli.command {
        Command::Campaign(a) => sil_runner::campaign::run_campaign(&a),
        Command::Plant { run_id, config } => {
            match sil_runner::process::plant_main(&run_id, &config) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("plant: {e}");
                    ExitCode::from(2)
                }
            }
        }
        Command::Fcs {
            run_id,
            config,
            mission_from_config,
        } => match sil_runner::process::fcs_main(&run_id, &config, mission_from_config) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("fcs: {e}");
                ExitCode::from(1)
            }
        },
        Command::Check { scenarios } => {
            let mut failed = false;
            for path in &scenarios {
                match Scenario::load(path) {
                    Ok(s) => match sil_runner::run::check_setup(&s) {
                        Ok(()) => println!(
                            "{}: ok — {} (plant {}, mode {}, {} s)",
                            path.display(),
                            s.title,
                            sil_runner::run::plant_identity(s.plant, s.structure).0,
                            s.mode.key(),
                            s.end_time_s
                        ),
                        Err(e) => {
                            failed = true;
                            eprintln!("{}: {e}", path.display());
                        }
                    },
                    Err(e) => {
                        failed = true;
                        eprint!("{e}");
                    }
                }
            }
            if failed {
                // Bad input, as `run` reports the same file.
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            }
        }
        Command::Run {
            scenario,
            out,
            mode,
            end_time_s,
            substeps,
            precision,
            no_plots,
            plant,
            inject,
            deadlock_guard_s,
            failsafe_after_periods,
            post_failure_s,
            board,
            firmware,
        } => {
            let s = match Scenario::load(&scenario) {
                Ok(s) => s,
                Err(e) => {
                    eprint!("{e}");
                    return ExitCode::from(2);
                }
            };
            let name = scenario
                .file_stem()
                .map_or_else(|| "run".to_string(), |n| n.to_string_lossy().into_owned());
            let out = out.unwrap_or_else(|| PathBuf::from("runs").join(&name));
            let mut options = RunOptions::for_scenario(&out, &s);
            if let Some(m) = mode {
                options.mode = m;
            }
            options.board = board;
            options.firmware = firmware;
            options.end_time_s = end_time_s;
            options.substeps = substeps.max(1);
            options.precision = match precision {
                CliPrecision::F32 => Precision::F32,
                CliPrecision::F64 => Precision::F64,
            };
            options.plots = !no_plots;
            if let Some(p) = plant {
                options.plant = match p {
                    CliPlant::Standin => PlantKind::Standin,
                    CliPlant::Aeroelastic => PlantKind::Aeroelastic,
                };
            }
            for spec in &inject {
                if let Err(e) = options.faults.add(spec) {
                    eprintln!("--inject: {e}");
                    return ExitCode::from(2);
                }
            }
            options.deadlock_guard_s = deadlock_guard_s;
            options.failsafe_after_periods = failsafe_after_periods;
            options.post_failure_s = post_failure_s;
            match run_scenario(&s, &name, &options) {
                Ok(summary) => {
                    println!(
                        "{name}: {:?} — {} (sim {:.1} s in {:.2} s wall, {:.0}x real time)",
                        summary.outcome,
                        summary.reason,
                        summary.sim_time_s,
                        summary.wall_time_s,
                        summary.real_time_factor
                    );
                    println!("  plant: {}; mode: {}", summary.plant, summary.mode);
                    let metres =
                        |x: Option<f64>| x.map_or("n/a".to_string(), |v| format!("{v:.4} m"));
                    println!(
                        "  altitude error: final {}, max |.| {}{}",
                        metres(summary.final_altitude_error_m),
                        metres(summary.max_abs_altitude_error_m),
                        summary
                            .final_delta_r_m
                            .map_or(String::new(), |d| format!("; final delta R {d:.3} m"))
                    );
                    let step = summary.controller_step_us.map_or("n/a".to_string(), |p| {
                        format!(
                            "p50 {:.1} us, p99 {:.1} us, max {:.1} us",
                            p.p50, p.p99, p.max
                        )
                    });
                    println!("  controller step: {step}; outputs in {}", out.display());
                    if let Some(p) = &summary.processes {
                        println!(
                            "  processes: plant {}, fcs {}; ipc round trip p50 {:.1} us",
                            p.plant.status,
                            p.fcs.status,
                            summary.ipc_round_trip_us.map_or(0.0, |r| r.p50)
                        );
                    }
                    match summary.outcome {
                        Outcome::Completed | Outcome::Saturated => ExitCode::SUCCESS,
                        Outcome::Diverged => ExitCode::from(1),
                        Outcome::ProcessFailed => ExitCode::from(3),
                        Outcome::Interrupted => ExitCode::from(130),
                    }
                }
                Err(e @ RunError::Io(_)) => {
                    eprintln!("{}: {e}", scenario.display());
                    ExitCode::from(2)
                }
                Err(e) => {
                    eprintln!("{}: {e}", scenario.display());
                    ExitCode::from(2)
                }
            }
        }
    }
}
