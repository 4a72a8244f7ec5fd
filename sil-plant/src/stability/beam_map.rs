//! Local coordinates of a beam state and the bare beam's implicit-midpoint step as a
//! [`StepMap`] (docs/theory/stability.md §1).
//!
//! Coordinates: per node that is not clamped, 12 numbers `[δr_i (m), δθ_b (rad), δv_i (m/s),
//! δω_b (rad/s)]` with `C = exp(−δθ~) C₀` (`beam::physics::perturb_frame`). Element forces are
//! not states (the stepper solves for the mid-step forces), so `retract` copies them as the
//! Newton guess and `local` ignores them. The rigid (inextensible, unshearable) strain
//! components are constraints the stepper keeps: `γ_geom = 0` (position level) and its rate
//! (velocity level, imposed at every step end). Their Jacobian is `[J 0; 0 J]` with `J = ∂γ/∂(δr,
//! δθ)`, exact when the base velocity field is zero or a uniform translation (γ is invariant
//! under rigid motion).

use super::linearize::{StepFailure, StepMap};
use crate::beam::dynamics::Integrator;
use crate::beam::model::BeamModel;
use crate::beam::physics::{self, BeamState, DistributedLoads};
use crate::beam::so3;
use nalgebra::{Matrix3, Vector3};

/// Coordinates per free node.
pub const NODE_COORDS: usize = 12;

/// Index of the first free node (1 for a clamped root, else 0).
pub fn first_free_node(model: &BeamModel) -> usize {
    usize::from(physics::is_clamped(model, 0))
}

/// Offset of node `n`'s 12 coordinates, `None` for a clamped node.
pub fn node_coord_offset(model: &BeamModel, n: usize) -> Option<usize> {
    let f = first_free_node(model);
    (n >= f).then(|| NODE_COORDS * (n - f))
}

/// Number of beam coordinates.
pub fn beam_dim(model: &BeamModel) -> usize {
    NODE_COORDS * (model.n_nodes() - first_free_node(model))
}

/// `out = base ⊕ dx` for the beam part (`dx` of length [`beam_dim`]).
pub fn beam_retract(model: &BeamModel, base: &BeamState, dx: &[f64], out: &mut BeamState) {
    out.clone_from(base);
    for n in 0..model.n_nodes() {
        let Some(o) = node_coord_offset(model, n) else {
            continue;
        };
        let v3 = |k: usize| Vector3::new(dx[o + k], dx[o + k + 1], dx[o + k + 2]);
        out.r_i_m[n] = base.r_i_m[n] + v3(0);
        out.c_bi[n] = physics::perturb_frame(&base.c_bi[n], &v3(3));
        out.v_i_m_s[n] = base.v_i_m_s[n] + v3(6);
        out.omega_b_rad_s[n] = base.omega_b_rad_s[n] + v3(9);
    }
}

/// `dx = x ⊖ base` for the beam part.
pub fn beam_local(model: &BeamModel, base: &BeamState, x: &BeamState, dx: &mut [f64]) {
    for n in 0..model.n_nodes() {
        let Some(o) = node_coord_offset(model, n) else {
            continue;
        };
        let dr = x.r_i_m[n] - base.r_i_m[n];
        // exp(−δθ~) = C C₀ᵀ.
        let dth = -so3::log(&(x.c_bi[n] * base.c_bi[n].transpose()));
        let dv = x.v_i_m_s[n] - base.v_i_m_s[n];
        let dw = x.omega_b_rad_s[n] - base.omega_b_rad_s[n];
        for k in 0..3 {
            dx[o + k] = dr[k];
            dx[o + 3 + k] = dth[k];
            dx[o + 6 + k] = dv[k];
            dx[o + 9 + k] = dw[k];
        }
    }
}

/// Coordinate scales: mean element length for positions, 1 rad for rotations, and those divided
/// by `t_ref_s` for the rates.
pub fn beam_scales(model: &BeamModel, t_ref_s: f64) -> Vec<f64> {
    let ds = model.length_m() / model.n_elements() as f64;
    let mut d = Vec::with_capacity(beam_dim(model));
    for _ in first_free_node(model)..model.n_nodes() {
        d.extend_from_slice(&[ds, ds, ds, 1.0, 1.0, 1.0]);
        d.extend_from_slice(&[ds / t_ref_s; 3]);
        d.extend_from_slice(&[1.0 / t_ref_s; 3]);
    }
    d
}

/// Number of rigid strain components over all elements (each gives a position-level and a
/// velocity-level constraint).
pub fn rigid_components(model: &BeamModel) -> usize {
    (0..model.n_elements())
        .map(|e| {
            model
                .section(e)
                .axial_shear_n
                .iter()
                .filter(|x| x.is_none())
                .count()
        })
        .sum()
}

/// Number of beam constraints (`2 ×` [`rigid_components`]).
pub fn beam_n_constraints(model: &BeamModel) -> usize {
    2 * rigid_components(model)
}

/// Constraint Jacobian of the beam into rows `row0..row0 + beam_n_constraints` of a row-major
/// matrix with `ncols` columns (beam coordinates at columns `0..beam_dim`): rows of the rigid
/// geometric strains `∂γ/∂(δr, δθ)` by central differences, then the same numbers for the
/// velocity-level rows in the `(δv, δω)` columns.
pub fn beam_constraint_jacobian(
    model: &BeamModel,
    base: &BeamState,
    out: &mut [f64],
    row0: usize,
    ncols: usize,
) {
    let nr = rigid_components(model);
    let strain =
        |e: usize, ca: &Matrix3<f64>, cb: &Matrix3<f64>, ra: &Vector3<f64>, rb: &Vector3<f64>| {
            let g = physics::element_geometry(model, e, ca, cb);
            physics::geometric_strain(model, e, &g, ra, rb)
        };
    let mut row = row0;
    for e in 0..model.n_elements() {
        let sec = model.section(e);
        let rigid: Vec<usize> = (0..3).filter(|&i| sec.axial_shear_n[i].is_none()).collect();
        if rigid.is_empty() {
            continue;
        }
        let ds = model.elements[e].ds_m;
        for (side, n) in [(0usize, e), (1, e + 1)] {
            let Some(o) = node_coord_offset(model, n) else {
                continue;
            };
            for k in 0..6 {
                let h = if k < 3 { 1e-6 * ds } else { 1e-6 };
                let mut g = [Vector3::zeros(); 2];
                for (gi, sgn) in [1.0, -1.0].into_iter().enumerate() {
                    let (mut ca, mut cb) = (base.c_bi[e], base.c_bi[e + 1]);
                    let (mut ra, mut rb) = (base.r_i_m[e], base.r_i_m[e + 1]);
                    let mut dv = Vector3::zeros();
                    dv[k % 3] = sgn * h;
                    match (side, k < 3) {
                        (0, true) => ra += dv,
                        (0, false) => ca = physics::perturb_frame(&ca, &dv),
                        (_, true) => rb += dv,
                        (_, false) => cb = physics::perturb_frame(&cb, &dv),
                    }
                    g[gi] = strain(e, &ca, &cb, &ra, &rb);
                }
                let dg = (g[0] - g[1]) / (2.0 * h);
                for (ri, &i) in rigid.iter().enumerate() {
                    out[(row + ri) * ncols + o + k] = dg[i];
                    out[(row + nr + ri) * ncols + o + 6 + k] = dg[i];
                }
            }
        }
        row += rigid.len();
    }
}

/// The bare beam (any distributed loads) stepped by [`Integrator`] with a fixed step.
pub struct BeamMap<'a> {
    /// The beam.
    pub model: &'a BeamModel,
    /// Distributed loads seen by the stepper.
    pub loads: &'a dyn DistributedLoads,
    /// The implicit-midpoint integrator (its Newton tolerance bounds the Jacobian's accuracy).
    pub integrator: Integrator,
    /// Step size (s).
    pub h_s: f64,
}

impl<'a> BeamMap<'a> {
    /// A map with the integrator's default settings (Newton tolerance 1e-14, Jacobian reused
    /// across steps) and gravity / point loads as given.
    pub fn new(
        model: &'a BeamModel,
        loads: &'a dyn DistributedLoads,
        h_s: f64,
        gravity_factor: f64,
        point_load_factor: f64,
    ) -> Self {
        let settings = crate::beam::dynamics::DynamicSettings {
            // Modified Newton with the Jacobian kept across steps: every perturbed step starts
            // next to the base state, and the derivative's accuracy depends only on the converged
            // residual (tolerance 1e-14), not on the Jacobian used to get there.
            full_newton: false,
            reuse_jacobian_across_steps: true,
            gravity_factor,
            point_load_factor,
            ..Default::default()
        };
        Self {
            model,
            loads,
            integrator: Integrator::new(model, settings),
            h_s,
        }
    }
}

impl StepMap for BeamMap<'_> {
    type State = BeamState;
    fn dim(&self) -> usize {
        beam_dim(self.model)
    }
    fn retract(&self, base: &BeamState, dx: &[f64], out: &mut BeamState) {
        beam_retract(self.model, base, dx, out);
    }
    fn local(&self, base: &BeamState, x: &BeamState, dx: &mut [f64]) {
        beam_local(self.model, base, x, dx);
    }
    fn step(&mut self, state: &mut BeamState) -> Result<(), StepFailure> {
        self.integrator
            .step(self.model, state, self.h_s, self.loads)
            .map(|_| ())
            .map_err(StepFailure::from)
    }
    fn time_step_s(&self) -> f64 {
        self.h_s
    }
    fn scales(&self, _base: &BeamState) -> Vec<f64> {
        beam_scales(self.model, self.h_s)
    }
    fn n_constraints(&self) -> usize {
        beam_n_constraints(self.model)
    }
    fn constraint_jacobian(&self, base: &BeamState, out: &mut [f64]) {
        beam_constraint_jacobian(self.model, base, out, 0, beam_dim(self.model));
    }
}
