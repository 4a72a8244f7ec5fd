//! Structure files (TOML): strict schema for beam models and analysis settings.
//!
//! Every key carries its SI unit suffix; unknown keys and non-physical values are errors that
//! name the key path (e.g. `segments[1].length_m`), and all errors are reported together.
//! Schema: `docs/structure-files.md`.

use crate::beam::model::{BeamModel, Boundary, LumpedMass, PointLoad, Section, Segment};
use crate::beam::so3;
use crate::beam::statics::StaticSettings;
use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;
use std::fmt;

/// All problems found in a structure file.
#[derive(Debug, Clone, PartialEq)]
pub struct FileError {
    /// One message per problem, each starting with the key path.
    pub errors: Vec<String>,
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{} error(s) in structure file:", self.errors.len())?;
        for e in &self.errors {
            writeln!(f, "  {e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for FileError {}

/// `[boundary]` table.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoundaryFile {
    /// `"clamped-free"` (node 0 clamped) or `"free-free"`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Position of node 0, inertial (m).
    #[serde(default)]
    pub root_position_i_m: [f64; 3],
    /// Local axis 1 of node 0 in inertial components (default +X).
    #[serde(default = "default_axis1")]
    pub root_axis1_i: [f64; 3],
    /// Local axis 3 of node 0 in inertial components (default +Z).
    #[serde(default = "default_axis3")]
    pub root_axis3_i: [f64; 3],
}

fn default_axis1() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}
fn default_axis3() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

/// `[[sections]]` entry.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SectionFile {
    /// Name referenced by segments.
    pub name: String,
    /// μ (kg/m).
    pub mass_per_length_kg_m: f64,
    /// cg offset from the reference line along local axes [2, 3] (m).
    #[serde(default)]
    pub cg_offset_b_m: [f64; 2],
    /// [i11, i22, i33] about the section cg (kg m).
    #[serde(default)]
    pub inertia_per_length_kg_m: [f64; 3],
    /// GJ (N m^2).
    pub torsional_stiffness_n_m2: f64,
    /// EI2, flat (out-of-plane) bending (N m^2).
    pub flat_bending_stiffness_n_m2: f64,
    /// EI3, edgewise (in-plane) bending (N m^2).
    pub edgewise_bending_stiffness_n_m2: f64,
    /// EA (N); absent = axially rigid.
    pub axial_stiffness_n: Option<f64>,
    /// GA2 (N); absent = rigid in shear along 2.
    pub shear_stiffness_2_n: Option<f64>,
    /// GA3 (N); absent = rigid in shear along 3.
    pub shear_stiffness_3_n: Option<f64>,
}

/// `[[segments]]` entry, listed from node 0 outwards.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SegmentFile {
    /// Length along the reference line (m).
    pub length_m: f64,
    /// Number of elements.
    pub elements: usize,
    /// Section name.
    pub section: String,
    /// Kink at the segment start: dihedral, positive tilts the segment towards local +3 (rad).
    #[serde(default)]
    pub dihedral_rad: f64,
    /// Kink at the segment start: sweep, positive tilts towards local -2 (aft) (rad).
    #[serde(default)]
    pub sweep_rad: f64,
    /// Kink at the segment start: twist about local 1 (rad).
    #[serde(default)]
    pub kink_twist_rad: f64,
    /// Initial twist rate k1 (rad/m).
    #[serde(default)]
    pub twist_rate_rad_m: f64,
    /// Initial curvature k2 (1/m).
    #[serde(default)]
    pub curvature_2_1_m: f64,
    /// Initial curvature k3 (1/m).
    #[serde(default)]
    pub curvature_3_1_m: f64,
    /// Chord (m), for aerodynamics.
    #[serde(default = "one")]
    pub chord_m: f64,
    /// Reference-axis position, fraction of chord from the leading edge.
    #[serde(default = "quarter")]
    pub reference_axis_chord_fraction: f64,
}

fn one() -> f64 {
    1.0
}
fn quarter() -> f64 {
    0.25
}

/// `[[lumped_masses]]` entry.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LumpedMassFile {
    /// Arc length of the node (m); must coincide with a node.
    pub s_m: f64,
    /// Mass (kg).
    pub mass_kg: f64,
    /// cg offset from the node, local B components (m).
    #[serde(default)]
    pub offset_b_m: [f64; 3],
    /// Rotary inertia about its cg, local axes (kg m^2).
    #[serde(default)]
    pub inertia_b_kg_m2: [f64; 3],
    /// Time of a step change of mass (s).
    pub change_time_s: Option<f64>,
    /// Mass after the change (kg).
    pub mass_after_kg: Option<f64>,
}

/// `[[point_loads]]` entry.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PointLoadFile {
    /// Arc length of the node (m).
    pub s_m: f64,
    /// Dead force, inertial (N).
    #[serde(default)]
    pub force_i_n: [f64; 3],
    /// Dead moment, inertial (N m).
    #[serde(default)]
    pub moment_i_n_m: [f64; 3],
    /// Follower force, node frame (N).
    #[serde(default)]
    pub force_b_n: [f64; 3],
    /// Follower moment, node frame (N m).
    #[serde(default)]
    pub moment_b_n_m: [f64; 3],
}

/// `[static]` table.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StaticFile {
    /// Initial number of load increments.
    #[serde(default = "ten")]
    pub load_steps: usize,
    /// Newton iterations per increment.
    #[serde(default = "thirty")]
    pub max_iterations: usize,
    /// Scaled residual tolerance.
    #[serde(default = "tol")]
    pub tolerance: f64,
}

fn ten() -> usize {
    10
}
fn thirty() -> usize {
    30
}
fn tol() -> f64 {
    1e-10
}

impl Default for StaticFile {
    fn default() -> Self {
        StaticFile {
            load_steps: 10,
            max_iterations: 30,
            tolerance: 1e-10,
        }
    }
}

/// `[modes]` table.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ModesFile {
    /// Number of frequencies to report.
    #[serde(default = "ten")]
    pub count: usize,
    /// `"undeformed"` or `"static"` (linearise about the static solution under the loads).
    #[serde(default = "undeformed")]
    pub about: String,
}

fn undeformed() -> String {
    "undeformed".into()
}

impl Default for ModesFile {
    fn default() -> Self {
        ModesFile {
            count: 10,
            about: undeformed(),
        }
    }
}

/// `[simulate]` table.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SimulateFile {
    /// Duration (s).
    pub duration_s: f64,
    /// Time step (s).
    pub time_step_s: f64,
    /// Write every n-th step.
    #[serde(default = "one_usize")]
    pub output_every: usize,
    /// Initial rigid-body velocity, inertial (m/s).
    #[serde(default)]
    pub initial_velocity_i_m_s: [f64; 3],
    /// Initial rigid-body angular velocity about node 0, inertial (rad/s).
    #[serde(default)]
    pub initial_angular_velocity_i_rad_s: [f64; 3],
    /// `"undeformed"` or `"static"` (start from the static solution under the point loads).
    #[serde(default = "undeformed")]
    pub start_from: String,
    /// Whether the point loads act during the simulation.
    #[serde(default = "yes")]
    pub point_loads_active: bool,
}

fn one_usize() -> usize {
    1
}
fn yes() -> bool {
    true
}

/// A whole structure file.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StructureFile {
    /// Free-text title.
    #[serde(default)]
    pub title: String,
    /// Gravity, inertial (m/s^2).
    #[serde(default)]
    pub gravity_i_m_s2: [f64; 3],
    /// Boundary.
    pub boundary: BoundaryFile,
    /// Sections.
    pub sections: Vec<SectionFile>,
    /// Segments from node 0 outwards.
    pub segments: Vec<SegmentFile>,
    /// Lumped masses.
    #[serde(default)]
    pub lumped_masses: Vec<LumpedMassFile>,
    /// Point loads.
    #[serde(default)]
    pub point_loads: Vec<PointLoadFile>,
    /// Static solver settings.
    #[serde(default, rename = "static")]
    pub statics: StaticFile,
    /// Modal analysis settings.
    #[serde(default)]
    pub modes: ModesFile,
    /// Time simulation settings.
    pub simulate: Option<SimulateFile>,
}

const TOP: &[&str] = &[
    "title",
    "gravity_i_m_s2",
    "boundary",
    "sections",
    "segments",
    "lumped_masses",
    "point_loads",
    "static",
    "modes",
    "simulate",
];
const BOUNDARY: &[&str] = &["type", "root_position_i_m", "root_axis1_i", "root_axis3_i"];
const SECTION: &[&str] = &[
    "name",
    "mass_per_length_kg_m",
    "cg_offset_b_m",
    "inertia_per_length_kg_m",
    "torsional_stiffness_n_m2",
    "flat_bending_stiffness_n_m2",
    "edgewise_bending_stiffness_n_m2",
    "axial_stiffness_n",
    "shear_stiffness_2_n",
    "shear_stiffness_3_n",
];
const SEGMENT: &[&str] = &[
    "length_m",
    "elements",
    "section",
    "dihedral_rad",
    "sweep_rad",
    "kink_twist_rad",
    "twist_rate_rad_m",
    "curvature_2_1_m",
    "curvature_3_1_m",
    "chord_m",
    "reference_axis_chord_fraction",
];
const LUMPED: &[&str] = &[
    "s_m",
    "mass_kg",
    "offset_b_m",
    "inertia_b_kg_m2",
    "change_time_s",
    "mass_after_kg",
];
const LOAD: &[&str] = &[
    "s_m",
    "force_i_n",
    "moment_i_n_m",
    "force_b_n",
    "moment_b_n_m",
];
const STATIC: &[&str] = &["load_steps", "max_iterations", "tolerance"];
const MODES: &[&str] = &["count", "about"];
const SIMULATE: &[&str] = &[
    "duration_s",
    "time_step_s",
    "output_every",
    "initial_velocity_i_m_s",
    "initial_angular_velocity_i_rad_s",
    "start_from",
    "point_loads_active",
];

/// Reports and removes unknown keys of one table.
fn check_table(v: &mut toml::Value, path: &str, allowed: &[&str], errs: &mut Vec<String>) {
    if let Some(t) = v.as_table_mut() {
        let unknown: Vec<String> = t
            .keys()
            .filter(|k| !allowed.contains(&k.as_str()))
            .cloned()
            .collect();
        for k in unknown {
            let p = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            errs.push(format!("{p}: unknown key"));
            t.remove(&k);
        }
    }
}

fn check_array(v: &mut toml::Value, key: &str, allowed: &[&str], errs: &mut Vec<String>) {
    if let Some(a) = v.get_mut(key).and_then(|x| x.as_array_mut()) {
        for (i, item) in a.iter_mut().enumerate() {
            check_table(item, &format!("{key}[{i}]"), allowed, errs);
        }
    }
}

/// Unknown-key pass over the raw TOML tree: reports all of them with paths and strips them, so
/// that the typed pass and the physical checks still run and report in the same go.
fn strip_unknown_keys(v: &mut toml::Value) -> Vec<String> {
    let mut errs = Vec::new();
    check_table(v, "", TOP, &mut errs);
    for (k, allowed) in [
        ("boundary", BOUNDARY),
        ("static", STATIC),
        ("modes", MODES),
        ("simulate", SIMULATE),
    ] {
        if let Some(t) = v.get_mut(k) {
            check_table(t, k, allowed, &mut errs);
        }
    }
    check_array(v, "sections", SECTION, &mut errs);
    check_array(v, "segments", SEGMENT, &mut errs);
    check_array(v, "lumped_masses", LUMPED, &mut errs);
    check_array(v, "point_loads", LOAD, &mut errs);
    errs
}

fn positive(errs: &mut Vec<String>, path: String, x: f64) {
    if !(x.is_finite() && x > 0.0) {
        errs.push(format!("{path}: must be positive and finite, got {x}"));
    }
}
fn non_negative(errs: &mut Vec<String>, path: String, x: f64) {
    if !(x.is_finite() && x >= 0.0) {
        errs.push(format!("{path}: must be non-negative and finite, got {x}"));
    }
}
fn finite3(errs: &mut Vec<String>, path: String, x: &[f64]) {
    if x.iter().any(|v| !v.is_finite()) {
        errs.push(format!("{path}: components must be finite"));
    }
}

impl StructureFile {
    /// Parses and validates TOML text; all problems are reported at once.
    pub fn parse_str(text: &str) -> Result<Self, FileError> {
        let mut raw: toml::Value = toml::from_str(text).map_err(|e| FileError {
            errors: vec![format!("TOML syntax: {e}")],
        })?;
        let mut errors = strip_unknown_keys(&mut raw);
        // Typed pass (serde, deny_unknown_fields as a second line of defence).
        let parsed: Option<StructureFile> = match raw.try_into::<StructureFile>() {
            Ok(f) => Some(f),
            Err(e) => {
                errors.push(format!("type/missing key: {}", e.to_string().trim()));
                None
            }
        };
        let Some(f) = parsed else {
            return Err(FileError { errors });
        };
        errors.extend(f.semantic_errors());
        if errors.is_empty() {
            // Node-placement checks need the discretisation.
            if let Err(e) = f.to_model() {
                errors.extend(e.errors);
            }
        }
        if errors.is_empty() {
            Ok(f)
        } else {
            Err(FileError { errors })
        }
    }

    /// Reads and validates a file.
    pub fn load(path: &std::path::Path) -> Result<Self, FileError> {
        let text = std::fs::read_to_string(path).map_err(|e| FileError {
            errors: vec![format!("{}: {e}", path.display())],
        })?;
        Self::parse_str(&text)
    }

    fn semantic_errors(&self) -> Vec<String> {
        let mut e = Vec::new();
        if !["clamped-free", "free-free"].contains(&self.boundary.kind.as_str()) {
            e.push(format!(
                "boundary.type: expected \"clamped-free\" or \"free-free\", got \"{}\"",
                self.boundary.kind
            ));
        }
        finite3(&mut e, "gravity_i_m_s2".into(), &self.gravity_i_m_s2);
        finite3(
            &mut e,
            "boundary.root_position_i_m".into(),
            &self.boundary.root_position_i_m,
        );
        let a1 = Vector3::from(self.boundary.root_axis1_i);
        let a3 = Vector3::from(self.boundary.root_axis3_i);
        if a1.norm() < 1e-12 || !a1.norm().is_finite() {
            e.push("boundary.root_axis1_i: must be a non-zero vector".into());
        }
        if a3.norm() < 1e-12 || !a3.norm().is_finite() {
            e.push("boundary.root_axis3_i: must be a non-zero vector".into());
        } else if a1.norm() > 1e-12 && (a1.normalize().dot(&a3.normalize())).abs() > 1e-6 {
            e.push("boundary.root_axis3_i: must be perpendicular to root_axis1_i".into());
        }
        if self.sections.is_empty() {
            e.push("sections: at least one section is required".into());
        }
        for (i, s) in self.sections.iter().enumerate() {
            let p = |k: &str| format!("sections[{i}].{k}");
            if self.sections[..i].iter().any(|o| o.name == s.name) {
                e.push(format!(
                    "{}: duplicate section name \"{}\"",
                    p("name"),
                    s.name
                ));
            }
            positive(&mut e, p("mass_per_length_kg_m"), s.mass_per_length_kg_m);
            for (j, v) in s.inertia_per_length_kg_m.iter().enumerate() {
                non_negative(&mut e, format!("{}[{j}]", p("inertia_per_length_kg_m")), *v);
            }
            finite3(&mut e, p("cg_offset_b_m"), &s.cg_offset_b_m);
            positive(
                &mut e,
                p("torsional_stiffness_n_m2"),
                s.torsional_stiffness_n_m2,
            );
            positive(
                &mut e,
                p("flat_bending_stiffness_n_m2"),
                s.flat_bending_stiffness_n_m2,
            );
            positive(
                &mut e,
                p("edgewise_bending_stiffness_n_m2"),
                s.edgewise_bending_stiffness_n_m2,
            );
            for (k, v) in [
                ("axial_stiffness_n", s.axial_stiffness_n),
                ("shear_stiffness_2_n", s.shear_stiffness_2_n),
                ("shear_stiffness_3_n", s.shear_stiffness_3_n),
            ] {
                if let Some(x) = v {
                    positive(&mut e, p(k), x);
                }
            }
        }
        if self.segments.is_empty() {
            e.push("segments: at least one segment is required".into());
        }
        for (i, s) in self.segments.iter().enumerate() {
            let p = |k: &str| format!("segments[{i}].{k}");
            positive(&mut e, p("length_m"), s.length_m);
            if s.elements == 0 {
                e.push(format!("{}: must be at least 1", p("elements")));
            }
            if !self.sections.iter().any(|x| x.name == s.section) {
                e.push(format!(
                    "{}: no section named \"{}\"",
                    p("section"),
                    s.section
                ));
            }
            for (k, v) in [
                ("dihedral_rad", s.dihedral_rad),
                ("sweep_rad", s.sweep_rad),
                ("kink_twist_rad", s.kink_twist_rad),
            ] {
                if !(v.is_finite() && v.abs() < std::f64::consts::PI) {
                    e.push(format!(
                        "{}: must be finite and below pi in magnitude",
                        p(k)
                    ));
                }
            }
            finite3(
                &mut e,
                p("twist_rate_rad_m / curvature_*"),
                &[s.twist_rate_rad_m, s.curvature_2_1_m, s.curvature_3_1_m],
            );
            let kmag =
                Vector3::new(s.twist_rate_rad_m, s.curvature_2_1_m, s.curvature_3_1_m).norm();
            if s.elements > 0 && kmag * s.length_m / s.elements as f64 > 1.0 {
                e.push(format!(
                    "{}: initial curvature turns more than 1 rad per element; use more elements",
                    p("elements")
                ));
            }
            positive(&mut e, p("chord_m"), s.chord_m);
            let f = s.reference_axis_chord_fraction;
            if !(0.0..=1.0).contains(&f) {
                e.push(format!(
                    "{}: must be in [0, 1], got {f}",
                    p("reference_axis_chord_fraction")
                ));
            }
        }
        for (i, m) in self.lumped_masses.iter().enumerate() {
            let p = |k: &str| format!("lumped_masses[{i}].{k}");
            non_negative(&mut e, p("s_m"), m.s_m);
            non_negative(&mut e, p("mass_kg"), m.mass_kg);
            finite3(&mut e, p("offset_b_m"), &m.offset_b_m);
            for (j, v) in m.inertia_b_kg_m2.iter().enumerate() {
                non_negative(&mut e, format!("{}[{j}]", p("inertia_b_kg_m2")), *v);
            }
            match (m.change_time_s, m.mass_after_kg) {
                (Some(t), Some(ma)) => {
                    non_negative(&mut e, p("change_time_s"), t);
                    non_negative(&mut e, p("mass_after_kg"), ma);
                }
                (None, None) => {}
                _ => e.push(format!(
                    "{}: change_time_s and mass_after_kg must be given together",
                    p("change_time_s")
                )),
            }
        }
        for (i, l) in self.point_loads.iter().enumerate() {
            let p = |k: &str| format!("point_loads[{i}].{k}");
            non_negative(&mut e, p("s_m"), l.s_m);
            finite3(&mut e, p("force_i_n"), &l.force_i_n);
            finite3(&mut e, p("moment_i_n_m"), &l.moment_i_n_m);
            finite3(&mut e, p("force_b_n"), &l.force_b_n);
            finite3(&mut e, p("moment_b_n_m"), &l.moment_b_n_m);
        }
        if self.statics.load_steps == 0 {
            e.push("static.load_steps: must be at least 1".into());
        }
        if self.statics.max_iterations == 0 {
            e.push("static.max_iterations: must be at least 1".into());
        }
        positive(&mut e, "static.tolerance".into(), self.statics.tolerance);
        if !["undeformed", "static"].contains(&self.modes.about.as_str()) {
            e.push(format!(
                "modes.about: expected \"undeformed\" or \"static\", got \"{}\"",
                self.modes.about
            ));
        }
        if self.modes.count == 0 {
            e.push("modes.count: must be at least 1".into());
        }
        if let Some(s) = &self.simulate {
            positive(&mut e, "simulate.duration_s".into(), s.duration_s);
            positive(&mut e, "simulate.time_step_s".into(), s.time_step_s);
            if s.output_every == 0 {
                e.push("simulate.output_every: must be at least 1".into());
            }
            if !["undeformed", "static"].contains(&s.start_from.as_str()) {
                e.push(format!(
                    "simulate.start_from: expected \"undeformed\" or \"static\", got \"{}\"",
                    s.start_from
                ));
            }
            finite3(
                &mut e,
                "simulate.initial_velocity_i_m_s".into(),
                &s.initial_velocity_i_m_s,
            );
            finite3(
                &mut e,
                "simulate.initial_angular_velocity_i_rad_s".into(),
                &s.initial_angular_velocity_i_rad_s,
            );
        }
        e
    }

    /// Builds the beam model (assumes the file passed validation; node placement is checked here).
    pub fn to_model(&self) -> Result<BeamModel, FileError> {
        let mut errors = Vec::new();
        let mut segments = Vec::new();
        for s in &self.segments {
            let Some(sec) = self.sections.iter().find(|x| x.name == s.section) else {
                continue;
            };
            let section = Section {
                mass_per_length_kg_m: sec.mass_per_length_kg_m,
                cg_offset_b_m: Vector3::new(0.0, sec.cg_offset_b_m[0], sec.cg_offset_b_m[1]),
                inertia_per_length_kg_m: Vector3::from(sec.inertia_per_length_kg_m),
                stiffness_n_m2: Vector3::new(
                    sec.torsional_stiffness_n_m2,
                    sec.flat_bending_stiffness_n_m2,
                    sec.edgewise_bending_stiffness_n_m2,
                ),
                axial_shear_n: [
                    sec.axial_stiffness_n,
                    sec.shear_stiffness_2_n,
                    sec.shear_stiffness_3_n,
                ],
            };
            segments.push(Segment {
                length_m: s.length_m,
                elements: s.elements,
                section,
                initial_curvature_b_1_m: Vector3::new(
                    s.twist_rate_rad_m,
                    s.curvature_2_1_m,
                    s.curvature_3_1_m,
                ),
                kink: kink_rotation(s.dihedral_rad, s.sweep_rad, s.kink_twist_rad),
                chord_m: s.chord_m,
                reference_axis_chord_fraction: s.reference_axis_chord_fraction,
            });
        }
        let a1 = Vector3::from(self.boundary.root_axis1_i).normalize();
        let a3 = Vector3::from(self.boundary.root_axis3_i).normalize();
        let a2 = a3.cross(&a1);
        let c_bi = Matrix3::from_rows(&[a1.transpose(), a2.transpose(), a3.transpose()]);
        let boundary = if self.boundary.kind == "free-free" {
            Boundary::FreeFree
        } else {
            Boundary::ClampedFree
        };
        let mut model = BeamModel::new(
            segments,
            boundary,
            Vector3::from(self.boundary.root_position_i_m),
            so3::orthonormalize(&c_bi),
        );
        model.gravity_i_m_s2 = Vector3::from(self.gravity_i_m_s2);
        let tol = 1e-6 * model.length_m();
        for (i, m) in self.lumped_masses.iter().enumerate() {
            let (node, d) = model.nearest_node(m.s_m);
            if d > tol {
                errors.push(format!(
                    "lumped_masses[{i}].s_m: {} m is not at a node (nearest node at {} m)",
                    m.s_m, model.node_s_m[node]
                ));
            }
            model.lumped_masses.push(LumpedMass {
                node,
                mass_kg: m.mass_kg,
                offset_b_m: Vector3::from(m.offset_b_m),
                inertia_b_kg_m2: Vector3::from(m.inertia_b_kg_m2),
                change: m.change_time_s.zip(m.mass_after_kg),
            });
        }
        for (i, l) in self.point_loads.iter().enumerate() {
            let (node, d) = model.nearest_node(l.s_m);
            if d > tol {
                errors.push(format!(
                    "point_loads[{i}].s_m: {} m is not at a node (nearest node at {} m)",
                    l.s_m, model.node_s_m[node]
                ));
            }
            model.point_loads.push(PointLoad {
                node,
                force_i_n: Vector3::from(l.force_i_n),
                moment_i_n_m: Vector3::from(l.moment_i_n_m),
                force_b_n: Vector3::from(l.force_b_n),
                moment_b_n_m: Vector3::from(l.moment_b_n_m),
            });
        }
        if errors.is_empty() {
            Ok(model)
        } else {
            Err(FileError { errors })
        }
    }

    /// Static solver settings from `[static]`.
    pub fn static_settings(&self) -> StaticSettings {
        StaticSettings {
            load_steps: self.statics.load_steps,
            max_iterations: self.statics.max_iterations,
            tolerance: self.statics.tolerance,
        }
    }
}

/// Kink rotation `c_start,prev_end`: dihedral (tilt towards +3, i.e. rotation about 2 by
/// −dihedral), then sweep (tilt towards −2, rotation about 3 by −sweep... applied in the tilted
/// frame), then twist about the new axis 1.
pub fn kink_rotation(dihedral_rad: f64, sweep_rad: f64, twist_rad: f64) -> Matrix3<f64> {
    // Frame matrices map old components to new: c_new,old = R^T for an active rotation R.
    let r = so3::exp(&Vector3::new(0.0, -dihedral_rad, 0.0))
        * so3::exp(&Vector3::new(0.0, 0.0, -sweep_rad))
        * so3::exp(&Vector3::new(twist_rad, 0.0, 0.0));
    r.transpose()
}
