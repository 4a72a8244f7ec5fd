//! Clamped-wing flutter and divergence against airspeed (docs/theory/stability.md §4): at each
//! speed the wing at rest in the wind ([`super::clamped_wing`]) is linearized about the
//! undeformed or the static-aeroelastic state, and the eigenvalues form the root locus.
//! Flutter: the first speed at which an oscillatory eigenvalue (Im s > 0) crosses into
//! Re s > 0; divergence: the first at which a real eigenvalue does. Both crossings are
//! bracketed on the speed grid, refined by bisection and interpolated linearly in Re s.

use super::clamped_wing::{AeroWing, ClampedWingMap, SteadyWingLoads, WingState};
use super::linearize::{LinearizeError, LinearizeOptions, Mode, eigen_modes, linearize};
use crate::beam::statics::{self, StaticError, StaticSettings};

/// Failure of a flutter analysis.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlutterError {
    /// The speed grid is empty or not increasing.
    #[error("need 0 < speed-min < speed-max and steps >= 1")]
    Grid,
    /// The static-aeroelastic base state could not be found.
    #[error("static-aeroelastic state at {speed_m_s} m/s: {source}")]
    Static {
        /// Airspeed (m/s).
        speed_m_s: f64,
        /// The static solver's failure.
        source: StaticError,
    },
    /// The linearization or its eigen-decomposition failed.
    #[error(transparent)]
    Linearize(#[from] LinearizeError),
}

/// State the wing is linearized about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum About {
    /// Undeformed wing, zero inflow (an equilibrium when the sections carry no steady load at
    /// zero incidence: CL0 = Cm0 = CD0 = 0).
    Undeformed,
    /// Static-aeroelastic equilibrium at each speed (steady strip loads, beam statics).
    Static,
}

/// Options of [`flutter_analysis`].
#[derive(Debug, Clone, PartialEq)]
pub struct FlutterOptions {
    /// Lowest speed of the grid (m/s), > 0.
    pub speed_min_m_s: f64,
    /// Highest speed of the grid (m/s).
    pub speed_max_m_s: f64,
    /// Grid intervals (speeds = steps + 1).
    pub steps: usize,
    /// Step size of the linearized implicit-midpoint map (s).
    pub h_s: f64,
    /// Linearization state.
    pub about: About,
    /// Bisection steps refining each crossing (0 = grid interpolation only).
    pub refine_steps: usize,
    /// Oscillatory modes above this frequency are left out of the table (rad/s).
    pub max_table_frequency_rad_s: f64,
}

impl Default for FlutterOptions {
    fn default() -> Self {
        Self {
            speed_min_m_s: 1.0,
            speed_max_m_s: 50.0,
            steps: 20,
            h_s: 0.01,
            about: About::Undeformed,
            refine_steps: 8,
            max_table_frequency_rad_s: 100.0,
        }
    }
}

/// One eigenvalue in the root-locus table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocusMode {
    /// Re s (1/s).
    pub real_1_s: f64,
    /// Im s (rad/s).
    pub imag_rad_s: f64,
    /// Damping ratio −Re s / |s|.
    pub damping_ratio: f64,
    /// Share of the inflow states in the eigenvector (squared norm in scaled coordinates):
    /// near 1 for the wake (aerodynamic lag) modes, small for structural modes.
    pub inflow_share: f64,
}

/// Eigen-summary at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct LocusPoint {
    /// Airspeed (m/s).
    pub speed_m_s: f64,
    /// Oscillatory eigenvalues (Im s > 0) up to the table frequency, ascending Im; modes with an
    /// inflow share above 1/2 (wake lag modes) are left out.
    pub modes: Vec<LocusMode>,
    /// Largest growth rate (Re s − 1e-6 |s|) among oscillatory eigenvalues and that eigenvalue's
    /// Im s.
    pub oscillatory_max_real: (f64, f64),
    /// Largest growth rate among real eigenvalues.
    pub real_max: f64,
    /// Scaled one-step drift of the base state (0 at an exact equilibrium).
    pub equilibrium_step: f64,
    /// Worst relative eigen-residual.
    pub worst_residual: f64,
}

/// Result of [`flutter_analysis`].
#[derive(Debug, Clone, PartialEq)]
pub struct FlutterResult {
    /// Root locus on the speed grid.
    pub points: Vec<LocusPoint>,
    /// Flutter speed (m/s), `None` if no crossing in range.
    pub flutter_speed_m_s: Option<f64>,
    /// Frequency Im s at flutter (rad/s).
    pub flutter_frequency_rad_s: Option<f64>,
    /// Divergence speed (m/s), `None` if no crossing in range.
    pub divergence_speed_m_s: Option<f64>,
}

/// Progress of [`flutter_analysis_with_progress`], reported after every locus point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlutterProgress {
    /// Grid speeds evaluated so far.
    pub grid_done: usize,
    /// Grid speeds in all (`steps + 1`).
    pub grid_total: usize,
    /// Bisection steps done so far (each crossing found takes `refine_steps`).
    pub refine_done: usize,
    /// Airspeed of the point just evaluated (m/s).
    pub speed_m_s: f64,
}

/// |Im s| below this (relative to |s|, or absolute in rad/s) counts as a real eigenvalue.
fn is_real(m: &Mode) -> bool {
    m.s.im.abs() <= 1e-6 * m.natural_frequency_rad_s().max(1.0)
}

/// Growth rate counted as an instability: `Re s − 1e-6 |s|`. The margin keeps modes without
/// aerodynamic damping (edgewise bending of a flat plate at zero incidence, Re s ≈ ±1e-11 from
/// the finite differences) neutral; it shifts a real crossing by ~1e-6 |s| / (dRe s/dV).
fn growth(m: &Mode) -> f64 {
    m.s.re - 1e-6 * m.natural_frequency_rad_s()
}

/// Eigenvalues of the linearized wing at `speed_m_s` (on a clone of the wing), each with its
/// inflow share, and the base state's one-step drift.
pub fn modes_at(
    wing: &AeroWing,
    speed_m_s: f64,
    opts: &FlutterOptions,
) -> Result<(Vec<(Mode, f64)>, f64), FlutterError> {
    let mut w = wing.clone();
    w.set_wind_speed(speed_m_s);
    let mut base = WingState::undeformed(&w);
    if opts.about == About::Static {
        let loads = SteadyWingLoads { wing: &w.wing };
        let sol = statics::solve_static(&w.model, &loads, &StaticSettings::default())
            .map_err(|source| FlutterError::Static { speed_m_s, source })?;
        base.beam = sol.state;
    }
    let mut map = ClampedWingMap::new(&w, opts.h_s);
    let lo = LinearizeOptions {
        epsilon: 1e-5,
        ..Default::default()
    };
    let lin = linearize(&mut map, &base, &lo)?;
    let nb = super::beam_map::beam_dim(&w.model);
    let modes = eigen_modes(&lin)?
        .into_iter()
        .map(|m| {
            let (mut all, mut aero) = (0.0, 0.0);
            for (i, (c, d)) in m.vector.iter().zip(&lin.scales).enumerate() {
                let x = (c / *d).norm_sqr();
                all += x;
                if i >= nb {
                    aero += x;
                }
            }
            (m, aero / all.max(1e-300))
        })
        .collect();
    Ok((modes, lin.equilibrium_step))
}

/// Root-locus summary at one speed.
pub fn locus_point(
    wing: &AeroWing,
    speed_m_s: f64,
    opts: &FlutterOptions,
) -> Result<LocusPoint, FlutterError> {
    let (modes, eq) = modes_at(wing, speed_m_s, opts)?;
    let mut osc = (f64::NEG_INFINITY, 0.0);
    let mut real_max = f64::NEG_INFINITY;
    let mut table = Vec::new();
    let mut worst: f64 = 0.0;
    for (m, share) in &modes {
        worst = worst.max(m.residual);
        if !m.s.re.is_finite() {
            continue; // μ = −1: infinitely fast (not physical at this step)
        }
        if is_real(m) {
            real_max = real_max.max(growth(m));
        } else if m.s.im > 0.0 {
            if growth(m) > osc.0 {
                osc = (growth(m), m.s.im);
            }
            if m.s.im <= opts.max_table_frequency_rad_s && *share <= 0.5 {
                table.push(LocusMode {
                    real_1_s: m.s.re,
                    imag_rad_s: m.s.im,
                    damping_ratio: m.damping_ratio(),
                    inflow_share: *share,
                });
            }
        }
    }
    table.sort_by(|a, b| a.imag_rad_s.total_cmp(&b.imag_rad_s));
    Ok(LocusPoint {
        speed_m_s,
        modes: table,
        oscillatory_max_real: osc,
        real_max,
        equilibrium_step: eq,
        worst_residual: worst,
    })
}

/// Refines a sign change of `g(point)` between `lo` (g ≤ 0) and `hi` (g > 0) by bisection and
/// returns the linearly interpolated zero and the bracketing points.
fn refine(
    wing: &AeroWing,
    opts: &FlutterOptions,
    mut lo: LocusPoint,
    mut hi: LocusPoint,
    g: fn(&LocusPoint) -> f64,
    evaluated: &mut dyn FnMut(f64),
) -> Result<(f64, LocusPoint, LocusPoint), FlutterError> {
    for _ in 0..opts.refine_steps {
        let mid = locus_point(wing, 0.5 * (lo.speed_m_s + hi.speed_m_s), opts)?;
        evaluated(mid.speed_m_s);
        if g(&mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let (gl, gh) = (g(&lo), g(&hi));
    let t = if gh > gl { -gl / (gh - gl) } else { 0.5 };
    Ok((lo.speed_m_s + t * (hi.speed_m_s - lo.speed_m_s), lo, hi))
}

/// Root locus on the speed grid with the flutter and divergence crossings.
pub fn flutter_analysis(
    wing: &AeroWing,
    opts: &FlutterOptions,
) -> Result<FlutterResult, FlutterError> {
    flutter_analysis_with_progress(wing, opts, &mut |_| {})
}

/// [`flutter_analysis`], calling `progress` after every locus point (grid and bisection).
pub fn flutter_analysis_with_progress(
    wing: &AeroWing,
    opts: &FlutterOptions,
    progress: &mut dyn FnMut(&FlutterProgress),
) -> Result<FlutterResult, FlutterError> {
    if !(opts.speed_min_m_s > 0.0 && opts.speed_max_m_s > opts.speed_min_m_s && opts.steps > 0) {
        return Err(FlutterError::Grid);
    }
    let mut state = FlutterProgress {
        grid_done: 0,
        grid_total: opts.steps + 1,
        refine_done: 0,
        speed_m_s: opts.speed_min_m_s,
    };
    let mut points = Vec::with_capacity(opts.steps + 1);
    for k in 0..=opts.steps {
        let v = opts.speed_min_m_s
            + (opts.speed_max_m_s - opts.speed_min_m_s) * k as f64 / opts.steps as f64;
        points.push(locus_point(wing, v, opts)?);
        state.grid_done = k + 1;
        state.speed_m_s = v;
        progress(&state);
    }
    let mut evaluated = |v: f64| {
        state.refine_done += 1;
        state.speed_m_s = v;
        progress(&state);
    };
    let g_flutter: fn(&LocusPoint) -> f64 = |p| p.oscillatory_max_real.0;
    let g_div: fn(&LocusPoint) -> f64 = |p| p.real_max;
    let mut flutter = None;
    let mut divergence = None;
    for k in 1..points.len() {
        if flutter.is_none() && g_flutter(&points[k - 1]) <= 0.0 && g_flutter(&points[k]) > 0.0 {
            let (_, lo, hi) = refine(
                wing,
                opts,
                points[k - 1].clone(),
                points[k].clone(),
                g_flutter,
                &mut evaluated,
            )?;
            // Interpolate the unstable mode itself: at the lower bracket the least-damped
            // oscillatory mode may be another one (a neutral edgewise mode), so take the mode of
            // nearest frequency there.
            let (g_hi, w_hi) = hi.oscillatory_max_real;
            let (g_lo, w_lo) = lo
                .modes
                .iter()
                .min_by(|a, b| {
                    (a.imag_rad_s - w_hi)
                        .abs()
                        .total_cmp(&(b.imag_rad_s - w_hi).abs())
                })
                .map(|m| {
                    (
                        m.real_1_s - 1e-6 * m.real_1_s.hypot(m.imag_rad_s),
                        m.imag_rad_s,
                    )
                })
                .unwrap_or(lo.oscillatory_max_real);
            let t = if g_hi > g_lo {
                (-g_lo / (g_hi - g_lo)).clamp(0.0, 1.0)
            } else {
                0.5
            };
            let v = lo.speed_m_s + t * (hi.speed_m_s - lo.speed_m_s);
            let w = w_lo + t * (w_hi - w_lo);
            flutter = Some((v, w));
        }
        if divergence.is_none() && g_div(&points[k - 1]) <= 0.0 && g_div(&points[k]) > 0.0 {
            let (v, _, _) = refine(
                wing,
                opts,
                points[k - 1].clone(),
                points[k].clone(),
                g_div,
                &mut evaluated,
            )?;
            divergence = Some(v);
        }
    }
    Ok(FlutterResult {
        points,
        flutter_speed_m_s: flutter.map(|x| x.0),
        flutter_frequency_rad_s: flutter.map(|x| x.1),
        divergence_speed_m_s: divergence,
    })
}
