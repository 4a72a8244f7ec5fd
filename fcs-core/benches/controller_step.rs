//! Timing of one full controller step on the seed vehicle with its default sensor layout
//! (24 strain stations, 25 nodes, 24 strips), f32 and f64: median, p99 and max over a
//! closed-loop-like stream of frames (Normal mode, circle path).
//!
//! `cargo bench -p fcs-core --bench controller_step` prints the table. `FCS_BENCH_STEPS=N`
//! changes the step count; `FCS_BENCH_QUIET=1` skips timing output (for callgrind, where the
//! instruction count per step is (I(N2) − I(N1)) / (N2 − N1)).

use fcs_core::Real;
use fcs_core::vehicle::{self, STATION_COUNT, SeedController};
use hal::messages::validity;
use hal::{ControllerMode, MissionUpload, PathSpec, SensorFrame, TurnDirection};
use std::hint::black_box;
use std::time::Instant;

fn frame(k: u64) -> SensorFrame {
    let mut f = SensorFrame::EMPTY;
    f.seq = k as u32;
    f.time_ns = k * 50_000_000;
    f.valid = validity::ALL;
    f.strain.station_count = STATION_COUNT as u32;
    f.strain.station_valid = (1u32 << STATION_COUNT) - 1;
    for (j, s) in vehicle::station_arc_lengths::<f32>().iter().enumerate() {
        f.strain.arc_length_m[j] = *s;
        let bend = -2e-3 * (1.0 - (s.abs() / 36.576)) + 1e-6 * ((k + j as u64) % 7) as f32;
        f.strain.curvature_b_per_m[j] = [1e-5, bend, 1e-6];
        f.strain.temperature_k[j] = 288.0;
    }
    f.imu.attitude_q_ir = [0.9997, 0.025, 0.0, 0.0];
    f.imu.angular_rate_r_rad_s = [1e-6 * (k % 5) as f32, 0.0, 1e-4];
    f.gnss.position_i_m = [0.0, 0.6095 * k as f64, 0.0];
    f.gnss.velocity_i_m_s = [0.0, 12.19, 0.0];
    f.air = hal::AirData {
        airspeed_m_s: 12.19,
        alpha_rad: 0.05,
        beta_rad: 0.0,
    };
    f
}

fn run<T: Real>(label: &str, steps: usize, quiet: bool) {
    let mission = MissionUpload {
        path: PathSpec::circle([3048.0, 0.0], 3048.0, TurnDirection::Clockwise),
        ..MissionUpload::default()
    };
    let cfg = vehicle::seed_config::<T>(T::cast_f64(45.35)).expect("seed configuration");
    let mut c = SeedController::<T>::init(cfg, &mission).expect("controller init");
    let frames: Vec<SensorFrame> = (0..(steps + 60) as u64).map(frame).collect();
    // Warm up into Normal mode (50-frame recovery run).
    for f in &frames[..60] {
        black_box(c.step(black_box(f)));
    }
    assert_eq!(c.mode(), ControllerMode::Normal);
    let mut ns = Vec::with_capacity(steps);
    for f in &frames[60..] {
        let t0 = Instant::now();
        black_box(c.step(black_box(f)));
        ns.push(t0.elapsed().as_nanos() as u64);
    }
    if quiet {
        return;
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
