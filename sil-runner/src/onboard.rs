//! What the flight software is configured with, checked against the scenario's vehicle file.
//!
//! The flight software's onboard configuration is compiled in for the seed vehicle
//! (`fcs_core::vehicle::seed_config`). A vehicle file is flown only when every number the
//! onboard configuration takes from a vehicle agrees with it: geometry, section mass and
//! inertia, chord and reference axis, airfoil, engines and their thrust limit, flaps, payload
//! station, pods, sensor stations, air and gravity. Anything else (stiffness, damping, the
//! plant's element count, actuator dynamics, sensor noise) is the plant's alone. A file that differs is
//! refused with the key path of each difference, whatever its name: flying it would pair a
//! plant with a controller configured for another aircraft.

use crate::run::RunError;
use crate::scenario::Scenario;
use fcs_core::allocation::AllocationConfig;
use fcs_core::model::AeroCoefficients;
use fcs_core::vehicle as fv;
use sil_plant::vehicle_file::VehicleFile;

/// Relative tolerance of a number compared with the onboard configuration's (files hold
/// decimal values of the same quantities, e.g. 10° written in radians).
const REL_TOL: f64 = 1e-9;

fn differs(a: f64, b: f64) -> bool {
    (a - b).abs() > REL_TOL * (1.0 + a.abs().max(b.abs()))
}

/// Every key path of `v` whose value the seed vehicle's onboard configuration does not share,
/// with both values; empty when the file describes the seed vehicle.
pub fn seed_vehicle_differences(v: &VehicleFile) -> Vec<String> {
    let mut out = Vec::new();
    let mut check = |key: String, file: f64, onboard: f64| {
        if differs(file, onboard) {
            out.push(format!("{key}: {file} in the file, {onboard} on board"));
        }
    };
    check(
        "span (structure.segments[].length_m)".into(),
        v.span_m(),
        2.0 * fv::HALF_SPAN_M,
    );
    let kinks = v.kinks();
    let onboard_kinks = [
        (-fv::KINK_ABS_ARC_LENGTH_M, fv::DIHEDRAL_RAD),
        (fv::KINK_ABS_ARC_LENGTH_M, fv::DIHEDRAL_RAD),
    ];
    if kinks.len() == onboard_kinks.len() {
        for (k, ((s, d), (so, dob))) in kinks.iter().zip(onboard_kinks).enumerate() {
            check(
                format!("kink {k} arc length (structure.segments[])"),
                *s,
                so,
            );
            check(
                format!("kink {k} dihedral (structure.segments[].dihedral_rad)"),
                *d,
                dob,
            );
        }
    } else {
        check(
            "kink count (structure.segments[].dihedral_rad)".into(),
            kinks.len() as f64,
            onboard_kinks.len() as f64,
        );
    }
    for (i, sec) in v.structure.sections.iter().enumerate() {
        let key = |f: &str| format!("structure.sections[{i}].{f}");
        check(
            key("mass_per_length_kg_m"),
            sec.mass_per_length_kg_m,
            fv::MASS_PER_LENGTH_KG_M,
        );
        for (k, (a, b)) in sec
            .inertia_per_length_kg_m
            .iter()
            .zip(fv::SECTION_INERTIA_KG_M)
            .enumerate()
        {
            check(format!("{}[{k}]", key("inertia_per_length_kg_m")), *a, b);
        }
    }
    for (i, seg) in v.structure.segments.iter().enumerate() {
        let key = |f: &str| format!("structure.segments[{i}].{f}");
        check(key("chord_m"), seg.chord_m, fv::CHORD_M);
        check(
            key("reference_axis_chord_fraction"),
            seg.reference_axis_chord_fraction,
            0.25,
        );
    }
    let aero = AeroCoefficients::<f64>::seed();
    for (i, a) in v.airfoils.iter().enumerate() {
        let key = |f: &str| format!("airfoils[{i}].{f}");
        check(
            key("cl_alpha_per_rad"),
            a.cl_alpha_per_rad,
            aero.cl_alpha_per_rad,
        );
        check(key("cl0"), a.cl0, aero.cl0);
        check(key("cd0"), a.cd0, aero.cd0);
        check(key("cm0"), a.cm0, aero.cm0);
        check(
            key("cl_delta_per_rad"),
            a.cl_delta_per_rad,
            aero.cl_delta_per_rad,
        );
        check(
            key("cm_delta_per_rad"),
            a.cm_delta_per_rad,
            aero.cm_delta_per_rad,
        );
    }
    check(
        "air_density_kg_m3".into(),
        v.air_density_kg_m3,
        fv::AIR_DENSITY_KG_M3,
    );
    check(
        "structure.gravity_i_m_s2[2]".into(),
        -v.structure.gravity_i_m_s2[2],
        fv::GRAVITY_M_S2,
    );
    check(
        "structure.gravity_i_m_s2[0]".into(),
        v.structure.gravity_i_m_s2[0],
        0.0,
    );
    check(
        "structure.gravity_i_m_s2[1]".into(),
        v.structure.gravity_i_m_s2[1],
        0.0,
    );
    if v.engines.len() == fv::ENGINE_ARC_LENGTH_M.len() {
        let thrust_max_n = AllocationConfig::<f64>::seed().thrust_max_n;
        for (i, (e, s)) in v.engines.iter().zip(fv::ENGINE_ARC_LENGTH_M).enumerate() {
            check(format!("engines[{i}].s_m"), e.s_m, s);
            check(
                format!("engines[{i}].max_thrust_n"),
                e.max_thrust_n,
                thrust_max_n,
            );
        }
    } else {
        check(
            "engine count (engines)".into(),
            v.engines.len() as f64,
            fv::ENGINE_ARC_LENGTH_M.len() as f64,
        );
    }
    check("payload.s_m".into(), v.payload.s_m, 0.0);
    check("payload.hang_m".into(), v.payload.hang_m, 0.0);
    check("pod count (pods)".into(), v.pods.len() as f64, 0.0);
    let half = fv::HALF_SPAN_M;
    let flaps: Vec<(f64, f64)> = v.flaps.iter().map(|f| (f.s_start_m, f.s_end_m)).collect();
    if flaps.len() == 2 {
        for (i, ((a, b), (ao, bo))) in flaps.iter().zip([(-half, 0.0), (0.0, half)]).enumerate() {
            check(format!("flaps[{i}].s_start_m"), *a, ao);
            check(format!("flaps[{i}].s_end_m"), *b, bo);
        }
    } else {
        check("flap count (flaps)".into(), flaps.len() as f64, 2.0);
    }
    if let Some(s) = &v.sensors {
        let onboard = fv::station_arc_lengths::<f64>();
        if s.strain.stations_m.len() == onboard.len() {
            for (j, (a, b)) in s.strain.stations_m.iter().zip(onboard).enumerate() {
                check(format!("sensors.strain.stations_m[{j}]"), *a, b);
            }
        } else {
            check(
                "strain station count (sensors.strain.stations_m)".into(),
                s.strain.stations_m.len() as f64,
                onboard.len() as f64,
            );
        }
    }
    out
}

/// The scenario's vehicle file describes the vehicle the flight software is configured for
/// ([`seed_vehicle_differences`]), whatever the file's name.
pub fn check_vehicle(scenario: &Scenario) -> Result<(), RunError> {
    let path = std::path::Path::new(&scenario.vehicle);
    let v = VehicleFile::load(path).map_err(|e| RunError::Unsupported {
        key: "vehicle".into(),
        message: format!("\"{}\": {e}", scenario.vehicle),
    })?;
    let d = seed_vehicle_differences(&v);
    if d.is_empty() {
        return Ok(());
    }
    Err(RunError::Unsupported {
        key: "vehicle".into(),
        message: format!(
            "\"{}\" is not the vehicle the flight software is configured for (the seed \
             vehicle, {}; fcs_core::vehicle::seed_config), and so is the stand-in \
             plant; it differs in: {}",
            scenario.vehicle,
            crate::run::SEED_VEHICLE,
            d.join("; ")
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn load(name: &str) -> VehicleFile {
        let p = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../vehicles")
            .join(name);
        VehicleFile::load(&p).unwrap()
    }

    #[test]
    fn the_seed_file_agrees_and_the_ph2006_file_does_not() {
        assert_eq!(
            seed_vehicle_differences(&load("flying-wing.toml")),
            Vec::<String>::new()
        );
        let d = seed_vehicle_differences(&load("patil-hodges-2006.toml"));
        // Three pods and the payload hung below the centre pod; the stiffness is the plant's.
        assert!(d.iter().any(|x| x.starts_with("pod count")), "{d:?}");
        assert!(d.iter().any(|x| x.starts_with("payload.hang_m")), "{d:?}");
        assert_eq!(d.len(), 2, "{d:?}");
    }

    #[test]
    fn a_changed_number_is_named_by_its_key_path() {
        let text = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../vehicles/flying-wing.toml"),
        )
        .unwrap();
        let chord = text.replacen("chord_m = 2.4384", "chord_m = 2.5", 1);
        let v = VehicleFile::parse_str(&chord, "chord.toml").unwrap();
        let d = seed_vehicle_differences(&v);
        assert_eq!(d.len(), 1, "{d:?}");
        assert!(
            d[0].starts_with("structure.segments[0].chord_m: 2.5 in the file"),
            "{d:?}"
        );
        let thrust = text.replace("max_thrust_n = 200.0", "max_thrust_n = 1e12");
        let v = VehicleFile::parse_str(&thrust, "thrust.toml").unwrap();
        assert_eq!(seed_vehicle_differences(&v).len(), 5);
    }
}
