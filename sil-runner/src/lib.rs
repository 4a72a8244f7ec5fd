//! # sil-runner — software-in-the-loop orchestration
//!
//! Scenario files, run orchestration (lockstep, realtime, inprocess), recording, summaries and
//! plots. The binary `sil-runner` is the command-line front end.

pub mod aeroelastic;
pub mod campaign;
pub mod faults;
mod fly;
pub mod input_errors;
pub mod interrupt;
pub mod limits;
pub mod link;
pub mod numfmt;
pub mod onboard;
pub mod output;
pub mod pil;
pub mod plant;
pub mod plots;
pub mod process;
pub mod recorder;
pub mod run;
pub mod scenario;
pub mod standin;
pub mod summary;

pub use run::{Outcome, RunError, RunOptions, Summary, run_scenario};
