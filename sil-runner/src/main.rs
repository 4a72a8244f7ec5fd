//! `sil-runner`: software-in-the-loop orchestration of the flight-control stack.
//!
//! Today it validates scenario files (`sil-runner check SCENARIO...`); the run, campaign and
//! timing commands are being built (issue 6 of the tracker).

use clap::{Parser, Subcommand};
use sil_runner::scenario::Scenario;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "sil-runner",
    about = "SIL orchestration for the flexible-flying-wing flight-control stack"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Parse and validate scenario files; every problem is reported with its key path.
    Check {
        /// Scenario files.
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check { scenarios } => {
            let mut failed = false;
            for path in &scenarios {
                match Scenario::load(path) {
                    Ok(s) => println!("{}: ok — {}", path.display(), s.title),
                    Err(e) => {
                        failed = true;
                        eprint!("{e}");
                    }
                }
            }
            if failed {
                ExitCode::FAILURE
            } else {
                ExitCode::SUCCESS
            }
        }
    }
}
