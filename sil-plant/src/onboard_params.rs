//! The flight software's vehicle parameter set ([`hal::VehicleParams`]) built from a vehicle
//! file: the host side of "configuration from vehicle files, not from the compiler".
//!
//! What the onboard model takes from the file: the reference line (span, kinks), one wing
//! section (mass and inertia per length, chord, reference axis, airfoil), the engines and their
//! thrust limit, the payload station and hang, the pods' masses and hangs, the strain stations,
//! air density and gravity. Everything else (stiffness, damping, the plant's discretisation,
//! pod aerodynamics, actuator and sensor dynamics) is the plant's alone.
//!
//! The onboard grid is the flight software's choice, not the file's: every point the onboard
//! model needs on a node (tips, centre, kinks, engines, pods, flap ends) is a node, and each
//! interval between two of them is divided into equal elements no longer than
//! span / [`ONBOARD_TARGET_ELEMENTS`]. The strain stations are the file's
//! (`sensors.strain.stations_m`) or, without a sensor section, the element midpoints.
//!
//! A file the onboard model cannot represent (two different sections, twisted or swept
//! segments, a flap that does not cover its half span …) is refused with the key path of each
//! reason.

use crate::strict_toml::{FieldError, FileErrors};
use crate::vehicle_file::VehicleFile;
use hal::params::{
    HalfWingParams, KinkParams, MAX_PARAM_KINKS, MAX_PARAM_NODES, MAX_PARAM_POINT_MASSES,
    MAX_PARAM_STATIONS, PointMassParams,
};
use hal::{ENGINE_COUNT, VehicleParams};

/// Elements of the onboard grid over the span when no required node forces more.
pub const ONBOARD_TARGET_ELEMENTS: usize = 24;

/// Relative tolerance for "the same value" between entries of a file.
const SAME_REL: f64 = 1e-12;

fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= SAME_REL * (1.0 + a.abs().max(b.abs()))
}

/// The onboard grid of a vehicle (signed arc lengths, tip to tip), before any capacity check.
pub fn onboard_grid(v: &VehicleFile) -> Vec<f64> {
    let half = 0.5 * v.span_m();
    let mut breaks = vec![-half, 0.0, half];
    breaks.extend(v.kinks().iter().map(|(s, _)| *s));
    breaks.extend(v.engines.iter().map(|e| e.s_m));
    breaks.extend(v.pods.iter().map(|p| p.s_m));
    breaks.push(v.payload.s_m);
    for f in &v.flaps {
        breaks.extend([f.s_start_m, f.s_end_m]);
    }
    breaks.retain(|s| s.is_finite() && s.abs() <= half);
    breaks.sort_by(f64::total_cmp);
    breaks.dedup_by(|b, a| (*b - *a).abs() <= 1e-9 * half);
    let target_m = 2.0 * half / ONBOARD_TARGET_ELEMENTS as f64;
    let mut nodes = Vec::new();
    for w in breaks.windows(2) {
        let (a, b) = (w[0], w[1]);
        let n = ((b - a) / target_m - 1e-9).ceil().max(1.0) as usize;
        for k in 0..n {
            nodes.push(a + (b - a) * k as f64 / n as f64);
        }
    }
    nodes.extend(breaks.last());
    nodes
}

/// The onboard node at `s_m` (every required point is one, [`onboard_grid`]).
fn node_at(nodes: &[f64], s_m: f64) -> Option<u32> {
    let half = nodes.last().copied().unwrap_or(0.0);
    nodes
        .iter()
        .position(|x| (x - s_m).abs() <= 1e-9 * half.abs().max(1.0))
        .and_then(|i| u32::try_from(i).ok())
}

/// The vehicle parameter set of `v` (module docs), sealed with its CRC; every reason the
/// onboard model cannot fly the file, with its key path.
pub fn onboard_params(v: &VehicleFile) -> Result<VehicleParams, FileErrors> {
    let mut errors = Vec::new();
    let mut err = |path: &str, message: String| {
        errors.push(FieldError {
            path: path.to_string(),
            message,
        });
    };
    let p = build(v, &mut err);
    if errors.is_empty()
        && let Err(e) = p.check()
    {
        errors.push(FieldError {
            path: String::new(),
            message: format!("parameter set refused: {}", e.describe()),
        });
    }
    if errors.is_empty() {
        Ok(p)
    } else {
        Err(FileErrors {
            file: "vehicle file".into(),
            errors,
        })
    }
}

fn build(v: &VehicleFile, err: &mut impl FnMut(&str, String)) -> VehicleParams {
    let mut p = VehicleParams::EMPTY;
    let half = 0.5 * v.span_m();

    // Reference line: straight segments joined at dihedral kinks.
    for (i, seg) in v.structure.segments.iter().enumerate() {
        let key = |f: &str| format!("structure.segments[{i}].{f}");
        for (f, x) in [
            ("sweep_rad", seg.sweep_rad),
            ("kink_twist_rad", seg.kink_twist_rad),
            ("twist_rate_rad_m", seg.twist_rate_rad_m),
            ("curvature_2_1_m", seg.curvature_2_1_m),
            ("curvature_3_1_m", seg.curvature_3_1_m),
        ] {
            if x != 0.0 {
                err(
                    &key(f),
                    format!("{x}: the onboard geometry has straight, untwisted segments"),
                );
            }
        }
    }
    let mut left = HalfWingParams {
        tip_abs_arc_length_m: half,
        ..HalfWingParams::default()
    };
    let mut right = left;
    for (s, dihedral) in v.kinks() {
        // The file's kink at s < 0 tilts the segment inboard of it; seen from the root the tip
        // side is raised by the same angle (mirror image).
        let (side, name) = if s < 0.0 {
            (&mut left, "left")
        } else {
            (&mut right, "right")
        };
        let k = side.kink_count as usize;
        if s == 0.0 || k >= MAX_PARAM_KINKS {
            err(
                "structure.segments[].dihedral_rad",
                format!(
                    "a kink at s = {s} m: the onboard geometry holds up to {MAX_PARAM_KINKS} \
                     kinks per half wing, none at the root ({name} half)"
                ),
            );
            continue;
        }
        side.kinks[k] = KinkParams {
            abs_arc_length_m: s.abs(),
            dihedral_rad: dihedral,
        };
        side.kink_count += 1;
    }
    // Left kinks were met tip first.
    let lk = left.kink_count as usize;
    left.kinks[..lk].reverse();
    p.left = left;
    p.right = right;

    // The onboard grid.
    let nodes = onboard_grid(v);
    if nodes.len() > MAX_PARAM_NODES {
        err(
            "structure.segments",
            format!(
                "the onboard grid needs {} nodes (one at the tips, the centre, every kink, \
                 engine, pod and flap end); the flight software holds {MAX_PARAM_NODES}",
                nodes.len()
            ),
        );
    } else {
        p.node_count = nodes.len() as u32;
        p.node_arc_length_m[..nodes.len()].copy_from_slice(&nodes);
    }

    // Strain stations.
    let stations: Vec<f64> = match &v.sensors {
        Some(s) => s.strain.stations_m.clone(),
        None => nodes.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect(),
    };
    if stations.is_empty() || stations.len() > MAX_PARAM_STATIONS.min(hal::MAX_STRAIN_STATIONS) {
        err(
            "sensors.strain.stations_m",
            format!(
                "{} stations: the flight software reads 1 to {} (a sensor frame's capacity)",
                stations.len(),
                MAX_PARAM_STATIONS.min(hal::MAX_STRAIN_STATIONS)
            ),
        );
    } else {
        p.station_count = stations.len() as u32;
        p.station_arc_length_m[..stations.len()].copy_from_slice(&stations);
    }

    // One section over the span.
    let used: Vec<&str> = v
        .structure
        .segments
        .iter()
        .map(|s| s.section.as_str())
        .collect();
    let sections: Vec<(usize, &crate::structure_file::SectionFile)> = v
        .structure
        .sections
        .iter()
        .enumerate()
        .filter(|(_, s)| used.contains(&s.name.as_str()))
        .collect();
    if let Some((_, first)) = sections.first() {
        p.section.mass_per_length_kg_m = first.mass_per_length_kg_m;
        p.section.inertia_per_length_b_kg_m = first.inertia_per_length_kg_m;
        for (i, sec) in &sections {
            let key = |f: &str| format!("structure.sections[{i}].{f}");
            if !same(sec.mass_per_length_kg_m, first.mass_per_length_kg_m)
                || sec
                    .inertia_per_length_kg_m
                    .iter()
                    .zip(first.inertia_per_length_kg_m)
                    .any(|(a, b)| !same(*a, b))
            {
                err(
                    &key("mass_per_length_kg_m"),
                    "the onboard model takes one section over the span; this one's mass or \
                     inertia differs from the first"
                        .into(),
                );
            }
            if sec.cg_offset_b_m.iter().any(|x| *x != 0.0) {
                err(
                    &key("cg_offset_b_m"),
                    "the onboard model puts the section cg on the reference line".into(),
                );
            }
        }
    }
    if let Some(seg0) = v.structure.segments.first() {
        p.section.chord_m = seg0.chord_m;
        p.section.reference_axis_chord_fraction = seg0.reference_axis_chord_fraction;
        for (i, seg) in v.structure.segments.iter().enumerate() {
            if !same(seg.chord_m, seg0.chord_m)
                || !same(
                    seg.reference_axis_chord_fraction,
                    seg0.reference_axis_chord_fraction,
                )
            {
                err(
                    &format!("structure.segments[{i}].chord_m"),
                    "the onboard model takes one chord and reference axis over the span".into(),
                );
            }
        }
    }
    let airfoils: Vec<_> = v
        .airfoils
        .iter()
        .enumerate()
        .filter(|(_, a)| used.contains(&a.section.as_str()))
        .collect();
    if let Some((_, a0)) = airfoils.first() {
        p.section.cl_alpha_per_rad = a0.cl_alpha_per_rad;
        p.section.cl0 = a0.cl0;
        p.section.cd0 = a0.cd0;
        p.section.cm0 = a0.cm0;
        p.section.cl_delta_per_rad = a0.cl_delta_per_rad;
        p.section.cm_delta_per_rad = a0.cm_delta_per_rad;
        for (i, a) in &airfoils {
            let differs = [
                (a.cl_alpha_per_rad, a0.cl_alpha_per_rad),
                (a.cl0, a0.cl0),
                (a.cd0, a0.cd0),
                (a.cm0, a0.cm0),
                (a.cl_delta_per_rad, a0.cl_delta_per_rad),
                (a.cm_delta_per_rad, a0.cm_delta_per_rad),
            ]
            .iter()
            .any(|(x, y)| !same(*x, *y));
            if differs {
                err(
                    &format!("airfoils[{i}]"),
                    "the onboard model takes one airfoil over the span".into(),
                );
            }
        }
    }

    // Flaps: a left one over s ≤ 0 and a right one over s ≥ 0, each covering its half.
    for (i, f) in v.flaps.iter().enumerate() {
        let (a, b) = if f.side == "left" {
            (-half, 0.0)
        } else {
            (0.0, half)
        };
        if !same(f.s_start_m, a) || !same(f.s_end_m, b) {
            err(
                &format!("flaps[{i}]"),
                format!(
                    "[{}, {}] m: the onboard model's {} flap spans [{a}, {b}] m",
                    f.s_start_m, f.s_end_m, f.side
                ),
            );
        }
    }

    // Engines.
    if v.engines.len() == ENGINE_COUNT {
        for (k, e) in v.engines.iter().enumerate() {
            p.engine_node[k] = node_at(&nodes, e.s_m).unwrap_or(u32::MAX);
            if !same(e.max_thrust_n, v.engines[0].max_thrust_n) {
                err(
                    &format!("engines[{k}].max_thrust_n"),
                    "the flight software allocates to engines of one thrust limit".into(),
                );
            }
        }
        p.engine_max_thrust_n = v.engines[0].max_thrust_n;
    }

    // Payload and pods: point masses hanging below their node.
    p.payload_node = node_at(&nodes, v.payload.s_m).unwrap_or(u32::MAX);
    p.payload_offset_b_m = [0.0, 0.0, -v.payload.hang_m];
    if v.pods.len() > MAX_PARAM_POINT_MASSES {
        err(
            "pods",
            format!(
                "{} pods: the flight software's mass model holds {MAX_PARAM_POINT_MASSES}",
                v.pods.len()
            ),
        );
    } else {
        for (i, pod) in v.pods.iter().enumerate() {
            p.point_masses[i] = PointMassParams {
                node: node_at(&nodes, pod.s_m).unwrap_or(u32::MAX),
                offset_b_m: [0.0, 0.0, -pod.hang_m],
                mass_kg: pod.mass_kg,
                inertia_b_kg_m2: [0.0; 3],
            };
        }
        p.point_mass_count = v.pods.len() as u32;
    }

    // Air and gravity.
    p.air_density_kg_m3 = v.air_density_kg_m3;
    let g = v.structure.gravity_i_m_s2;
    if g[0] != 0.0 || g[1] != 0.0 || g[2].is_nan() || g[2] >= 0.0 {
        err(
            "structure.gravity_i_m_s2",
            format!("{g:?}: the flight software assumes gravity along -Z of I"),
        );
    }
    p.gravity_m_s2 = -g[2];

    p.seal()
}
