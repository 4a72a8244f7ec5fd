//! Real-time factor of the free-flight plant: `vehicles/flying-wing.toml` (24 elements, 6 Peters
//! states per element, light payload) started from its flexible trim, control step 0.01 s, one
//! core. Two input histories: "trimmed" (inputs held at trim) and "manoeuvre" (symmetric flap
//! doublet ±2° over 2 s, then a 10 N differential-thrust step and a 2° aileron pulse: the
//! kind of inputs a controller gives). Prints simulated seconds per wall second and per CPU
//! second, Newton iterations and Jacobians per step.
//!
//! Run: `cargo bench -p sil-plant --bench flight [-- SIMULATED_SECONDS] [FILTER...]` (default
//! 20 s; filters such as `unsteady manoeuvre` restrict the runs to the model kinds / input
//! histories whose names contain them, case-insensitive — for profilers).

#[path = "../tests/flight_common/mod.rs"]
mod flight_common;

use flight_common::*;
use sil_plant::aero::AeroModelKind;
use sil_plant::flight::aircraft::{AircraftState, FlexibleAircraft, FlightSettings};
use sil_plant::flight::loads::ControlInputs;
use sil_plant::flight::trim::{TrimSettings, free_flight_initial_state, trim};
use std::time::Instant;

/// Process CPU time (user + system) in seconds from /proc (Linux, 10 ms ticks), if available.
fn cpu_time_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ut: f64 = f.get(11)?.parse().ok()?;
    let st: f64 = f.get(12)?.parse().ok()?;
    Some((ut + st) / 100.0)
}

/// Inputs of the "manoeuvre" history at time `t` (s) around the trim inputs: aileron pulse
/// 4–5 s, differential-thrust step at 3 s.
fn manoeuvre(trim: &ControlInputs, t: f64) -> ControlInputs {
    flap_thrust_manoeuvre(trim, t, 4.0, 5.0, 3.0)
}

fn main() {
    let sim_s: f64 = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(20.0);
    let filters: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a.parse::<f64>().is_err() && !a.starts_with('-'))
        .map(|a| a.to_lowercase())
        .collect();
    // Every filter must name the model kind or the input history of a run.
    let wanted = |kind: &str, scenario: &str| {
        let (k, sc) = (kind.to_lowercase(), scenario.to_lowercase());
        filters
            .iter()
            .all(|f| k.contains(f.as_str()) || sc.contains(f.as_str()))
    };
    let h = 0.01;
    for kind in [AeroModelKind::Unsteady, AeroModelKind::QuasiSteady] {
        let kind_name = format!("{kind:?}");
        if !["trimmed", "manoeuvre"]
            .iter()
            .any(|s| wanted(&kind_name, s))
        {
            continue;
        }
        let m = seed_model(1.0, kind);
        let tr = trim(&m, &TrimSettings::default()).expect("trim");
        for scenario in ["trimmed", "manoeuvre"] {
            if !wanted(&kind_name, scenario) {
                continue;
            }
            let mut ac = FlexibleAircraft::new(m.clone(), FlightSettings::default());
            let mut s =
                AircraftState::from_beam(ac.model(), free_flight_initial_state(&tr), &tr.inputs);
            let n = (sim_s / h).round() as usize;
            let mut its = 0usize;
            let mut jacs = 0usize;
            let c0 = cpu_time_s();
            let w0 = Instant::now();
            for k in 0..n {
                let u = if scenario == "trimmed" {
                    tr.inputs
                } else {
                    manoeuvre(&tr.inputs, k as f64 * h)
                };
                let i = ac.step(&mut s, &u, h).expect("step");
                its += i.iterations;
                jacs += i.jacobians;
            }
            let wall = w0.elapsed().as_secs_f64() / n as f64;
            let cpu = c0.zip(cpu_time_s()).map(|(a, b)| (b - a) / n as f64);
            let o = ac.outputs(&s);
            println!(
                "{kind:?} {scenario}: {n} steps of {h} s: wall {:.1} us/step -> real-time factor {:.0}x{}; Newton it./step {:.2}, Jacobians/step {:.4}; end: tip {:.2} m, alpha {:.2} deg, climb {:.2} m",
                wall * 1e6,
                h / wall,
                cpu.map(|c| format!(", CPU {:.1} us/step -> {:.0}x", c * 1e6, h / c))
                    .unwrap_or_default(),
                its as f64 / n as f64,
                jacs as f64 / n as f64,
                o.tip_deflection_m[1],
                o.root_air_data.1.to_degrees(),
                o.root_position_i_m[2]
            );
        }
    }
}
