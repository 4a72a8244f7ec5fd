//! `sil-plant trim VEHICLE [--payload-kg P] [--speed-m-s V] [--structure flexible|rigid|deformed]
//! [--json]`: straight-and-level trim of a vehicle file (`flight::trim`, docs/theory/trim.md).

use sil_plant::flight::deformed::DeformedAircraft;
use sil_plant::flight::model::{AeroOptions, AircraftModel};
use sil_plant::flight::trim::{self, RIGID_STIFFNESS_FACTOR, Structure, TrimSettings};
use sil_plant::vehicle_file::VehicleFile;
use std::path::PathBuf;

/// Arguments of `sil-plant trim`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Vehicle file (TOML).
    pub file: PathBuf,
    /// Payload mass (kg), replacing the file's `[payload].mass_kg`.
    #[arg(long)]
    pub payload_kg: Option<f64>,
    /// Flight speed (m/s).
    #[arg(long, default_value_t = trim::DEFAULT_SPEED_M_S)]
    pub speed_m_s: f64,
    /// `flexible` (the file's stiffness), `rigid` (GJ, EI × 1e3) or `deformed` (the paper's frozen
    /// trimmed shape: its trim is the flexible one by construction).
    #[arg(long, default_value = "flexible")]
    pub structure: String,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs the subcommand; an error (bad file, bad option, trim failure) gives a non-zero exit.
pub fn run(args: &Args) -> Result<(), String> {
    let structure = match args.structure.as_str() {
        "flexible" | "deformed" => Structure::Flexible,
        "rigid" => Structure::Rigid,
        other => {
            return Err(format!(
                "--structure: expected flexible, rigid or deformed, got \"{other}\""
            ));
        }
    };
    if !(args.speed_m_s.is_finite() && args.speed_m_s > 0.0) {
        return Err(format!(
            "--speed-m-s must be positive, got {}",
            args.speed_m_s
        ));
    }
    let mut vehicle = VehicleFile::load(&args.file).map_err(|e| e.to_string().trim_end().into())
        as Result<VehicleFile, String>;
    if let Some(p) = args.payload_kg {
        if !(p.is_finite() && p >= 0.0) {
            return Err(format!("--payload-kg must be finite and >= 0, got {p}"));
        }
        vehicle = vehicle.map(|v| v.with_payload_kg(p));
    }
    let vehicle = vehicle?;
    let options = AeroOptions {
        kind: sil_plant::aero::AeroModelKind::QuasiSteady,
        ..AeroOptions::default()
    };
    let aircraft = AircraftModel::from_vehicle(&vehicle, &options)
        .map_err(|e| e.to_string().trim_end().to_string())?;
    let settings = TrimSettings {
        speed_m_s: args.speed_m_s,
        structure,
        ..TrimSettings::default()
    };
    let r =
        trim::trim(&aircraft, &settings).map_err(|e| format!("{}: {e}", args.file.display()))?;
    let payload = vehicle.payload.mass_kg;
    // The deformed configuration: the trimmed shape frozen; report its mass properties and its
    // acceleration when released at the trim (zero up to the trim tolerance).
    let deformed = (args.structure == "deformed").then(|| {
        let d = DeformedAircraft::from_trim(&aircraft, &r);
        let st = d.initial_state(&r);
        let mp = d.mass_properties(0.0);
        let acc = d.root_acceleration_i_m_s2(&st, &r.inputs);
        (mp, acc)
    });
    let stiffness = structure.stiffness_factor();
    if args.json {
        let v = serde_json::json!({
            "alpha_deg": r.alpha_rad.to_degrees(),
            "flap_deg": r.flap_rad.to_degrees(),
            "thrust_per_engine_n": r.thrust_per_engine_n,
            "tip_deflection_m": r.tip_deflection_m,
            "converged": r.converged,
            "iterations": r.iterations,
            "structure": args.structure,
            "stiffness_factor": stiffness,
            "speed_m_s": r.speed_m_s,
            "payload_kg": payload,
            "weight_n": r.weight_n,
            "residual_force_y_n": r.residual[0],
            "residual_force_z_n": r.residual[1],
            "residual_pitch_moment_n_m": r.residual[2],
            "full_beam_residual": r.full_beam_residual,
            "load_balance_force_per_weight": r.balance.force_per_weight,
            "load_balance_moment_per_weight_chord": r.balance.moment_per_weight_chord,
            "jacobian_condition": r.jacobian_condition,
            "root_node": r.root_node,
        });
        let mut v = v;
        if let Some((mp, acc)) = &deformed {
            v["deformed"] = serde_json::json!({
                "mass_kg": mp.mass_kg,
                "cg_r_m": [mp.cg_b_m.x, mp.cg_b_m.y, mp.cg_b_m.z],
                "released_acceleration_i_m_s2": [acc.x, acc.y, acc.z],
            });
        }
        println!(
            "{}",
            serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?
        );
    } else {
        println!("{}", vehicle.title);
        println!(
            "trim at {:.3} m/s, payload {payload:.2} kg, weight {:.1} N, structure {} \
             (stiffness x{stiffness}{})",
            r.speed_m_s,
            r.weight_n,
            args.structure,
            if structure == Structure::Rigid {
                format!(", RIGID_STIFFNESS_FACTOR = {RIGID_STIFFNESS_FACTOR}")
            } else {
                String::new()
            }
        );
        println!("alpha (root)         {:10.4} deg", r.alpha_rad.to_degrees());
        println!("flap (symmetric)     {:10.4} deg", r.flap_rad.to_degrees());
        println!("thrust per engine    {:10.4} N", r.thrust_per_engine_n);
        println!("tip above root       {:10.4} m", r.tip_deflection_m);
        if let Some((mp, acc)) = &deformed {
            println!(
                "deformed: mass {:.2} kg, cg (root axes) {:.4} {:.4} {:.4} m, released \
                 acceleration {:.2e} m/s^2",
                mp.mass_kg,
                mp.cg_b_m.x,
                mp.cg_b_m.y,
                mp.cg_b_m.z,
                acc.norm()
            );
        }
        println!(
            "converged {} in {} iterations; out-of-balance Fy {:.2e} N, Fz {:.2e} N, M {:.2e} N m",
            r.converged, r.iterations, r.residual[0], r.residual[1], r.residual[2]
        );
        println!(
            "independent load balance: force {:.1e} W, moment {:.1e} W c; Jacobian condition {:.1}",
            r.balance.force_per_weight, r.balance.moment_per_weight_chord, r.jacobian_condition
        );
    }
    Ok(())
}
