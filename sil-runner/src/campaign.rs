//! `sil-runner campaign FILE [--out DIR] [--jobs N]`: a matrix of scenario runs, each flown by its
//! own child process (`sil-runner run …`, the current executable re-executed), at most `--jobs`
//! at a time, with one table of outcomes (`outcomes.csv`, `outcomes.md`) read from every run's
//! `summary.json` and compared with the expected outcomes written in the campaign file.
//!
//! The campaign file is parsed strictly ([`sil_plant::strict_toml`]): unknown keys, type errors
//! and bad values are all reported with their key paths, and every referenced scenario is loaded
//! and validated (with its overrides applied) before anything runs. Schema: `docs/campaigns.md`.
//!
//! Overrides are a small typed set. `end_time_s`, `mode`, `plant` and `precision` go to the
//! child's command line (absent: the child flies the scenario's own `mode` and `plant`);
//! `payload_kg`, `structure`, `circle_radius_m` and `initial_position_i_m` change the scenario
//! itself, so the campaign writes the derived scenario into the run's directory
//! (`DIR/NAME/NAME.toml`, re-validated) and flies that file: every run can be repeated by hand
//! with the command printed in `DIR/NAME/command.txt`.
//!
//! Exit codes: 0 every run ended as expected; 1 a run failed unexpectedly (no summary, process
//! killed or crashed, or an outcome other than `completed`/`saturated` that was not expected);
//! 2 bad campaign file or output directory; 3 every run ended normally but at least one expected
//! outcome did not match.

use crate::run::plant_identity;
use crate::scenario::{Mode, PlantKind, Scenario, Structure};
use serde::Deserialize;
use serde_json::Value;
use sil_plant::strict_toml::{self, FieldError, FileErrors, Validate, Validator};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Arguments of `sil-runner campaign`.
#[derive(clap::Args, Debug)]
pub struct CampaignArgs {
    /// Campaign file (TOML).
    pub file: PathBuf,
    /// Output directory (default `runs/campaigns/<campaign file stem>`); each run writes into
    /// `DIR/<run name>/`, the outcome table into `DIR/outcomes.{csv,md}`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Runs in parallel (default: the number of available cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Fly only the runs whose name contains one of these strings (repeatable).
    #[arg(long)]
    pub only: Vec<String>,
}

// ---------------------------------------------------------------------------------------------
// File schema
// ---------------------------------------------------------------------------------------------

/// Controller precision passed to the child (`--precision`).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum CampaignPrecision {
    /// `--precision f32`.
    F32,
    /// `--precision f64`.
    F64,
}

impl CampaignPrecision {
    fn arg(self) -> &'static str {
        match self {
            Self::F32 => "f32",
            Self::F64 => "f64",
        }
    }
}

/// An outcome named in an expectation (the `outcome` key of `summary.json`).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ExpectedOutcome {
    /// Reached the end time.
    Completed,
    /// Stopped by `stop_when_centre_thrust_zero` (the paper's yaw-saturation cases).
    Saturated,
    /// Non-finite state or an error limit exceeded.
    Diverged,
    /// A process of the run failed (fault-injection campaigns expect it).
    ProcessFailed,
}

/// The `outcome` of an expectation: one outcome name, or a list of acceptable ones
/// (`outcome = "completed"`, `outcome = ["saturated", "diverged"]`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutcomeSet(pub Vec<ExpectedOutcome>);

impl OutcomeSet {
    /// Whether `name` (a `summary.json` outcome) is one of the set.
    pub fn contains(&self, name: &str) -> bool {
        self.0.iter().any(|o| o.name() == name)
    }

    /// `saturated` or `saturated or diverged`.
    pub fn describe(&self) -> String {
        self.0
            .iter()
            .map(|o| o.name())
            .collect::<Vec<_>>()
            .join(" or ")
    }
}

impl<'de> Deserialize<'de> for OutcomeSet {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = OutcomeSet;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an outcome name or a non-empty list of outcome names")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<OutcomeSet, E> {
                let one =
                    ExpectedOutcome::deserialize(serde::de::value::StrDeserializer::<E>::new(v))?;
                Ok(OutcomeSet(vec![one]))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<OutcomeSet, A::Error> {
                let mut v = Vec::new();
                while let Some(o) = seq.next_element::<ExpectedOutcome>()? {
                    v.push(o);
                }
                if v.is_empty() {
                    return Err(serde::de::Error::invalid_length(0, &self));
                }
                Ok(OutcomeSet(v))
            }
        }
        d.deserialize_any(V)
    }
}

impl ExpectedOutcome {
    fn name(self) -> &'static str {
        match self {
            Self::Completed => "completed",
            Self::Saturated => "saturated",
            Self::Diverged => "diverged",
            Self::ProcessFailed => "process_failed",
        }
    }
}

/// Shape check of a payload-drop transient on `altitude_error_m` of `truth.csv` (paper Fig. 12:
/// altitude first rises, then dips below the command, then returns).
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct RiseDipReturn {
    /// Start of the window: the event time (s).
    pub after_s: f64,
    /// The peak of h − h_c after `after_s` must reach at least this (m).
    pub min_rise_m: f64,
    /// After the peak, h − h_c must fall below −`min_dip_fraction` × peak.
    pub min_dip_fraction: f64,
    /// |h − h_c| at the end must be within this (m).
    pub final_within_m: f64,
}

/// Expected outcome of a run; every key is optional and each one present is one check.
#[derive(Clone, Debug, Deserialize, PartialEq, Default)]
pub struct Expect {
    /// `summary.json` `outcome`: one name, or a list of acceptable ones.
    pub outcome: Option<OutcomeSet>,
    /// Whether `yaw_saturation_time_s` is set (the controller flagged YAW_SATURATED).
    pub yaw_saturated: Option<bool>,
    /// |`final_altitude_error_m`| ≤ this (m).
    pub final_altitude_error_within_m: Option<f64>,
    /// |`final_delta_r_m`| ≤ this (m; circles).
    pub final_delta_r_within_m: Option<f64>,
    /// `max_abs_delta_r_after_s.value_m` ≤ this (m; circles, second half of the run).
    pub max_abs_delta_r_after_within_m: Option<f64>,
    /// [lo, hi] (s): the altitude time constant measured from `truth.csv` (first time
    /// |h − h_c| ≤ e⁻¹ |h − h_c|(0)) lies in this range (paper: L_h / V_c = 100 s).
    pub altitude_time_constant_s: Option<[f64; 2]>,
    /// Payload-drop transient shape.
    pub rise_dip_return: Option<RiseDipReturn>,
    /// This run's max |h − h_c| is larger than the named run's (the larger drop gives the larger
    /// transient).
    pub transient_larger_than: Option<String>,
    /// `deadline_misses` ≤ this (realtime timing runs: 0).
    pub deadline_misses_at_most: Option<u64>,
    /// `controller_step_us.p99` ≤ this (µs; the realtime budget, 1 % of the control period:
    /// 500 at 20 Hz, docs/timing.md).
    pub controller_p99_within_us: Option<f64>,
    /// Why this project's result may differ from the expectation (e.g. the paper's outcome that
    /// our wing does not reproduce, and where that is explained). No check of its own: it is
    /// printed with the checks, in `outcomes.md` and on the console, when a check fails, and it
    /// is the `note` column of `outcomes.csv`.
    pub note: Option<String>,
}

/// Settings that apply to every run unless the run sets them.
#[derive(Clone, Debug, Deserialize, PartialEq, Default)]
pub struct Defaults {
    /// Pacing mode (default: each scenario's `mode`).
    pub mode: Option<Mode>,
    /// Plant (`--plant`; default: each scenario's `plant`).
    pub plant: Option<PlantKind>,
    /// Controller precision (default: the runner's, f32).
    pub precision: Option<CampaignPrecision>,
    /// Write the plots (default true).
    pub plots: Option<bool>,
    /// Simulated end time for every run (s; default: each scenario's).
    pub end_time_s: Option<f64>,
    /// Wall-clock guard per run (s): the child gets SIGTERM after this and SIGKILL 10 s later
    /// (default 3600). It only guards against a hung process; it decides nothing about the
    /// simulation.
    pub timeout_s: Option<f64>,
}

/// One `[[run]]`: a scenario file with optional overrides.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct RunEntry {
    /// Run name (directory name; default: the scenario's file stem).
    pub name: Option<String>,
    /// Scenario file, relative to the campaign file.
    pub scenario: String,
    /// Simulated end time (s; `--end-time-s`).
    pub end_time_s: Option<f64>,
    /// Initial payload (kg; events are not changed).
    pub payload_kg: Option<f64>,
    /// Structural model.
    pub structure: Option<Structure>,
    /// Circle radius R (m): the path becomes the circle of radius R centred at (R, 0), through
    /// the origin, like every paper circle. The scenario's path must be a circle.
    pub circle_radius_m: Option<f64>,
    /// Initial root position (m, inertial).
    pub initial_position_i_m: Option<[f64; 3]>,
    /// Pacing mode.
    pub mode: Option<Mode>,
    /// Plant (`--plant`).
    pub plant: Option<PlantKind>,
    /// Controller precision.
    pub precision: Option<CampaignPrecision>,
    /// Write the plots.
    pub plots: Option<bool>,
    /// Expected outcome.
    #[serde(default)]
    pub expect: Expect,
}

/// One `[[matrix]]`: the Cartesian product of scenario files and override values.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct MatrixEntry {
    /// Name template; `{scenario}` and `{<override key>}` are replaced by the values (default:
    /// `{scenario}` followed by every axis value, joined by `-`).
    pub name: Option<String>,
    /// Scenario files, relative to the campaign file.
    pub scenarios: Vec<String>,
    /// End-time axis (s).
    pub end_time_s: Option<Vec<f64>>,
    /// Payload axis (kg).
    pub payload_kg: Option<Vec<f64>>,
    /// Structure axis.
    pub structure: Option<Vec<Structure>>,
    /// Circle-radius axis (m; see [`RunEntry::circle_radius_m`]).
    pub circle_radius_m: Option<Vec<f64>>,
    /// Initial-position axis (m).
    pub initial_position_i_m: Option<Vec<[f64; 3]>>,
    /// Plant axis (`--plant`; one value = every run of the matrix on that plant).
    pub plant: Option<Vec<PlantKind>>,
    /// Pacing mode of every run of the matrix.
    pub mode: Option<Mode>,
    /// Controller precision of every run of the matrix.
    pub precision: Option<CampaignPrecision>,
    /// Plots for every run of the matrix.
    pub plots: Option<bool>,
    /// Expected outcome of every run of the matrix.
    #[serde(default)]
    pub expect: Expect,
}

/// A campaign file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct CampaignFile {
    /// One-line description (heads the Markdown table).
    pub title: String,
    /// Settings for every run.
    #[serde(default)]
    pub defaults: Defaults,
    /// Single runs.
    #[serde(default)]
    pub run: Vec<RunEntry>,
    /// Matrices.
    #[serde(default)]
    pub matrix: Vec<MatrixEntry>,
}

fn check_expect(v: &mut Validator, p: &str, e: &Expect) {
    for (key, x) in [
        (
            "final_altitude_error_within_m",
            e.final_altitude_error_within_m,
        ),
        ("final_delta_r_within_m", e.final_delta_r_within_m),
        ("controller_p99_within_us", e.controller_p99_within_us),
        (
            "max_abs_delta_r_after_within_m",
            e.max_abs_delta_r_after_within_m,
        ),
    ] {
        if let Some(x) = x {
            v.positive(&format!("{p}.{key}"), x);
        }
    }
    if let Some([lo, hi]) = e.altitude_time_constant_s {
        let key = format!("{p}.altitude_time_constant_s");
        v.positive(&format!("{key}[0]"), lo);
        v.positive(&format!("{key}[1]"), hi);
        if lo.is_finite() && hi.is_finite() && lo >= hi {
            v.error(key, format!("needs lo < hi, got [{lo}, {hi}]"));
        }
    }
    if let Some(r) = &e.rise_dip_return {
        let q = format!("{p}.rise_dip_return");
        v.non_negative(&format!("{q}.after_s"), r.after_s);
        v.positive(&format!("{q}.min_rise_m"), r.min_rise_m);
        v.in_range(
            &format!("{q}.min_dip_fraction"),
            r.min_dip_fraction,
            0.0,
            1.0,
        );
        v.positive(&format!("{q}.final_within_m"), r.final_within_m);
    }
}

fn check_overrides(
    v: &mut Validator,
    p: &str,
    end: &[f64],
    payload: &[f64],
    radius: &[f64],
    pos: &[[f64; 3]],
) {
    for (k, x) in end.iter().enumerate() {
        v.positive(&format!("{p}.end_time_s[{k}]"), *x);
    }
    for (k, x) in payload.iter().enumerate() {
        v.in_range(&format!("{p}.payload_kg[{k}]"), *x, 0.0, 10_000.0);
    }
    for (k, x) in radius.iter().enumerate() {
        v.positive(&format!("{p}.circle_radius_m[{k}]"), *x);
    }
    for (k, x) in pos.iter().enumerate() {
        v.finite_all(&format!("{p}.initial_position_i_m[{k}]"), x);
    }
}

impl Validate for CampaignFile {
    fn validate(&self, v: &mut Validator) {
        if self.title.trim().is_empty() {
            v.error("title", "must not be empty");
        }
        if let Some(t) = self.defaults.end_time_s {
            v.positive("defaults.end_time_s", t);
        }
        if let Some(t) = self.defaults.timeout_s {
            v.positive("defaults.timeout_s", t);
        }
        if self.run.is_empty() && self.matrix.is_empty() {
            v.error("", "a campaign needs at least one [[run]] or [[matrix]]");
        }
        for (k, r) in self.run.iter().enumerate() {
            let p = format!("run[{k}]");
            let s = |x: Option<f64>| x.into_iter().collect::<Vec<_>>();
            check_overrides(
                v,
                &p,
                &s(r.end_time_s),
                &s(r.payload_kg),
                &s(r.circle_radius_m),
                &r.initial_position_i_m.into_iter().collect::<Vec<_>>(),
            );
            check_expect(v, &format!("{p}.expect"), &r.expect);
        }
        for (k, m) in self.matrix.iter().enumerate() {
            let p = format!("matrix[{k}]");
            if m.scenarios.is_empty() {
                v.error(format!("{p}.scenarios"), "must list at least one scenario");
            }
            let empty_axis = [
                ("end_time_s", m.end_time_s.as_ref().map(Vec::len)),
                ("payload_kg", m.payload_kg.as_ref().map(Vec::len)),
                ("structure", m.structure.as_ref().map(Vec::len)),
                ("circle_radius_m", m.circle_radius_m.as_ref().map(Vec::len)),
                (
                    "initial_position_i_m",
                    m.initial_position_i_m.as_ref().map(Vec::len),
                ),
                ("plant", m.plant.as_ref().map(Vec::len)),
            ];
            for (key, n) in empty_axis {
                if n == Some(0) {
                    v.error(format!("{p}.{key}"), "an axis needs at least one value");
                }
            }
            check_overrides(
                v,
                &p,
                m.end_time_s.as_deref().unwrap_or(&[]),
                m.payload_kg.as_deref().unwrap_or(&[]),
                m.circle_radius_m.as_deref().unwrap_or(&[]),
                m.initial_position_i_m.as_deref().unwrap_or(&[]),
            );
            check_expect(v, &format!("{p}.expect"), &m.expect);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Expansion into jobs
// ---------------------------------------------------------------------------------------------

/// The overrides that change the scenario file itself.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ScenarioOverrides {
    /// Initial payload (kg).
    pub payload_kg: Option<f64>,
    /// Structural model.
    pub structure: Option<Structure>,
    /// Circle radius, centre (R, 0) (m).
    pub circle_radius_m: Option<f64>,
    /// Initial root position (m).
    pub initial_position_i_m: Option<[f64; 3]>,
}

impl ScenarioOverrides {
    fn is_empty(&self) -> bool {
        *self == Self::default()
    }

    /// `payload_kg = 181.4, circle_radius_m = 3048` (the overrides that are set).
    pub fn describe(&self) -> String {
        let mut v = Vec::new();
        if let Some(m) = self.payload_kg {
            v.push(format!("payload_kg = {m}"));
        }
        if let Some(s) = self.structure {
            v.push(format!("structure = {}", structure_name(s)));
        }
        if let Some(r) = self.circle_radius_m {
            v.push(format!("circle_radius_m = {r} (centre ({r}, 0))"));
        }
        if let Some(p) = self.initial_position_i_m {
            v.push(format!("initial_position_i_m = {p:?}"));
        }
        v.join(", ")
    }
}

/// One run of a campaign, fully resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// Run name (unique in the campaign; the run's directory name).
    pub name: String,
    /// Key path of the entry that produced it (`run[2]`, `matrix[0]`), for messages.
    pub origin: String,
    /// The scenario file as resolved (relative to the working directory or absolute).
    pub scenario: PathBuf,
    /// Scenario-level overrides.
    pub overrides: ScenarioOverrides,
    /// `--end-time-s`.
    pub end_time_s: Option<f64>,
    /// `--mode`.
    pub mode: Option<Mode>,
    /// `--plant` (`None`: the scenario's own `plant`).
    pub plant: Option<PlantKind>,
    /// The plant this run is configured to fly, as `summary.json` names it (`plant` of
    /// [`plant_identity`] for the effective plant and structure); the outcome table falls back
    /// to it when the run wrote no summary. Empty when the scenario could not be loaded.
    pub plant_configured: String,
    /// The pacing mode this run is configured to fly (`mode`, else the scenario's), as
    /// `summary.json` names it; the table's fallback like `plant_configured`.
    pub mode_configured: String,
    /// `--precision`.
    pub precision: Option<CampaignPrecision>,
    /// Plots on.
    pub plots: bool,
    /// Wall-clock guard (s).
    pub timeout_s: f64,
    /// Expected outcome.
    pub expect: Expect,
}

/// A loaded campaign: its title and its jobs, in file order (`[[run]]` first, then matrices).
#[derive(Clone, Debug, PartialEq)]
pub struct Campaign {
    /// Title.
    pub title: String,
    /// The runs.
    pub jobs: Vec<Job>,
}

fn stem(path: &str) -> String {
    Path::new(path)
        .file_stem()
        .map_or_else(|| path.to_string(), |s| s.to_string_lossy().into_owned())
}

fn structure_name(s: Structure) -> &'static str {
    match s {
        Structure::Flexible => "flexible",
        Structure::Deformed => "deformed",
    }
}

/// Short text of a number for run names: `6096`, `45.35`.
fn num_name(x: f64) -> String {
    format!("{x}")
}

fn valid_name(n: &str) -> bool {
    !n.is_empty()
        && n != "."
        && n != ".."
        && n.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

/// Parse `text` (the campaign file at `path`) and resolve its runs; scenario paths are taken
/// relative to the campaign file's directory. Every scenario is loaded and validated with its
/// overrides applied.
pub fn parse_campaign(text: &str, path: &Path) -> Result<Campaign, FileErrors> {
    let file_name = path.display().to_string();
    let f: CampaignFile = strict_toml::parse_str(text, &file_name)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let timeout_s = f.defaults.timeout_s.unwrap_or(3600.0);
    let plots_default = f.defaults.plots.unwrap_or(true);
    let mut jobs = Vec::new();
    let mut errors: Vec<FieldError> = Vec::new();
    let mut err = |path: String, message: String| errors.push(FieldError { path, message });

    for (k, r) in f.run.iter().enumerate() {
        jobs.push(Job {
            name: r.name.clone().unwrap_or_else(|| stem(&r.scenario)),
            origin: format!("run[{k}]"),
            scenario: base.join(&r.scenario),
            overrides: ScenarioOverrides {
                payload_kg: r.payload_kg,
                structure: r.structure,
                circle_radius_m: r.circle_radius_m,
                initial_position_i_m: r.initial_position_i_m,
            },
            end_time_s: r.end_time_s.or(f.defaults.end_time_s),
            mode: r.mode.or(f.defaults.mode),
            plant: r.plant.or(f.defaults.plant),
            plant_configured: String::new(),
            mode_configured: String::new(),
            precision: r.precision.or(f.defaults.precision),
            plots: r.plots.unwrap_or(plots_default),
            timeout_s,
            expect: r.expect.clone(),
        });
    }
    for (k, m) in f.matrix.iter().enumerate() {
        // Axes as (key, value names, setter) so the product is one loop.
        type Set = Box<dyn Fn(&mut Job)>;
        let mut axes: Vec<(&str, Vec<(String, Set)>)> = Vec::new();
        if let Some(xs) = &m.end_time_s {
            axes.push((
                "end_time_s",
                xs.iter()
                    .map(|&x| {
                        let s: Set = Box::new(move |j: &mut Job| j.end_time_s = Some(x));
                        (num_name(x), s)
                    })
                    .collect(),
            ));
        }
        if let Some(xs) = &m.payload_kg {
            axes.push((
                "payload_kg",
                xs.iter()
                    .map(|&x| {
                        let s: Set = Box::new(move |j: &mut Job| j.overrides.payload_kg = Some(x));
                        (num_name(x), s)
                    })
                    .collect(),
            ));
        }
        if let Some(xs) = &m.structure {
            axes.push((
                "structure",
                xs.iter()
                    .map(|&x| {
                        let s: Set = Box::new(move |j: &mut Job| j.overrides.structure = Some(x));
                        (structure_name(x).to_string(), s)
                    })
                    .collect(),
            ));
        }
        if let Some(xs) = &m.circle_radius_m {
            axes.push((
                "circle_radius_m",
                xs.iter()
                    .map(|&x| {
                        let s: Set =
                            Box::new(move |j: &mut Job| j.overrides.circle_radius_m = Some(x));
                        (num_name(x), s)
                    })
                    .collect(),
            ));
        }
        if let Some(xs) = &m.initial_position_i_m {
            axes.push((
                "initial_position_i_m",
                xs.iter()
                    .map(|&x| {
                        let s: Set =
                            Box::new(move |j: &mut Job| j.overrides.initial_position_i_m = Some(x));
                        (format!("{}_{}_{}", x[0], x[1], x[2]), s)
                    })
                    .collect(),
            ));
        }
        if let Some(xs) = &m.plant {
            axes.push((
                "plant",
                xs.iter()
                    .map(|&x| {
                        let s: Set = Box::new(move |j: &mut Job| j.plant = Some(x));
                        (x.key().to_string(), s)
                    })
                    .collect(),
            ));
        }
        if let Some(t) = &m.name {
            let mut rest = t.as_str();
            while let Some(open) = rest.find('{') {
                let Some(close) = rest[open..].find('}') else {
                    err(
                        format!("matrix[{k}].name"),
                        "unclosed `{` in the template".into(),
                    );
                    break;
                };
                let key = &rest[open + 1..open + close];
                if key != "scenario" && !axes.iter().any(|(a, _)| *a == key) {
                    err(
                        format!("matrix[{k}].name"),
                        format!("`{{{key}}}` is not `{{scenario}}` or an axis of this matrix"),
                    );
                }
                rest = &rest[open + close + 1..];
            }
        }
        // Mixed-radix counter over the scenario list and every axis.
        let mut sizes = vec![m.scenarios.len()];
        sizes.extend(axes.iter().map(|(_, v)| v.len()));
        let total: usize = sizes.iter().product();
        for flat in 0..total {
            let mut idx = Vec::with_capacity(sizes.len());
            let mut rem = flat;
            for &n in sizes.iter().rev() {
                idx.push(rem % n);
                rem /= n;
            }
            idx.reverse();
            let scen = &m.scenarios[idx[0]];
            let mut job = Job {
                name: String::new(),
                origin: format!("matrix[{k}]"),
                scenario: base.join(scen),
                overrides: ScenarioOverrides::default(),
                end_time_s: f.defaults.end_time_s,
                mode: m.mode.or(f.defaults.mode),
                plant: f.defaults.plant,
                plant_configured: String::new(),
                mode_configured: String::new(),
                precision: m.precision.or(f.defaults.precision),
                plots: m.plots.unwrap_or(plots_default),
                timeout_s,
                expect: m.expect.clone(),
            };
            let mut name = match &m.name {
                Some(t) => t.replace("{scenario}", &stem(scen)),
                None => stem(scen),
            };
            for ((key, values), &i) in axes.iter().zip(&idx[1..]) {
                let (vname, set) = &values[i];
                set(&mut job);
                match &m.name {
                    Some(_) => name = name.replace(&format!("{{{key}}}"), vname),
                    None => {
                        name.push('-');
                        name.push_str(vname);
                    }
                }
            }
            job.name = name;
            jobs.push(job);
        }
    }

    let mut seen = std::collections::HashSet::new();
    let names: Vec<String> = jobs.iter().map(|j| j.name.clone()).collect();
    for j in &mut jobs {
        if !valid_name(&j.name) {
            err(
                format!("{}.name", j.origin),
                format!(
                    "run name \"{}\" must be letters, digits, `-`, `_`, `.` (it is a directory)",
                    j.name
                ),
            );
        }
        if !seen.insert(j.name.clone()) {
            err(
                format!("{}.name", j.origin),
                format!("duplicate run name \"{}\"", j.name),
            );
        }
        if let Some(other) = &j.expect.transient_larger_than
            && !names.contains(other)
        {
            err(
                format!("{}.expect.transient_larger_than", j.origin),
                format!("no run named \"{other}\" in this campaign"),
            );
        }
        match Scenario::load(&j.scenario) {
            Err(e) => err(
                format!("{}.scenario", j.origin),
                format!("{} ({}): {}", j.scenario.display(), j.name, flat(&e)),
            ),
            Ok(s) => {
                let structure = j.overrides.structure.unwrap_or(s.structure);
                j.plant_configured = plant_identity(j.plant.unwrap_or(s.plant), structure)
                    .0
                    .to_string();
                j.mode_configured = j.mode.map_or(s.mode.key(), Mode::key).to_string();
                if !j.overrides.is_empty()
                    && let Err(m) = derived_scenario_text(&j.scenario, &j.overrides)
                {
                    err(format!("{}.scenario", j.origin), format!("{}: {m}", j.name));
                }
            }
        }
    }
    if errors.is_empty() {
        Ok(Campaign {
            title: f.title,
            jobs,
        })
    } else {
        Err(FileErrors {
            file: file_name,
            errors,
        })
    }
}

/// Load a campaign file (see [`parse_campaign`]).
pub fn load_campaign(path: &Path) -> Result<Campaign, FileErrors> {
    let text = std::fs::read_to_string(path).map_err(|e| FileErrors {
        file: path.display().to_string(),
        errors: vec![FieldError {
            path: String::new(),
            message: format!("cannot read: {e}"),
        }],
    })?;
    parse_campaign(&text, path)
}

/// A file's errors on one line.
fn flat(e: &FileErrors) -> String {
    e.errors
        .iter()
        .map(|x| {
            if x.path.is_empty() {
                x.message.clone()
            } else {
                format!("{}: {}", x.path, x.message)
            }
        })
        .collect::<Vec<_>>()
        .join("; ")
}

// ---------------------------------------------------------------------------------------------
// Derived scenario files: the scenario's TOML as a JSON value tree, overrides set on the tree,
// written back as TOML (the subset scenario files use) and re-validated as a Scenario.
// ---------------------------------------------------------------------------------------------

/// Any TOML document as a value tree (no validation of its own).
#[derive(Deserialize)]
#[serde(transparent)]
struct RawDoc(Value);

impl Validate for RawDoc {
    fn validate(&self, _: &mut Validator) {}
}

/// The text of `scenario` with `ov` applied, validated as a scenario.
pub fn derived_scenario_text(scenario: &Path, ov: &ScenarioOverrides) -> Result<String, String> {
    let text = std::fs::read_to_string(scenario).map_err(|e| format!("cannot read: {e}"))?;
    let file = scenario.display().to_string();
    let RawDoc(mut doc) = strict_toml::parse_str(&text, &file).map_err(|e| flat(&e))?;
    let root = doc
        .as_object_mut()
        .ok_or_else(|| "not a TOML table".to_string())?;
    let num = |x: f64| serde_json::Number::from_f64(x).map(Value::Number);
    if let Some(m) = ov.payload_kg {
        root.insert("payload_kg".into(), num(m).ok_or("payload_kg not finite")?);
    }
    if let Some(s) = ov.structure {
        root.insert("structure".into(), Value::String(structure_name(s).into()));
    }
    if let Some(p) = ov.initial_position_i_m {
        let arr: Option<Vec<Value>> = p.iter().map(|&x| num(x)).collect();
        let init = root
            .entry("initial")
            .or_insert_with(|| Value::Object(serde_json::Map::new()));
        let init = init
            .as_object_mut()
            .ok_or("scenario key `initial` is not a table")?;
        init.insert(
            "position_i_m".into(),
            Value::Array(arr.ok_or("initial_position_i_m not finite")?),
        );
    }
    if let Some(r) = ov.circle_radius_m {
        let path = root
            .get_mut("mission")
            .and_then(|m| m.get_mut("path"))
            .and_then(Value::as_object_mut)
            .ok_or("scenario has no [mission.path]")?;
        if path.get("type").and_then(Value::as_str) != Some("circle") {
            return Err(
                "circle_radius_m needs a scenario whose mission.path.type is \"circle\"".into(),
            );
        }
        let rv = num(r).ok_or("circle_radius_m not finite")?;
        path.insert("radius_m".into(), rv.clone());
        path.insert(
            "centre_i_m".into(),
            Value::Array(vec![rv, Value::from(0.0)]),
        );
    }
    let what = ov.describe();
    if let Some(Value::String(t)) = root.get_mut("title") {
        // Plot titles and summaries then say what was really flown.
        *t = format!("{t} [campaign: {what}]");
    }
    let mut out = format!(
        "# Derived by `sil-runner campaign` from {file} with {what}.\n# Re-run by hand with the \
         command in command.txt next to this file.\n"
    );
    emit_table(&mut out, "", root)?;
    Scenario::parse(&out, &format!("{file} (with overrides)")).map_err(|e| flat(&e))?;
    Ok(out)
}

fn toml_key(k: &str) -> String {
    if !k.is_empty()
        && k.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        k.to_string()
    } else {
        toml_string(k)
    }
}

fn toml_string(s: &str) -> String {
    // JSON string escapes (\" \\ \n \t \uXXXX …) are all valid in a TOML basic string.
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

fn is_table_array(v: &Value) -> bool {
    matches!(v, Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_object))
}

fn inline(v: &Value) -> Result<String, String> {
    Ok(match v {
        Value::Null => return Err("null has no TOML form".into()),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => i.to_string(),
            // Debug keeps a decimal point or exponent, so the value stays a TOML float.
            (None, Some(x)) => format!("{x:?}"),
            _ => return Err(format!("number {n} has no TOML form")),
        },
        Value::String(s) => toml_string(s),
        Value::Array(a) => {
            let items: Result<Vec<_>, _> = a.iter().map(inline).collect();
            format!("[{}]", items?.join(", "))
        }
        Value::Object(m) => {
            let items: Result<Vec<_>, String> = m
                .iter()
                .map(|(k, x)| Ok(format!("{} = {}", toml_key(k), inline(x)?)))
                .collect();
            format!("{{ {} }}", items?.join(", "))
        }
    })
}

fn emit_table(
    out: &mut String,
    prefix: &str,
    m: &serde_json::Map<String, Value>,
) -> Result<(), String> {
    let join = |k: &str| {
        if prefix.is_empty() {
            toml_key(k)
        } else {
            format!("{prefix}.{}", toml_key(k))
        }
    };
    for (k, v) in m {
        if !v.is_object() && !is_table_array(v) {
            let _ = writeln!(out, "{} = {}", toml_key(k), inline(v)?);
        }
    }
    for (k, v) in m {
        if let Value::Object(sub) = v {
            let p = join(k);
            let _ = writeln!(out, "\n[{p}]");
            emit_table(out, &p, sub)?;
        }
    }
    for (k, v) in m {
        if let (true, Value::Array(items)) = (is_table_array(v), v) {
            let p = join(k);
            for item in items {
                let _ = writeln!(out, "\n[[{p}]]");
                if let Value::Object(sub) = item {
                    emit_table(out, &p, sub)?;
                }
            }
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Running
// ---------------------------------------------------------------------------------------------

/// What one child process left behind.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// The job.
    pub job: Job,
    /// The run's directory.
    pub dir: PathBuf,
    /// How the process ended (`exit 0`, `signal 9`, `stopped by the 3600 s wall-clock guard …`).
    pub exit: String,
    /// Wall time of the whole child process (s).
    pub process_wall_s: f64,
    /// Its `summary.json`, if it wrote one.
    pub summary: Option<Value>,
    /// Last lines of its stderr (for process failures).
    pub stderr_tail: String,
}

fn run_one(exe: &Path, job: &Job, out: &Path) -> RunResult {
    let dir = out.join(&job.name);
    let mut result = RunResult {
        job: job.clone(),
        dir: dir.clone(),
        exit: String::new(),
        process_wall_s: 0.0,
        summary: None,
        stderr_tail: String::new(),
    };
    if let Err(e) = std::fs::create_dir_all(&dir) {
        result.exit = format!("cannot create {}: {e}", dir.display());
        return result;
    }
    // A summary left by an earlier campaign must not be read as this run's.
    let summary_path = dir.join("summary.json");
    let _ = std::fs::remove_file(&summary_path);
    let scenario = if job.overrides.is_empty() {
        job.scenario.clone()
    } else {
        let p = dir.join(format!("{}.toml", job.name));
        let written = derived_scenario_text(&job.scenario, &job.overrides)
            .and_then(|t| std::fs::write(&p, t).map_err(|e| e.to_string()));
        if let Err(e) = written {
            result.exit = format!("derived scenario: {e}");
            return result;
        }
        p
    };
    let mut args: Vec<String> = vec![
        "run".into(),
        scenario.display().to_string(),
        "--out".into(),
        dir.display().to_string(),
    ];
    if let Some(m) = job.mode {
        args.extend(["--mode".into(), m.key().into()]);
    }
    if let Some(p) = job.plant {
        args.extend(["--plant".into(), p.key().into()]);
    }
    if let Some(t) = job.end_time_s {
        args.extend(["--end-time-s".into(), format!("{t}")]);
    }
    if let Some(p) = job.precision {
        args.extend(["--precision".into(), p.arg().into()]);
    }
    if !job.plots {
        args.push("--no-plots".into());
    }
    let _ = std::fs::write(
        dir.join("command.txt"),
        format!("{} {}\n", exe.display(), args.join(" ")),
    );
    let (stdout, stderr) = match (
        std::fs::File::create(dir.join("run.stdout.txt")),
        std::fs::File::create(dir.join("run.stderr.txt")),
    ) {
        (Ok(a), Ok(b)) => (Stdio::from(a), Stdio::from(b)),
        _ => (Stdio::null(), Stdio::null()),
    };
    let t0 = Instant::now();
    let child = Command::new(exe)
        .args(&args)
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(stderr)
        .spawn();
    let mut child = match child {
        Ok(c) => c,
        Err(e) => {
            result.exit = format!("spawn failed: {e}");
            return result;
        }
    };
    let timeout = Duration::from_secs_f64(job.timeout_s);
    let mut terminated_at: Option<Instant> = None;
    result.exit = loop {
        match child.try_wait() {
            Ok(Some(status)) => match terminated_at {
                None => break describe_status(status),
                Some(_) => {
                    break format!(
                        "stopped by the {} s wall-clock guard (SIGTERM; {})",
                        job.timeout_s,
                        describe_status(status)
                    );
                }
            },
            Ok(None) if terminated_at.is_none() && t0.elapsed() > timeout => {
                // SIGTERM first, so a runner with child processes of its own (lockstep,
                // realtime) can stop them and release its IPC resources; SIGKILL after a grace.
                let _ = Command::new("kill")
                    .args(["-TERM", &child.id().to_string()])
                    .stdout(Stdio::null())
                    .stderr(Stdio::null())
                    .status();
                terminated_at = Some(Instant::now());
            }
            Ok(None) if terminated_at.is_some_and(|t| t.elapsed() > TERM_GRACE) => {
                let _ = child.kill();
                let _ = child.wait();
                break format!(
                    "killed by the {} s wall-clock guard (SIGKILL {} s after SIGTERM)",
                    job.timeout_s,
                    TERM_GRACE.as_secs()
                );
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(20)),
            Err(e) => break format!("wait failed: {e}"),
        }
    };
    result.process_wall_s = t0.elapsed().as_secs_f64();
    result.summary = std::fs::read_to_string(&summary_path)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    if let Ok(t) = std::fs::read_to_string(dir.join("run.stderr.txt")) {
        let lines: Vec<&str> = t.lines().filter(|l| !l.trim().is_empty()).collect();
        result.stderr_tail = lines[lines.len().saturating_sub(3)..].join(" / ");
    }
    result
}

/// Time a child gets between SIGTERM and SIGKILL when the wall-clock guard fires.
const TERM_GRACE: Duration = Duration::from_secs(10);

fn describe_status(s: std::process::ExitStatus) -> String {
    if let Some(c) = s.code() {
        return format!("exit {c}");
    }
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(sig) = s.signal() {
            return format!("signal {sig}");
        }
    }
    "terminated".into()
}

/// Run every job of `campaign` with at most `jobs` children at a time, re-executing `exe`;
/// results come back in the campaign's order. `progress` is called as each run finishes.
pub fn run_jobs(
    exe: &Path,
    campaign: &Campaign,
    out: &Path,
    jobs: usize,
    mut progress: impl FnMut(&RunResult, usize, usize),
) -> Vec<RunResult> {
    let n = campaign.jobs.len();
    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel::<(usize, RunResult)>();
    let mut results: Vec<Option<RunResult>> = vec![None; n];
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, n.max(1)) {
            let tx = tx.clone();
            let next = &next;
            scope.spawn(move || {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(job) = campaign.jobs.get(i) else {
                        break;
                    };
                    if tx.send((i, run_one(exe, job, out))).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for (done, (i, r)) in rx.iter().enumerate() {
            progress(&r, done + 1, n);
            results[i] = Some(r);
        }
    });
    results.into_iter().flatten().collect()
}

// ---------------------------------------------------------------------------------------------
// Evaluation
// ---------------------------------------------------------------------------------------------

/// One expectation check.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckResult {
    /// What was checked, with the expected value (`final |h - h_c| <= 0.3 m`).
    pub expected: String,
    /// What was measured.
    pub measured: String,
    /// Whether it holds.
    pub ok: bool,
}

/// One row of the outcome table.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Run name.
    pub name: String,
    /// `summary.json` `outcome`, or `process_failed` when there is no summary.
    pub outcome: String,
    /// `summary.json` `reason`, or the process failure.
    pub reason: String,
    /// The checks of the run's expectation (empty: none given).
    pub checks: Vec<CheckResult>,
    /// The expectation's `note` (why the result may differ), if any.
    pub note: Option<String>,
    /// The run failed unexpectedly (no summary, or an abnormal outcome that was not expected).
    pub failed: bool,
    /// How the process ended.
    pub exit: String,
    /// Plant flown, as the run's summary names it; without a summary, the plant the run was
    /// configured to fly ([`Job::plant_configured`]).
    pub plant: String,
    /// Pacing mode flown, as the summary names it; without one, [`Job::mode_configured`].
    pub mode: String,
    /// Simulated time (s).
    pub sim_time_s: Option<f64>,
    /// Wall time of the run's loop from the summary (s).
    pub wall_time_s: Option<f64>,
    /// Wall time of the child process (s).
    pub process_wall_s: f64,
    /// Real-time factor.
    pub real_time_factor: Option<f64>,
    /// Final h − h_c (m).
    pub final_altitude_error_m: Option<f64>,
    /// Max |h − h_c| (m).
    pub max_abs_altitude_error_m: Option<f64>,
    /// Final ΔR (m).
    pub final_delta_r_m: Option<f64>,
    /// Max |ΔR| after the given time (m).
    pub max_abs_delta_r_after_m: Option<f64>,
    /// Start of that window (s).
    pub delta_r_after_s: Option<f64>,
    /// First yaw-saturation flag (s).
    pub yaw_saturation_time_s: Option<f64>,
    /// Controller step p99 (µs).
    pub controller_p99_us: Option<f64>,
    /// Run directory.
    pub dir: PathBuf,
}

impl Row {
    /// `yes` / `no` / `-` (no expectation given).
    pub fn matches(&self) -> &'static str {
        if self.checks.is_empty() {
            "-"
        } else if self.checks.iter().all(|c| c.ok) {
            "yes"
        } else {
            "no"
        }
    }
}

fn num_at(v: &Value, path: &[&str]) -> Option<f64> {
    path.iter().try_fold(v, |v, k| v.get(k))?.as_f64()
}

/// (time_s, altitude_error_m) rows of a run's `truth.csv`.
fn altitude_error_series(dir: &Path) -> Result<Vec<(f64, f64)>, String> {
    let p = dir.join("truth.csv");
    let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h.trim() == name)
            .ok_or_else(|| format!("truth.csv has no column {name}"))
    };
    let (ct, ce) = (col("time_s")?, col("altitude_error_m")?);
    Ok(lines
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Some((f.get(ct)?.parse().ok()?, f.get(ce)?.parse().ok()?))
        })
        .collect())
}

/// First time |e| ≤ e⁻¹ |e(0)| (linear interpolation between rows): the time constant of a
/// first-order response to the altitude step.
pub fn time_constant_s(series: &[(f64, f64)]) -> Option<f64> {
    let &(t0, e0) = series.first()?;
    let target = e0.abs() * (-1.0f64).exp();
    if e0.abs() < 1e-9 {
        return None;
    }
    let mut prev = (t0, e0.abs());
    for &(t, e) in series {
        let a = e.abs();
        if a <= target {
            let (tp, ap) = prev;
            let w = if ap > a {
                (ap - target) / (ap - a)
            } else {
                1.0
            };
            return Some(tp + w * (t - tp) - t0);
        }
        prev = (t, a);
    }
    None
}

/// (peak, time of peak, dip after the peak) of h − h_c over t ≥ `after_s`: the FIRST rise, i.e.
/// the peak before h − h_c first falls below −`dip_start_m` (the dip has begun), and the minimum
/// after that peak. A later overshoot on the way back (larger than the first rise in a
/// well-damped return) is not the paper's rise. Without such a fall the peak is the maximum of
/// the whole window.
pub fn rise_and_dip(
    series: &[(f64, f64)],
    after_s: f64,
    dip_start_m: f64,
) -> Option<(f64, f64, f64)> {
    let w: Vec<_> = series.iter().filter(|(t, _)| *t >= after_s).collect();
    let end = w
        .iter()
        .position(|(_, e)| *e < -dip_start_m)
        .unwrap_or(w.len());
    let &&(tp, peak) = w
        .get(..end.max(1))?
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    let dip = w
        .iter()
        .filter(|(t, _)| *t > tp)
        .map(|(_, e)| *e)
        .fold(f64::INFINITY, f64::min);
    Some((peak, tp, if dip.is_finite() { dip } else { peak }))
}

fn fmt_opt(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "-".into(), |x| format!("{x:.digits$}"))
}

/// Build the outcome rows, evaluating every expectation (cross-run checks included).
pub fn evaluate(results: &[RunResult]) -> Vec<Row> {
    let max_alt: std::collections::HashMap<&str, Option<f64>> = results
        .iter()
        .map(|r| {
            (
                r.job.name.as_str(),
                r.summary
                    .as_ref()
                    .and_then(|s| num_at(s, &["max_abs_altitude_error_m"])),
            )
        })
        .collect();
    results
        .iter()
        .map(|r| {
            let s = r.summary.as_ref();
            let get = |path: &[&str]| s.and_then(|s| num_at(s, path));
            let text = |key: &str| {
                s.and_then(|s| s.get(key))
                    .and_then(Value::as_str)
                    .unwrap_or("")
                    .to_string()
            };
            let (outcome, reason) = match s {
                Some(_) => (text("outcome"), text("reason")),
                None => (
                    "process_failed".to_string(),
                    format!(
                        "{}; no summary.json{}",
                        r.exit,
                        if r.stderr_tail.is_empty() {
                            String::new()
                        } else {
                            format!("; stderr: {}", r.stderr_tail)
                        }
                    ),
                ),
            };
            let mut row = Row {
                name: r.job.name.clone(),
                outcome,
                reason,
                checks: Vec::new(),
                note: r.job.expect.note.clone(),
                failed: false,
                exit: r.exit.clone(),
                plant: match s.and_then(|s| s.get("plant")).and_then(Value::as_str) {
                    Some(p) => p.to_string(),
                    None => r.job.plant_configured.clone(),
                },
                mode: match s.and_then(|s| s.get("mode")).and_then(Value::as_str) {
                    Some(m) => m.to_string(),
                    None => r.job.mode_configured.clone(),
                },
                sim_time_s: get(&["sim_time_s"]),
                wall_time_s: get(&["wall_time_s"]),
                process_wall_s: r.process_wall_s,
                real_time_factor: get(&["real_time_factor"]),
                final_altitude_error_m: get(&["final_altitude_error_m"]),
                max_abs_altitude_error_m: get(&["max_abs_altitude_error_m"]),
                final_delta_r_m: get(&["final_delta_r_m"]),
                max_abs_delta_r_after_m: get(&["max_abs_delta_r_after_s", "value_m"]),
                delta_r_after_s: get(&["max_abs_delta_r_after_s", "after_s"]),
                yaw_saturation_time_s: get(&["yaw_saturation_time_s"]),
                controller_p99_us: get(&["controller_step_us", "p99"]),
                dir: r.dir.clone(),
            };
            let e = &r.job.expect;
            let mut check = |expected: String, measured: String, ok: bool| {
                row.checks.push(CheckResult {
                    expected,
                    measured,
                    ok,
                });
            };
            if let Some(o) = &e.outcome {
                let got = row.outcome.clone();
                check(
                    format!("outcome {}", o.describe()),
                    got.clone(),
                    o.contains(&got),
                );
            }
            if let Some(want) = e.yaw_saturated {
                let got = row.yaw_saturation_time_s;
                let measured = got.map_or("never".into(), |t| format!("at {t:.2} s"));
                check(
                    format!("yaw saturated: {}", if want { "yes" } else { "no" }),
                    measured,
                    s.is_some() && got.is_some() == want,
                );
            }
            let within = |x: Option<f64>, lim: f64| x.is_some_and(|x| x.abs() <= lim);
            if let Some(lim) = e.final_altitude_error_within_m {
                let x = row.final_altitude_error_m;
                check(
                    format!("final |h-h_c| <= {lim} m"),
                    format!("{} m", fmt_opt(x, 3)),
                    within(x, lim),
                );
            }
            if let Some(lim) = e.final_delta_r_within_m {
                let x = row.final_delta_r_m;
                check(
                    format!("final |dR| <= {lim} m"),
                    format!("{} m", fmt_opt(x, 3)),
                    within(x, lim),
                );
            }
            if let Some(lim) = e.max_abs_delta_r_after_within_m {
                let x = row.max_abs_delta_r_after_m;
                check(
                    format!(
                        "max |dR| after {} s <= {lim} m",
                        fmt_opt(row.delta_r_after_s, 0)
                    ),
                    format!("{} m", fmt_opt(x, 3)),
                    within(x, lim),
                );
            }
            let series = if e.altitude_time_constant_s.is_some() || e.rise_dip_return.is_some() {
                Some(altitude_error_series(&r.dir))
            } else {
                None
            };
            if let (Some([lo, hi]), Some(series)) = (e.altitude_time_constant_s, &series) {
                let expected = format!("altitude tau in [{lo}, {hi}] s");
                match series.as_ref().map(|s| time_constant_s(s)) {
                    Ok(Some(tau)) => check(
                        expected,
                        format!("tau {tau:.1} s"),
                        (lo..=hi).contains(&tau),
                    ),
                    Ok(None) => check(expected, "never reached 63 % of the step".into(), false),
                    Err(m) => check(expected, m.clone(), false),
                }
            }
            if let (Some(rd), Some(series)) = (&e.rise_dip_return, &series) {
                let expected = format!(
                    "rise >= {} m after {} s, dip below -{} x rise, final |h-h_c| <= {} m",
                    rd.min_rise_m, rd.after_s, rd.min_dip_fraction, rd.final_within_m
                );
                match series
                    .as_ref()
                    .map(|s| rise_and_dip(s, rd.after_s, rd.min_rise_m))
                {
                    Ok(Some((peak, tp, dip))) => {
                        let last = series.as_ref().ok().and_then(|s| s.last()).map(|p| p.1);
                        let ok = peak >= rd.min_rise_m
                            && dip <= -rd.min_dip_fraction * peak
                            && within(last, rd.final_within_m);
                        check(
                            expected,
                            format!(
                                "rise {peak:.3} m at {tp:.1} s, dip {dip:.4} m ({:.1} % of rise), \
                                 final {} m",
                                -100.0 * dip / peak.abs().max(1e-12),
                                fmt_opt(last, 4)
                            ),
                            ok,
                        );
                    }
                    Ok(None) => check(expected, "no rows after the event".into(), false),
                    Err(m) => check(expected, m.clone(), false),
                }
            }
            if let Some(other) = &e.transient_larger_than {
                let mine = row.max_abs_altitude_error_m;
                let theirs = max_alt.get(other.as_str()).copied().flatten();
                check(
                    format!("max |h-h_c| larger than {other}'s"),
                    format!("{} m vs {} m", fmt_opt(mine, 3), fmt_opt(theirs, 3)),
                    matches!((mine, theirs), (Some(a), Some(b)) if a > b),
                );
            }
            if let Some(lim) = e.deadline_misses_at_most {
                let x = get(&["deadline_misses"]);
                check(
                    format!("deadline misses <= {lim}"),
                    fmt_opt(x, 0),
                    x.is_some_and(|x| x <= lim as f64),
                );
            }
            if let Some(lim) = e.controller_p99_within_us {
                let x = row.controller_p99_us;
                check(
                    format!("controller p99 <= {lim} us"),
                    format!("{} us", fmt_opt(x, 1)),
                    within(x, lim),
                );
            }
            let normal = matches!(row.outcome.as_str(), "completed" | "saturated");
            let expected_abnormal = e.outcome.as_ref().is_some_and(|o| o.contains(&row.outcome));
            row.failed = !normal && !expected_abnormal;
            row
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Tables
// ---------------------------------------------------------------------------------------------

const COLUMNS: [&str; 21] = [
    "name",
    "plant",
    "mode",
    "outcome",
    "expected",
    "matches",
    "reason",
    "sim_time_s",
    "wall_time_s",
    "process_wall_s",
    "real_time_factor",
    "final_altitude_error_m",
    "max_abs_altitude_error_m",
    "final_delta_r_m",
    "max_abs_delta_r_after_m",
    "yaw_saturation_time_s",
    "controller_p99_us",
    "checks",
    "exit",
    "dir",
    "note",
];

fn cells(r: &Row) -> [String; 21] {
    let expected = r
        .checks
        .iter()
        .map(|c| c.expected.clone())
        .collect::<Vec<_>>()
        .join("; ");
    let checks = r
        .checks
        .iter()
        .map(|c| {
            format!(
                "{}: {} ({})",
                c.expected,
                c.measured,
                if c.ok { "ok" } else { "MISMATCH" }
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    [
        r.name.clone(),
        r.plant.clone(),
        r.mode.clone(),
        r.outcome.clone(),
        expected,
        r.matches().into(),
        r.reason.clone(),
        fmt_opt(r.sim_time_s, 2),
        fmt_opt(r.wall_time_s, 2),
        format!("{:.2}", r.process_wall_s),
        fmt_opt(r.real_time_factor, 0),
        fmt_opt(r.final_altitude_error_m, 4),
        fmt_opt(r.max_abs_altitude_error_m, 4),
        fmt_opt(r.final_delta_r_m, 3),
        fmt_opt(r.max_abs_delta_r_after_m, 3),
        fmt_opt(r.yaw_saturation_time_s, 2),
        fmt_opt(r.controller_p99_us, 1),
        checks,
        r.exit.clone(),
        r.dir.display().to_string(),
        r.note.clone().unwrap_or_default(),
    ]
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The outcome table as CSV (header row, one row per run).
pub fn table_csv(rows: &[Row]) -> String {
    let mut out = COLUMNS.join(",") + "\n";
    for r in rows {
        let c = cells(r);
        out += &c.iter().map(|s| csv_field(s)).collect::<Vec<_>>().join(",");
        out.push('\n');
    }
    out
}

/// The outcome table as Markdown, headed by the campaign title and the plants flown.
pub fn table_markdown(title: &str, rows: &[Row]) -> String {
    let mut plants: Vec<&str> = rows
        .iter()
        .map(|r| r.plant.as_str())
        .filter(|p| !p.is_empty())
        .collect();
    plants.sort_unstable();
    plants.dedup();
    let matched = rows.iter().filter(|r| r.matches() == "yes").count();
    let with = rows.iter().filter(|r| r.matches() != "-").count();
    let failed = rows.iter().filter(|r| r.failed).count();
    let mut out = format!(
        "# {title}\n\nPlant(s): {}. {matched} of {with} runs with an expected outcome match it; \
         {failed} failed unexpectedly.\n\n",
        if plants.is_empty() {
            "-".to_string()
        } else {
            plants.join(", ")
        }
    );
    // The Markdown table keeps the short columns; `checks` (measured values) follows as a list.
    let short = [0usize, 1, 2, 3, 5, 7, 8, 10, 11, 13, 14, 15, 16];
    let head: Vec<&str> = short.iter().map(|&i| COLUMNS[i]).collect();
    let _ = writeln!(out, "| {} |", head.join(" | "));
    let _ = writeln!(out, "|{}", "---|".repeat(head.len()));
    for r in rows {
        let c = cells(r);
        let v: Vec<String> = short.iter().map(|&i| c[i].replace('|', "\\|")).collect();
        let _ = writeln!(out, "| {} |", v.join(" | "));
    }
    out.push_str("\n## Checks and reasons\n\n");
    for r in rows {
        let _ = writeln!(
            out,
            "- **{}** ({}, {}): {}",
            r.name,
            r.outcome,
            r.exit,
            r.reason.replace('|', "\\|")
        );
        for c in &r.checks {
            let _ = writeln!(
                out,
                "  - {} {} — measured {}",
                if c.ok { "ok" } else { "**MISMATCH**" },
                c.expected,
                c.measured
            );
        }
        if let Some(note) = r.note.as_ref().filter(|_| r.matches() == "no") {
            let _ = writeln!(out, "  - note: {}", note.replace('|', "\\|"));
        }
    }
    out
}

/// Exit code of a campaign from its rows (module docs).
pub fn exit_code(rows: &[Row]) -> u8 {
    if rows.iter().any(|r| r.failed) {
        1
    } else if rows.iter().any(|r| r.matches() == "no") {
        3
    } else {
        0
    }
}

/// Runs a campaign; returns the process exit code.
pub fn run_campaign(args: &CampaignArgs) -> ExitCode {
    let mut campaign = match load_campaign(&args.file) {
        Ok(c) => c,
        Err(e) => {
            eprint!("{e}");
            return ExitCode::from(2);
        }
    };
    if !args.only.is_empty() {
        campaign
            .jobs
            .retain(|j| args.only.iter().any(|o| j.name.contains(o.as_str())));
        if campaign.jobs.is_empty() {
            eprintln!(
                "{}: no run matches --only {:?}",
                args.file.display(),
                args.only
            );
            return ExitCode::from(2);
        }
    }
    let out = args.out.clone().unwrap_or_else(|| {
        Path::new("runs")
            .join("campaigns")
            .join(stem(&args.file.display().to_string()))
    });
    if let Err(e) = std::fs::create_dir_all(&out) {
        eprintln!("{}: {e}", out.display());
        return ExitCode::from(2);
    }
    let exe = match std::env::current_exe() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("cannot find the sil-runner executable to re-run: {e}");
            return ExitCode::from(2);
        }
    };
    let jobs = args.jobs.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(usize::from)
            .unwrap_or(1)
    });
    eprintln!(
        "{}: {} runs, {} at a time, outputs in {}",
        campaign.title,
        campaign.jobs.len(),
        jobs.clamp(1, campaign.jobs.len()),
        out.display()
    );
    let wall = Instant::now();
    let results = run_jobs(&exe, &campaign, &out, jobs, |r, done, n| {
        let outcome = r
            .summary
            .as_ref()
            .and_then(|s| s.get("outcome"))
            .and_then(Value::as_str)
            .unwrap_or("process_failed");
        eprintln!(
            "[{done}/{n}] {}: {outcome} ({}, {:.1} s wall)",
            r.job.name, r.exit, r.process_wall_s
        );
    });
    let rows = evaluate(&results);
    let written = std::fs::write(out.join("outcomes.csv"), table_csv(&rows)).and_then(|()| {
        std::fs::write(
            out.join("outcomes.md"),
            table_markdown(&campaign.title, &rows),
        )
    });
    if let Err(e) = written {
        eprintln!("{}: {e}", out.display());
        return ExitCode::from(2);
    }
    for r in &rows {
        let bad: Vec<String> = r
            .checks
            .iter()
            .filter(|c| !c.ok)
            .map(|c| format!("{} (measured {})", c.expected, c.measured))
            .collect();
        println!(
            "{:<28} {:<15} matches {:<3} {}",
            r.name,
            r.outcome,
            r.matches(),
            if r.failed {
                format!("FAILED: {}", r.reason)
            } else if let Some(note) = r.note.as_ref().filter(|_| r.matches() == "no") {
                format!("{} — note: {note}", bad.join("; "))
            } else {
                bad.join("; ")
            }
        );
    }
    let code = exit_code(&rows);
    println!(
        "{} runs in {:.1} s wall; table: {}; exit {code}",
        rows.len(),
        wall.elapsed().as_secs_f64(),
        out.join("outcomes.md").display()
    );
    ExitCode::from(code)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_constant_of_an_exact_exponential() {
        // e(t) = -12.19 exp(-t/100) sampled at 20 Hz: tau = 100 s to interpolation accuracy.
        let s: Vec<(f64, f64)> = (0..=12_000)
            .map(|k| {
                let t = k as f64 * 0.05;
                (t, -12.19 * (-t / 100.0).exp())
            })
            .collect();
        let tau = time_constant_s(&s).unwrap();
        assert!((tau - 100.0).abs() < 1e-3, "{tau}");
        assert_eq!(time_constant_s(&[(0.0, 0.0), (1.0, 0.0)]), None);
    }

    #[test]
    fn rise_and_dip_finds_peak_then_minimum_after_it() {
        let s = [
            (40.0, -0.5),
            (50.0, 0.0),
            (60.0, 0.4),
            (70.0, 0.1),
            (80.0, -0.08),
            (90.0, 0.0),
        ];
        let (peak, tp, dip) = rise_and_dip(&s, 50.0, 0.05).unwrap();
        assert_eq!((peak, tp, dip), (0.4, 60.0, -0.08));
        // The paper's payload drop: a small rise, a deep dip, an overshoot on the way back that
        // is larger than the first rise. The rise is the first one.
        let drop = [
            (49.9, -0.02),
            (50.5, 0.34),
            (52.0, 0.13),
            (55.0, -2.3),
            (70.0, -10.8),
            (129.0, 0.43),
            (200.0, -1.36),
            (600.0, -0.01),
        ];
        let (peak, tp, dip) = rise_and_dip(&drop, 50.0, 0.05).unwrap();
        assert_eq!((peak, tp, dip), (0.34, 50.5, -10.8));
        // No fall below the threshold: the maximum of the window.
        let flat = [(50.0, 0.0), (51.0, 0.2), (52.0, 0.1)];
        assert_eq!(rise_and_dip(&flat, 50.0, 0.05), Some((0.2, 51.0, 0.1)));
    }

    #[test]
    fn toml_emitter_round_trips_a_nested_document() {
        let text = "a = 1\nb = 2.5\nc = \"x\\\"y\"\nd = [1.0, -1219.0]\n[t]\ne = true\n\
                    [t.u]\nf = 1e-7\n[[ev]]\ng = 3\n[[ev]]\ng = 4\n";
        let RawDoc(v) = strict_toml::parse_str(text, "t").unwrap();
        let mut out = String::new();
        emit_table(&mut out, "", v.as_object().unwrap()).unwrap();
        let RawDoc(w) = strict_toml::parse_str(&out, "t2").unwrap();
        assert_eq!(v, w, "{out}");
    }
}
