//! `sil-plant` command-line entry point: beam analyses on structure files
//! (`static`, `modes`, `simulate`, `bench`). See `docs/structure-files.md`.

use clap::{Parser, Subcommand};
use sil_plant::beam::modes;
use sil_plant::beam::physics::{BeamState, NoLoads};
use sil_plant::beam::statics;
use sil_plant::structure_file::StructureFile;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "sil-plant",
    about = "Aeroelastic plant of the flexible flying wing"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Nonlinear static equilibrium of a clamped-free beam.
    Static {
        /// Structure file (TOML).
        file: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Natural frequencies about the undeformed or static state.
    Modes {
        /// Structure file (TOML).
        file: PathBuf,
        /// Number of frequencies (default: `[modes].count`).
        #[arg(long)]
        count: Option<usize>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

fn load(file: &std::path::Path) -> Result<StructureFile, String> {
    StructureFile::load(file).map_err(|e| e.to_string())
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.cmd {
        Cmd::Static { file, json } => {
            let f = load(&file)?;
            let model = f.to_model().map_err(|e| e.to_string())?;
            let sol = statics::solve_static(&model, &NoLoads, &f.static_settings())
                .map_err(|e| e.to_string())?;
            let tip = statics::tip_position_r(&model, &sol.state);
            let rot = statics::tip_rotation_r(&model, &sol.state);
            if json {
                let v = serde_json::json!({
                    "tip_position_m": [tip.x, tip.y, tip.z],
                    "tip_rotation_rad": [rot.x, rot.y, rot.z],
                    "iterations": sol.iterations,
                    "load_increments": sol.load_increments,
                    "residual": sol.residual,
                });
                println!(
                    "{}",
                    serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?
                );
            } else {
                println!("{}", f.title);
                println!(
                    "elements {}, load increments {}, Newton iterations {}, residual {:.2e}",
                    model.n_elements(),
                    sol.load_increments,
                    sol.iterations,
                    sol.residual
                );
                println!(
                    "tip position (root frame) [m]:      {:12.6} {:12.6} {:12.6}",
                    tip.x, tip.y, tip.z
                );
                println!(
                    "tip rotation vector (root) [rad]:  {:12.6} {:12.6} {:12.6}  (|.| = {:.2} deg)",
                    rot.x,
                    rot.y,
                    rot.z,
                    rot.norm().to_degrees()
                );
            }
        }
        Cmd::Modes { file, count, json } => {
            let f = load(&file)?;
            let model = f.to_model().map_err(|e| e.to_string())?;
            let count = count.unwrap_or(f.modes.count);
            let (state, lf) = if f.modes.about == "static" {
                let sol = statics::solve_static(&model, &NoLoads, &f.static_settings())
                    .map_err(|e| e.to_string())?;
                (sol.state, 1.0)
            } else {
                (BeamState::undeformed(&model), 0.0)
            };
            let w = modes::natural_frequencies(&model, &state, lf, &NoLoads, count)?;
            if json {
                let v = serde_json::json!({ "frequencies_rad_s": w, "about": f.modes.about });
                println!(
                    "{}",
                    serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?
                );
            } else {
                println!("{} — modes about the {} state", f.title, f.modes.about);
                for (i, x) in w.iter().enumerate() {
                    println!(
                        "{:3}  {:14.6} rad/s  {:12.6} Hz",
                        i + 1,
                        x,
                        x / (2.0 * std::f64::consts::PI)
                    );
                }
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
