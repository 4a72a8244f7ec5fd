//! Timing of one full controller step on the seed vehicle with its default sensor layout
//! (24 strain stations, 25 nodes, 24 strips), f32 and f64: median, p99 and max over a
//! closed-loop-like stream of frames (Normal mode, circle path).
//!
//! `cargo bench -p fcs-core --bench controller_step` prints the table. `FCS_BENCH_STEPS=N`
//! changes the step count; `FCS_BENCH_ONLY=f32|f64` runs one precision; `FCS_BENCH_QUIET=1` is
//! the callgrind mode: no clock reads and no output, and the measured steps run inside the
//! non-inlined [`measured_steps`], so `valgrind --tool=callgrind --toggle-collect='*measured_steps*'`
//! counts the controller steps only (frame generation, warm-up and setup excluded). The
//! instruction count per step is (I(N2) − I(N1)) / (N2 − N1) (`.ci/instruction-budget`).

use fcs_core::Real;
#[path = "../tests/support/mod.rs"]
mod support;

use fcs_core::vehicle::FlightController;
use hal::{ControllerMode, MissionUpload, PathSpec, SensorFrame, TurnDirection};
use std::hint::black_box;
use std::time::Instant;
use support::level_flight_frame as frame;

fn run<T: Real>(label: &str, steps: usize, quiet: bool) {
    let mission = MissionUpload {
        path: PathSpec::circle([3048.0, 0.0], 3048.0, TurnDirection::Clockwise),
        ..MissionUpload::default()
    };
    let cfg = support::seed_config::<T>(T::cast_f64(45.35));
    let mut c = FlightController::<T>::init(cfg, &mission).expect("controller init");
    let frames: Vec<SensorFrame> = (0..(steps + 60) as u64).map(frame).collect();
    // Warm up into Normal mode (50-frame recovery run).
    for f in &frames[..60] {
        black_box(c.step(black_box(f)));
    }
    assert_eq!(c.mode(), ControllerMode::Normal);
    if quiet {
        measured_steps(&mut c, &frames[60..]);
        return;
    }
    let mut ns = Vec::with_capacity(steps);
    for f in &frames[60..] {
        let t0 = Instant::now();
        black_box(c.step(black_box(f)));
        ns.push(t0.elapsed().as_nanos() as u64);
    }
    ns.sort_unstable();
    let pct = |p: f64| ns[((ns.len() - 1) as f64 * p).round() as usize] as f64 / 1e3;
    println!(
        "{label:>4}  steps {steps:>6}  median {:>7.2} us  p99 {:>7.2} us  max {:>7.2} us",
        pct(0.5),
        pct(0.99),
        *ns.last().unwrap_or(&0) as f64 / 1e3
    );
}

/// The callgrind window: one controller step per frame, nothing else (kept out of line so its
/// name can toggle instruction collection).
#[inline(never)]
fn measured_steps<T: Real>(c: &mut FlightController<T>, frames: &[SensorFrame]) {
    for f in frames {
        black_box(c.step(black_box(f)));
    }
}

fn main() {
    let steps = std::env::var("FCS_BENCH_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
    let quiet = std::env::var("FCS_BENCH_QUIET").is_ok();
    let only = std::env::var("FCS_BENCH_ONLY").ok();
    if !quiet {
        println!(
            "fcs-core controller step, seed vehicle (24 stations, 25 nodes, 24 strips), this host"
        );
    }
    if only.as_deref() != Some("f64") {
        run::<f32>("f32", steps, quiet);
    }
    if only.as_deref() != Some("f32") {
        run::<f64>("f64", steps, quiet);
    }
}
