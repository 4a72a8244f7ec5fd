//! The controller's embedded seed configuration (`fcs_core::vehicle`) and the host's vehicle
//! file `vehicles/flying-wing.toml` describe the same aircraft (reference §1): span, kinks,
//! dihedral, chord, μ, section inertias, node grid, engine stations and nodes, payload, lumped
//! node masses, aerodynamic coefficients, air density and gravity.

use fcs_core::vehicle as fv;
use sil_plant::vehicle_file::VehicleFile;
use std::path::PathBuf;

fn seed_file() -> VehicleFile {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../vehicles/flying-wing.toml");
    VehicleFile::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
        "{what}: file {a}, fcs-core {b}"
    );
}

#[test]
fn geometry_and_sections_agree() {
    let v = seed_file();
    let cfg = fv::seed_config::<f64>(fv::PAYLOAD_LIGHT_KG).unwrap();
    close(v.span_m(), 2.0 * fv::HALF_SPAN_M, "span");
    // Kinks: the file lists them left to right in signed s; fcs-core per half as |s|, with the
    // same sign convention (positive raises the outboard part on both halves).
    let kinks = v.kinks();
    assert_eq!(kinks.len(), 2);
    assert_eq!(cfg.geometry.left.kink_count, 1);
    assert_eq!(cfg.geometry.right.kink_count, 1);
    for (half, (s, d)) in [cfg.geometry.left, cfg.geometry.right].iter().zip(&kinks) {
        close(s.abs(), half.kinks[0].abs_arc_length_m, "kink |s|");
        close(s.abs(), fv::KINK_ABS_ARC_LENGTH_M, "kink constant");
        close(*d, half.kinks[0].dihedral_rad, "dihedral");
        close(half.tip_abs_arc_length_m, 0.5 * v.span_m(), "tip");
    }
    close(kinks[0].0, -fv::KINK_ABS_ARC_LENGTH_M, "left kink sign");
    close(fv::DIHEDRAL_RAD, 10f64.to_radians(), "dihedral 10 deg");
    let sec = &v.structure.sections[0];
    assert_eq!(v.structure.sections.len(), 1);
    close(
        sec.mass_per_length_kg_m,
        cfg.section.mass_per_length_kg_m,
        "mu",
    );
    close(
        sec.mass_per_length_kg_m,
        fv::MASS_PER_LENGTH_KG_M,
        "mu constant",
    );
    for k in 0..3 {
        close(
            sec.inertia_per_length_kg_m[k],
            cfg.section.inertia_per_length_b_kg_m[k],
            "section inertia",
        );
        close(
            sec.inertia_per_length_kg_m[k],
            fv::SECTION_INERTIA_KG_M[k],
            "inertia constant",
        );
    }
    for seg in &v.structure.segments {
        close(seg.chord_m, cfg.section.chord_m, "chord");
        close(seg.chord_m, fv::CHORD_M, "chord constant");
        close(
            seg.reference_axis_chord_fraction,
            cfg.section.reference_axis_chord_fraction,
            "reference axis",
        );
    }
    let a = &v.airfoils[0];
    let c = &cfg.section.aero;
    close(a.cl_alpha_per_rad, c.cl_alpha_per_rad, "CLa");
    close(a.cl0, c.cl0, "CL0");
    close(a.cd0, c.cd0, "CD0");
    close(a.cm0, c.cm0, "Cm0");
    close(a.cl_delta_per_rad, c.cl_delta_per_rad, "CLd");
    close(a.cm_delta_per_rad, c.cm_delta_per_rad, "Cmd");
    close(v.air_density_kg_m3, cfg.air_density_kg_m3, "air density");
    close(-v.structure.gravity_i_m_s2[2], cfg.gravity_m_s2, "gravity");
}

#[test]
fn node_grid_engines_and_payload_agree() {
    let v = seed_file();
    let cfg = fv::seed_config::<f64>(fv::PAYLOAD_LIGHT_KG).unwrap();
    let model = v.to_model().unwrap();
    assert_eq!(model.n_nodes(), fv::NODE_COUNT);
    for (k, s) in model.node_s_m.iter().enumerate() {
        close(
            v.signed_s_m(*s),
            cfg.geometry.node_arc_length_m[k],
            "node s",
        );
    }
    for w in model.node_s_m.windows(2) {
        close(w[1] - w[0], fv::ELEMENT_LENGTH_M, "node spacing");
    }
    close(fv::ELEMENT_LENGTH_M, 3.048, "spacing 10 ft");
    assert_eq!(v.engines.len(), 5);
    for (e, s) in v.engines.iter().zip(fv::ENGINE_ARC_LENGTH_M) {
        close(e.s_m, s, "engine station");
    }
    assert_eq!(v.engine_nodes().unwrap(), cfg.engine_nodes);
    close(v.payload.s_m, 0.0, "payload station");
    close(v.payload.mass_kg, fv::PAYLOAD_LIGHT_KG, "default payload");
    let payload = cfg.mass.active()[cfg.payload_body];
    assert_eq!(payload.node, fv::CENTRE_NODE);
    close(payload.mass_kg, v.payload.mass_kg, "payload mass");
}

#[test]
fn lumped_masses_agree_for_any_payload() {
    for payload_kg in [fv::PAYLOAD_LIGHT_KG, fv::PAYLOAD_HEAVY_KG] {
        let v = seed_file().with_payload_kg(payload_kg);
        let cfg = fv::seed_config::<f64>(payload_kg).unwrap();
        let model = v.to_model().unwrap();
        close(
            model.total_mass_kg(0.0),
            cfg.mass.total_mass_kg(),
            "total mass",
        );
        // The plant lumps half of each adjacent element on a node, the controller uses the
        // trapezoidal rule: the same node masses (the centre node also carries the payload).
        let mut per_node = [0.0; fv::NODE_COUNT];
        for p in cfg.mass.active() {
            per_node[p.node] += p.mass_kg;
        }
        for (n, m) in per_node.iter().enumerate() {
            close(model.node_mass(n, 0.0).m, *m, "node mass");
        }
    }
}
