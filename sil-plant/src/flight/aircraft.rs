//! The free-flight plant: time marching of the coupled beam + strip aerodynamics + Peters inflow
//! with zero-order-hold inputs, divergence detection, sensor snapshot and truth outputs
//! (docs/theory/flight.md §5–§7).
//!
//! All dynamic state is in the plain [`AircraftState`] (beam state, inflow, the start-of-step
//! aerodynamic memory and the root acceleration of the last step); [`FlexibleAircraft`] holds
//! only the immutable model, settings and preallocated workspaces, so a linearisation can copy,
//! perturb and step states freely. No heap allocation per step.

use super::loads::{
    AeroMemory, ControlInputs, FrozenInflowStep, StepLoads, element_air_motion_from_nodes,
    mid_step_node,
};
use super::model::{AircraftModel, c_bi_from_euler_312};
use crate::beam::dynamics::{DynamicSettings, Integrator};
use crate::beam::physics::{self, BeamState};
use crate::sensors::{PlantSnapshot, air_data_from_velocity, euler_312_from_dcm};
use nalgebra::{Matrix3, Vector3};
use std::fmt;

/// Plant settings.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightSettings {
    /// Beam integrator settings (Newton tolerance, Jacobian reuse). Default: the beam's, with
    /// the scaled-residual tolerance relaxed to 1e-9 (≈ 2e-6 N per node for the seed wing; the
    /// trajectories agree with 1e-10 to 6 digits), the extrapolated Newton start on and the
    /// reused Jacobian rotated with the root node's frame (all save Newton iterations,
    /// docs/theory/flight.md §8).
    pub dynamics: DynamicSettings,
    /// Divergence when a tip rises or falls more than this fraction of its arc length from the
    /// root, measured in the root frame along axis 3 (default 0.6).
    pub max_tip_deflection_fraction: f64,
    /// Divergence when any elastic curvature component exceeds this (1/m; default 0.25, a
    /// 4-m bending radius).
    pub max_curvature_per_m: f64,
    /// Freeze the wake speed of the inflow condensation at its start-of-step value
    /// ([`super::loads::FrozenInflowStep`]; default true: one small solve per element and step
    /// instead of one per load evaluation). False: the mid-step wake speed.
    pub frozen_wake_speed: bool,
}

impl Default for FlightSettings {
    fn default() -> Self {
        Self {
            dynamics: DynamicSettings {
                tolerance: 1e-9,
                extrapolate_guess: true,
                rotate_reused_jacobian: true,
                ..DynamicSettings::default()
            },
            max_tip_deflection_fraction: 0.6,
            max_curvature_per_m: 0.25,
            frozen_wake_speed: true,
        }
    }
}

/// Why a run stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum DivergenceCause {
    /// The Newton iteration of the implicit step did not converge (state left at step start).
    Newton {
        /// Scaled residual reached.
        residual: f64,
    },
    /// A state component became NaN or infinite.
    NonFinite,
    /// A tip deflection beyond the configured fraction of the arc length.
    TipDeflection {
        /// Tip height relative to the root, root axis 3 (m).
        deflection_m: f64,
    },
    /// An element curvature beyond the configured limit.
    Curvature {
        /// Element index.
        element: usize,
        /// Largest elastic curvature component (1/m).
        curvature_per_m: f64,
    },
}

/// A run stopped at `time_s` (start time of the failing step) for `cause`.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// Time (s).
    pub time_s: f64,
    /// Cause.
    pub cause: DivergenceCause,
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.cause {
            DivergenceCause::Newton { residual } => write!(
                f,
                "divergence at t = {:.3} s: Newton failed (residual {residual:.3e}); reduce the step",
                self.time_s
            ),
            DivergenceCause::NonFinite => {
                write!(
                    f,
                    "divergence at t = {:.3} s: non-finite state",
                    self.time_s
                )
            }
            DivergenceCause::TipDeflection { deflection_m } => write!(
                f,
                "divergence at t = {:.3} s: tip deflection {deflection_m:.2} m beyond the limit",
                self.time_s
            ),
            DivergenceCause::Curvature {
                element,
                curvature_per_m,
            } => write!(
                f,
                "divergence at t = {:.3} s: curvature {curvature_per_m:.3} 1/m in element {element} beyond the limit",
                self.time_s
            ),
        }
    }
}

impl std::error::Error for Divergence {}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInfo {
    /// Time at the end of the step (s).
    pub time_s: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Jacobian assemblies + factorisations (0 when the previous one was reused).
    pub jacobians: usize,
    /// Resultant aerodynamic strip force over the step (mid-step, inertial, N; pods excluded).
    pub aero_force_i_n: Vector3<f64>,
}

/// Complete dynamic state of the aircraft (plain data).
#[derive(Debug, Clone, PartialEq)]
pub struct AircraftState {
    /// Structural state: node positions, frames, velocities, element forces, time.
    pub beam: BeamState,
    /// Inflow and start-of-step aerodynamic memory (functions of `beam` and the last flap
    /// input except the inflow; after editing `beam` call [`AeroMemory::sync_motion`]).
    pub aero: AeroMemory,
    /// Inertial acceleration of the root node over the last step, (v¹ − v⁰)/h (m/s²); zero
    /// before the first step unless set.
    pub root_acceleration_i_m_s2: Vector3<f64>,
}

impl AircraftState {
    /// A state from a beam state (e.g. a trimmed shape) with zero inflow and the inputs
    /// `inputs` taken as already applied. The root acceleration is set to zero; for a trimmed
    /// start set it to zero too (steady flight) — the sensors then read −g.
    pub fn from_beam(model: &AircraftModel, beam: BeamState, inputs: &ControlInputs) -> Self {
        let aero = AeroMemory::from_beam(model, &beam, &inputs.flaps);
        Self {
            beam,
            aero,
            root_acceleration_i_m_s2: Vector3::zeros(),
        }
    }

    /// Time (s).
    pub fn time_s(&self) -> f64 {
        self.beam.t_s
    }
}

/// Placement and motion of a rigid initial condition: root position and 3-1-2 attitude
/// (docs/NOTATION.md), a uniform inertial velocity and angular velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialFlight {
    /// Root (s = 0) reference point, inertial (m).
    pub root_position_i_m: Vector3<f64>,
    /// Root yaw ψ, pitch θ, roll φ (rad), C^{RI} = C2(φ)C1(θ)C3(ψ).
    pub root_euler_312_rad: [f64; 3],
    /// Velocity of every point (m/s), inertial.
    pub velocity_i_m_s: Vector3<f64>,
    /// Angular velocity (rad/s), inertial, about the root point.
    pub omega_i_rad_s: Vector3<f64>,
}

impl InitialFlight {
    /// Straight flight at `speed_m_s` along ground heading `heading_rad` (χ from +Y toward +X,
    /// docs/NOTATION.md, so ψ = −χ), level, root pitch `pitch_rad` (= angle of attack in level
    /// flight without wind), root at altitude `altitude_m` above the origin.
    pub fn level(speed_m_s: f64, heading_rad: f64, pitch_rad: f64, altitude_m: f64) -> Self {
        Self {
            root_position_i_m: Vector3::new(0.0, 0.0, altitude_m),
            root_euler_312_rad: [-heading_rad, pitch_rad, 0.0],
            velocity_i_m_s: Vector3::new(heading_rad.sin(), heading_rad.cos(), 0.0) * speed_m_s,
            omega_i_rad_s: Vector3::zeros(),
        }
    }
}

/// Moves and orients a beam shape rigidly so that its root node sits at the given position and
/// attitude, and gives it the rigid velocity field of `flight` (element forces, being in body
/// frames, are kept).
pub fn place_shape(model: &AircraftModel, shape: &BeamState, flight: &InitialFlight) -> BeamState {
    let r = model.root_node;
    let [psi, theta, phi] = flight.root_euler_312_rad;
    let c_des = c_bi_from_euler_312(psi, theta, phi);
    // New frames c_n' = c_n Q^T with Q rotating inertial vectors: Q = c_des^T c_root.
    let q: Matrix3<f64> = c_des.transpose() * shape.c_bi[r];
    let r0 = shape.r_i_m[r];
    let mut s = shape.clone();
    for n in 0..s.c_bi.len() {
        s.c_bi[n] = crate::beam::so3::orthonormalize(&(shape.c_bi[n] * q.transpose()));
        s.r_i_m[n] = flight.root_position_i_m + q * (shape.r_i_m[n] - r0);
        s.v_i_m_s[n] = Vector3::zeros();
        s.omega_b_rad_s[n] = Vector3::zeros();
    }
    s.add_rigid_velocity(
        &flight.velocity_i_m_s,
        &flight.omega_i_rad_s,
        &flight.root_position_i_m,
    );
    s
}

/// Root and mean (centre-of-mass) outputs for truth logs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightOutputs {
    /// Time (s).
    pub time_s: f64,
    /// Total mass (kg).
    pub mass_kg: f64,
    /// Centre of mass, inertial (m).
    pub cg_position_i_m: Vector3<f64>,
    /// Centre-of-mass velocity = total momentum / mass, inertial (m/s).
    pub cg_velocity_i_m_s: Vector3<f64>,
    /// Mean-axis angular velocity J_cg⁻¹ H_cg (Tisserand; paper Eq. 13), inertial (rad/s).
    pub mean_omega_i_rad_s: Vector3<f64>,
    /// Root reference point, inertial (m).
    pub root_position_i_m: Vector3<f64>,
    /// Root velocity, inertial (m/s).
    pub root_velocity_i_m_s: Vector3<f64>,
    /// C^{RI} of the root.
    pub root_c_ri: Matrix3<f64>,
    /// Root 3-1-2 Euler angles [ψ, θ, φ] (rad).
    pub root_euler_312_rad: [f64; 3],
    /// Root angular velocity, R components (rad/s).
    pub root_omega_r_rad_s: Vector3<f64>,
    /// Root air speed (m/s), angle of attack and sideslip (rad), from the root air velocity.
    pub root_air_data: (f64, f64, f64),
    /// Height of the left and right tips above the root along root axis 3 (m).
    pub tip_deflection_m: [f64; 2],
}

/// The free-flight plant: model, settings, integrator workspace.
pub struct FlexibleAircraft {
    model: AircraftModel,
    /// Settings (may be edited between steps).
    pub settings: FlightSettings,
    integrator: Integrator,
    start: BeamState,
    inflow_next: Vec<f64>,
    /// Mid-step node configurations (frame, velocity, angular velocity) of the last step.
    mid: Vec<(Matrix3<f64>, Vector3<f64>, Vector3<f64>)>,
    /// Per-step inflow factors (frozen wake speed).
    frozen: FrozenInflowStep,
}

/// Copies `src` into `dst` (same sizes) without allocating.
fn copy_beam_state(dst: &mut BeamState, src: &BeamState) {
    dst.t_s = src.t_s;
    dst.c_bi.copy_from_slice(&src.c_bi);
    dst.r_i_m.copy_from_slice(&src.r_i_m);
    dst.v_i_m_s.copy_from_slice(&src.v_i_m_s);
    dst.omega_b_rad_s.copy_from_slice(&src.omega_b_rad_s);
    dst.force_b_n.copy_from_slice(&src.force_b_n);
}

impl FlexibleAircraft {
    /// Allocates the workspaces for `model`.
    pub fn new(model: AircraftModel, settings: FlightSettings) -> Self {
        let mut integrator = Integrator::new(&model.beam, settings.dynamics.clone());
        integrator.set_frame_node(Some(model.root_node));
        let start = BeamState::undeformed(&model.beam);
        let inflow_next = vec![0.0; model.beam.n_elements() * model.inflow_per_strip()];
        let mid =
            vec![(Matrix3::identity(), Vector3::zeros(), Vector3::zeros()); model.beam.n_nodes()];
        let frozen = FrozenInflowStep::new(&model);
        Self {
            model,
            settings,
            integrator,
            start,
            inflow_next,
            mid,
            frozen,
        }
    }

    /// The model.
    pub fn model(&self) -> &AircraftModel {
        &self.model
    }

    /// The undeformed aircraft placed and moving as `flight` says, inputs `inputs` applied.
    pub fn initial_state(&self, flight: &InitialFlight, inputs: &ControlInputs) -> AircraftState {
        let shape = BeamState::undeformed(&self.model.beam);
        let beam = place_shape(&self.model, &shape, flight);
        AircraftState::from_beam(&self.model, beam, inputs)
    }

    /// Advances `state` by `h_s` with `inputs` held (zero-order hold). On a Newton failure the
    /// state is left at the step start; other divergences leave the offending end state.
    pub fn step(
        &mut self,
        state: &mut AircraftState,
        inputs: &ControlInputs,
        h_s: f64,
    ) -> Result<StepInfo, Divergence> {
        let t0 = state.beam.t_s;
        if self.integrator.settings != self.settings.dynamics {
            self.integrator.settings = self.settings.dynamics.clone();
        }
        copy_beam_state(&mut self.start, &state.beam);
        let model = &self.model;
        let n = model.inflow_per_strip();
        let mut aero_force = Vector3::zeros();
        let frozen = self.settings.frozen_wake_speed && n > 0;
        if frozen {
            self.frozen.prepare(model, &state.aero, h_s);
        }
        {
            let loads = StepLoads {
                model,
                inputs,
                h_s,
                memory: &state.aero,
                frozen: if frozen { Some(&self.frozen) } else { None },
            };
            let res = self
                .integrator
                .step(&model.beam, &mut state.beam, h_s, &loads);
            if let Err(e) = res {
                return Err(Divergence {
                    time_s: t0,
                    cause: DivergenceCause::Newton {
                        residual: e.residual,
                    },
                });
            }
            // End-of-step inflow from the converged mid-step kinematics (reconstructed exactly
            // as the integrator formed them), and the strip resultant.
            for (k, m) in self.mid.iter_mut().enumerate() {
                *m = mid_step_node(k, &self.start, &state.beam, h_s);
            }
            for e in 0..model.beam.n_elements() {
                let (a, b) = (&self.mid[e], &self.mid[e + 1]);
                let (v, w, g) =
                    element_air_motion_from_nodes(model, e, (&a.0, &a.1, &a.2), (&b.0, &b.1, &b.2));
                let c = if n > 0 {
                    let c = loads.condense(e, &v, &w);
                    self.inflow_next[e * n..(e + 1) * n].copy_from_slice(&c.end_m_s[..n]);
                    Some(c)
                } else {
                    None
                };
                let s = loads.strip_with(e, &v, &w, c.as_ref());
                aero_force += g.c_mid.transpose() * s.force_b_n_per_m * model.beam.elements[e].ds_m;
            }
        }
        state.aero.inflow_m_s.copy_from_slice(&self.inflow_next);
        let kmax = state.aero.sync_motion(model, &state.beam, &inputs.flaps);
        let r = model.root_node;
        state.root_acceleration_i_m_s2 = (state.beam.v_i_m_s[r] - self.start.v_i_m_s[r]) / h_s;
        self.check(state, t0, kmax)?;
        Ok(StepInfo {
            time_s: state.beam.t_s,
            iterations: self.integrator.last_iterations,
            jacobians: self.integrator.last_jacobians,
            aero_force_i_n: aero_force,
        })
    }

    /// Divergence checks of an end-of-step state; `kmax` = (largest elastic curvature, element)
    /// from the memory update.
    fn check(&self, state: &AircraftState, t0: f64, kmax: (f64, usize)) -> Result<(), Divergence> {
        let b = &state.beam;
        let finite = b.r_i_m.iter().all(|x| x.iter().all(|c| c.is_finite()))
            && b.v_i_m_s.iter().all(|x| x.iter().all(|c| c.is_finite()))
            && b.omega_b_rad_s
                .iter()
                .all(|x| x.iter().all(|c| c.is_finite()))
            && b.c_bi.iter().all(|x| x.iter().all(|c| c.is_finite()))
            && state.aero.inflow_m_s.iter().all(|c| c.is_finite());
        let div = |cause| Err(Divergence { time_s: t0, cause });
        if !finite {
            return div(DivergenceCause::NonFinite);
        }
        let beam = &self.model.beam;
        if kmax.0 > self.settings.max_curvature_per_m {
            return div(DivergenceCause::Curvature {
                element: kmax.1,
                curvature_per_m: kmax.0,
            });
        }
        let tips = self.tip_deflection(b);
        let last = beam.n_nodes() - 1;
        let arcs = [
            self.model.node_s_m[0].abs(),
            self.model.node_s_m[last].abs(),
        ];
        for (d, s) in tips.iter().zip(arcs) {
            if s > 0.0 && d.abs() > self.settings.max_tip_deflection_fraction * s {
                return div(DivergenceCause::TipDeflection { deflection_m: *d });
            }
        }
        Ok(())
    }

    /// Heights of the first and last node above the root along root axis 3 (m).
    pub fn tip_deflection(&self, b: &BeamState) -> [f64; 2] {
        let r = self.model.root_node;
        let last = b.r_i_m.len() - 1;
        let c = b.c_bi[r];
        [
            (c * (b.r_i_m[0] - b.r_i_m[r]))[2],
            (c * (b.r_i_m[last] - b.r_i_m[r]))[2],
        ]
    }

    /// A snapshot sized for this aircraft (allocates; call once).
    pub fn new_snapshot(&self) -> PlantSnapshot {
        PlantSnapshot::new(self.model.beam.n_nodes(), self.model.beam.n_elements())
    }

    /// Fills the sensor contract from `state` (no allocation): nodes, frames, velocities,
    /// element elastic curvatures, root specific force, root air velocity, wind, cg.
    pub fn snapshot(&self, state: &AircraftState, snap: &mut PlantSnapshot) {
        let m = &self.model;
        let b = &state.beam;
        snap.time_ns = (b.t_s * 1e9).round().max(0.0) as u64;
        snap.root_node = m.root_node;
        snap.node_arc_length_m.copy_from_slice(&m.node_s_m);
        snap.node_position_i_m.copy_from_slice(&b.r_i_m);
        snap.node_c_bi.copy_from_slice(&b.c_bi);
        snap.node_velocity_i_m_s.copy_from_slice(&b.v_i_m_s);
        snap.node_omega_b_rad_s.copy_from_slice(&b.omega_b_rad_s);
        for e in 0..m.beam.n_elements() {
            snap.element_arc_length_m[e] = m.wing.strips()[e].s_mid_m;
            let g = physics::element_geometry(&m.beam, e, &b.c_bi[e], &b.c_bi[e + 1]);
            snap.element_curvature_b_per_m[e] = g.kappa;
        }
        snap.wind_i_m_s = m.wing.air.wind_i_m_s;
        snap.set_root_air_velocity_from_wind();
        snap.set_root_specific_force(&state.root_acceleration_i_m_s2, &m.gravity_i_m_s2());
        snap.cg_position_i_m = Some(self.mass_properties(b).1);
    }

    /// (mass kg, cg inertial m, momentum inertial N s, angular momentum about the cg N m s,
    /// inertia about the cg, inertial kg m²).
    fn mass_properties(
        &self,
        b: &BeamState,
    ) -> (f64, Vector3<f64>, Vector3<f64>, Vector3<f64>, Matrix3<f64>) {
        let beam = &self.model.beam;
        let t = b.t_s;
        let mut mass = 0.0;
        let mut first = Vector3::zeros();
        for n in 0..beam.n_nodes() {
            let nm = beam.node_mass(n, t);
            mass += nm.m;
            first += b.r_i_m[n] * nm.m + b.c_bi[n].transpose() * nm.m_xi_b;
        }
        let cg = first / mass;
        let mut p = Vector3::zeros();
        let mut h = Vector3::zeros();
        let mut j = Matrix3::zeros();
        for n in 0..beam.n_nodes() {
            let nm = beam.node_mass(n, t);
            let (pn, hn) =
                physics::node_momenta(beam, n, &b.c_bi[n], &b.v_i_m_s[n], &b.omega_b_rad_s[n], t);
            let d = b.r_i_m[n] - cg;
            p += pn;
            h += hn + d.cross(&pn);
            // Inertia about the cg: node inertia about its point, shifted (parallel axes with
            // the first moment): J_cg = C^T J C + m(|d|² I − d dᵀ) + cross terms of m ξ.
            let ct = b.c_bi[n].transpose();
            let mxi = ct * nm.m_xi_b;
            let jn = ct * nm.j_b * b.c_bi[n];
            let dd = Matrix3::identity() * d.norm_squared() - d * d.transpose();
            let cross = Matrix3::identity() * (2.0 * d.dot(&mxi))
                - d * mxi.transpose()
                - mxi * d.transpose();
            j += jn + dd * nm.m + cross;
        }
        (mass, cg, p, h, j)
    }

    /// Root and centre-of-mass outputs of `state`.
    pub fn outputs(&self, state: &AircraftState) -> FlightOutputs {
        let b = &state.beam;
        let r = self.model.root_node;
        let (mass, cg, p, h, j) = self.mass_properties(b);
        let c = b.c_bi[r];
        let w = j
            .try_inverse()
            .map(|ji| ji * h)
            .unwrap_or_else(Vector3::zeros);
        FlightOutputs {
            time_s: b.t_s,
            mass_kg: mass,
            cg_position_i_m: cg,
            cg_velocity_i_m_s: p / mass,
            mean_omega_i_rad_s: w,
            root_position_i_m: b.r_i_m[r],
            root_velocity_i_m_s: b.v_i_m_s[r],
            root_c_ri: c,
            root_euler_312_rad: euler_312_from_dcm(&c),
            root_omega_r_rad_s: b.omega_b_rad_s[r],
            root_air_data: air_data_from_velocity(
                &(c * (b.v_i_m_s[r] - self.model.wing.air.wind_i_m_s)),
            ),
            tip_deflection_m: self.tip_deflection(b),
        }
    }
}
