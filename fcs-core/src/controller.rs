//! The top-level flight controller: one call per sensor frame (paper Fig. 5).
//!
//! ```text
//! SensorFrame ─► health (supervisor.assess) ─► shape + mean axes (FlexibleStateEstimator)
//!   ─► structural-mode low-pass of Ω_M (crate::filter)
//!   ─► L1 guidance + altitude law ─► onboard rigid model of the current shape
//!   ─► multistep NDI (force Newton, Euler-rate and rate loops, moment inversion)
//!   ─► supervisor.command (mode logic, allocation, saturation, sanitize) ─► ActuatorCommand
//! ```
//!
//! All state is fixed-size: the const generics are capacities (`NS` strain stations, `NN` shape
//! nodes, `NM` mass bodies, `NSTRIP` aerodynamic strips) and the vehicle's counts in use come
//! with the configuration (one strip per element: nodes − 1 strips), so one build flies any
//! vehicle that fits. Nothing allocates, every loop is bounded and every
//! iterative solver has a cap whose status reaches the telemetry. The controller reads no clock:
//! time comes from the sensor frames, and the step duration in the telemetry is filled in by the
//! executive that owns the clock (`hal::traits::MonotonicClock`).

use crate::Real;
use crate::allocation::ControlDemand;
use crate::filter::LowPass3;
use crate::guidance::{GuidanceConfig, GuidanceOutput, L1Guidance, Path, PathError};
use crate::health::{Channel, Supervisor, SupervisorConfig};
use crate::kept::Kept;
use crate::kinematics::dcm_from_euler_312;
use crate::mass::{MassEstimator, MassEstimatorConfig, mass_from_specific_force};
use crate::mean_axis::{
    FlexibleStateEstimator, MassModel, MassModelError, RootMotion, RotaryInertia,
};
use crate::model::{
    ENGINE_COUNT, ModelError, Motion, RigidAircraft, SectionProperties, forces_and_moments,
};
use crate::ndi::{NdiConfig, NdiController, NdiFlags, NdiInputs, NdiMemory, NdiOutput};
use crate::shape::{GeometryError, WingGeometry, stations_from_hal};
use hal::messages::command_flags;
use hal::{ActuatorCommand, ControllerMode, MAX_WAYPOINTS, MissionUpload, SensorFrame, Telemetry};
use nalgebra::Vector3;

/// Everything the controller is configured with: the vehicle's numbers from its parameter set
/// and the flight software's tuning ([`crate::params::config_from_params`]).
#[derive(Clone, Copy, Debug)]
pub struct ControllerConfig<T: Real, const NS: usize, const NN: usize, const NM: usize> {
    /// Undeformed geometry and strain-sensor layout.
    pub geometry: WingGeometry<T, NS, NN>,
    /// Onboard mass model (wing lumped on the nodes, engines, payload body).
    pub mass: MassModel<T, NM>,
    /// Index of the payload body in `mass` (its mass follows the mission's payload estimate).
    pub payload_body: usize,
    /// Which inertias enter Ω_M (Eq. 13).
    pub rotary_inertia: RotaryInertia,
    /// Node carrying each engine, k = 0 (left tip) … 4 (right tip).
    pub engine_nodes: [usize; ENGINE_COUNT],
    /// Section chord, reference axis and aerodynamic coefficients of the onboard model.
    pub section: SectionProperties<T>,
    /// Air density of the onboard model (kg/m³).
    pub air_density_kg_m3: T,
    /// Gravitational acceleration (m/s²).
    pub gravity_m_s2: T,
    /// Inversion gains and limits (gains and V_c are replaced by each mission upload).
    pub ndi: NdiConfig<T>,
    /// Time constant of the structural-mode low-pass on the mean-axis angular velocity fed to
    /// the inversion (s; 0 = unfiltered, the paper's literal form; [`crate::filter`]). Seed 0.2.
    pub rate_filter_time_constant_s: T,
    /// Onboard mass estimation from the specific-force balance ([`crate::mass`]; beyond the
    /// paper, whose controller knows the mass). Off ([`MassEstimatorConfig::off`]): the
    /// mission's payload is flown. Seed: off.
    pub mass_estimator: MassEstimatorConfig<T>,
    /// Health checks, mode logic, safe law, actuator limits and trim.
    pub supervisor: SupervisorConfig<T>,
    /// Guidance limits (L1 and L_h are replaced by each mission upload).
    pub guidance: GuidanceConfig<T>,
    /// Local origin subtracted from GNSS positions (m) so that f32 keeps millimetres.
    pub gnss_origin_i_m: [f64; 3],
    /// CRC of the vehicle parameter set this configuration was built from (reported in every
    /// telemetry record; 0 for a configuration built otherwise).
    pub params_crc32: u32,
}

impl<T: Real, const NS: usize, const NN: usize, const NM: usize> ControllerConfig<T, NS, NN, NM> {
    /// Every number zero, in `const` contexts: storage for [`Controller::unconfigured`], not a
    /// configuration [`Controller::configure`] accepts.
    pub const fn zero() -> Self {
        Self {
            geometry: WingGeometry::blank(),
            mass: MassModel::blank(),
            payload_body: 0,
            rotary_inertia: RotaryInertia::Include,
            engine_nodes: [0; ENGINE_COUNT],
            section: SectionProperties::zero(),
            air_density_kg_m3: T::ZERO,
            gravity_m_s2: T::ZERO,
            ndi: NdiConfig::zero(),
            rate_filter_time_constant_s: T::ZERO,
            mass_estimator: MassEstimator::blank().config,
            supervisor: SupervisorConfig::zero(),
            guidance: L1Guidance::<T, 1>::blank().config,
            gnss_origin_i_m: [0.0; 3],
            params_crc32: 0,
        }
    }
}

/// Why the controller refused a configuration or a mission.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConfigError {
    /// The geometry or sensor layout is invalid.
    Geometry(GeometryError),
    /// The geometry's node count minus one (its strips) exceeds the strip capacity `NSTRIP`.
    StripCount,
    /// The mass model is invalid or the payload body index is out of range.
    Mass(MassModelError),
    /// An engine node index is out of range.
    EngineNode,
    /// The onboard model cannot be built from the undeformed shape.
    Model(ModelError),
    /// The inversion configuration is invalid.
    Ndi,
    /// Health, mode, safe-law or allocation configuration invalid.
    Supervisor,
    /// The guidance configuration is invalid.
    Guidance,
    /// A mission field is non-finite or out of its physical range.
    Mission,
    /// The mission path is invalid.
    Path(PathError),
    /// Level-flight trim of the onboard model did not converge.
    Trim,
    /// The rate-filter time constant is negative, non-finite or above
    /// [`crate::filter::MAX_TIME_CONSTANT_S`].
    RateFilter,
    /// The mass-estimator settings are invalid ([`MassEstimatorConfig::is_valid`]).
    MassEstimator,
    /// The vehicle parameter set was refused ([`hal::VehicleParams::check`]).
    Params(hal::ParamsError),
    /// A mission arrived before a valid vehicle parameter set.
    Unconfigured,
    /// A different parameter set arrived while flying (the set is fixed once initialised).
    ConfigLocked,
}

impl ConfigError {
    /// Every error, in the order of [`ConfigError::code`] (codes 1 …), with a detail-free
    /// representative of the variants that carry one.
    const TABLE: [(u32, &'static str); 15] = [
        (1, "geometry or sensor layout invalid"),
        (2, "strips (nodes - 1) exceed the strip capacity"),
        (3, "mass model invalid or payload body out of range"),
        (4, "engine node index out of range"),
        (5, "onboard model cannot be built from the undeformed shape"),
        (6, "inversion configuration invalid"),
        (
            7,
            "health, mode, safe-law or allocation configuration invalid",
        ),
        (8, "guidance configuration invalid"),
        (9, "mission field non-finite or out of its physical range"),
        (10, "mission path invalid"),
        (
            11,
            "level-flight trim of the onboard model did not converge",
        ),
        (12, "rate-filter time constant invalid"),
        (13, "mass-estimator settings invalid"),
        (14, "unconfigured: no valid vehicle parameter set"),
        (15, "a different vehicle parameter set while flying"),
    ];

    /// Codes of [`ConfigError::Params`]: this plus the [`hal::ParamsError::code`].
    pub const PARAMS_CODE_BASE: u32 = 100;

    /// A small number naming the variant (1 …), for a flight computer to report over its link
    /// (`hal::BoardReport::refusal_code`); 0 is "no error".
    pub const fn code(&self) -> u32 {
        match self {
            Self::Geometry(_) => 1,
            Self::StripCount => 2,
            Self::Mass(_) => 3,
            Self::EngineNode => 4,
            Self::Model(_) => 5,
            Self::Ndi => 6,
            Self::Supervisor => 7,
            Self::Guidance => 8,
            Self::Mission => 9,
            Self::Path(_) => 10,
            Self::Trim => 11,
            Self::RateFilter => 12,
            Self::MassEstimator => 13,
            Self::Unconfigured => 14,
            Self::ConfigLocked => 15,
            Self::Params(e) => Self::PARAMS_CODE_BASE + e.code(),
        }
    }

    /// What a [`ConfigError::code`] means ("unknown" for a code no variant has).
    pub fn describe_code(code: u32) -> &'static str {
        if let Some(p) = code.checked_sub(Self::PARAMS_CODE_BASE)
            && let Some((e, _, _)) = hal::ParamsError::TABLE.iter().find(|(_, c, _)| *c == p)
        {
            return e.describe();
        }
        Self::TABLE
            .iter()
            .find(|(c, _)| *c == code)
            .map_or("unknown refusal code", |(_, d)| d)
    }
}

/// What one controller step produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutput {
    /// The command for the actuators (finite and within limits, always).
    pub command: ActuatorCommand,
    /// Controller internals for the ground station and the recorder.
    pub telemetry: Telemetry,
}

/// The flight controller with its fixed-size state.
#[derive(Clone, Copy, Debug)]
pub struct Controller<
    T: Real,
    const NS: usize,
    const NN: usize,
    const NM: usize,
    const NSTRIP: usize,
> {
    config: ControllerConfig<T, NS, NN, NM>,
    estimator: FlexibleStateEstimator<T, NS, NN, NM>,
    guidance: L1Guidance<T, MAX_WAYPOINTS>,
    ndi: NdiController<T>,
    supervisor: Supervisor<T>,
    mission: MissionUpload,
    aircraft: RigidAircraft<T, NSTRIP>,
    last_time_ns: Option<u64>,
    last_guidance: Kept<GuidanceOutput<T>>,
    last_ndi: NdiOutput<T>,
    rate_filter: LowPass3<T>,
    standby_retrimmed: bool,
    mass_estimator: MassEstimator<T>,
    /// Payload mass set in the onboard mass model (kg): the mission's, or the estimate's share.
    payload_in_model_kg: T,
    /// The previous step flew the inversion's own (unclamped) controls in Normal mode, so the
    /// onboard model's loads are those applied over the interval just flown.
    last_step_inverted: bool,
    /// A configuration and mission were accepted ([`Controller::configure`]).
    configured: bool,
}

/// Physical ranges accepted in a mission upload.
fn mission_is_valid(m: &MissionUpload) -> bool {
    let finite = [
        m.speed_cmd_m_s,
        m.altitude_cmd_m,
        m.l1_m,
        m.lh_m,
        m.payload_mass_kg,
        m.gains.k_omega_per_s,
        m.gains.k_theta_per_s,
    ]
    .iter()
    .all(|x| x.is_finite());
    finite
        && (1.0..=100.0).contains(&m.speed_cmd_m_s)
        && m.l1_m > 0.0
        && m.lh_m > 0.0
        && (0.0..=10_000.0).contains(&m.payload_mass_kg)
        && m.gains.k_omega_per_s > 0.0
        && m.gains.k_theta_per_s > 0.0
        && m.gains.k_theta_per_s < m.gains.k_omega_per_s
}

impl<T: Real, const NS: usize, const NN: usize, const NM: usize, const NSTRIP: usize>
    Controller<T, NS, NN, NM, NSTRIP>
{
    /// A controller without a configuration: every field zero, built at compile time, so a
    /// flight computer can place it in static storage (`.bss`) and [`Self::configure`] it
    /// there; no copy of the controller ever lives on the stack. Until configured it answers
    /// every frame in Standby with the neutral command and refuses missions.
    pub const fn unconfigured() -> Self {
        Self {
            config: ControllerConfig::zero(),
            estimator: FlexibleStateEstimator::blank(),
            guidance: L1Guidance::blank(),
            ndi: NdiController::blank(),
            supervisor: Supervisor::blank(),
            mission: MissionUpload::EMPTY,
            aircraft: RigidAircraft::blank(),
            last_time_ns: None,
            last_guidance: Kept::empty(GuidanceOutput::zero()),
            last_ndi: NdiOutput::zero(),
            rate_filter: LowPass3::blank(),
            standby_retrimmed: false,
            mass_estimator: MassEstimator::blank(),
            payload_in_model_kg: T::ZERO,
            last_step_inverted: false,
            configured: false,
        }
    }

    /// Build the controller for `config` flying `mission`. The inversion starts from the
    /// level-flight trim of the undeformed shape at the commanded speed; the first Normal step
    /// re-solves on the measured shape.
    pub fn init(
        config: ControllerConfig<T, NS, NN, NM>,
        mission: &MissionUpload,
    ) -> Result<Self, ConfigError> {
        let mut c = Self::unconfigured();
        c.configure(&config, mission)?;
        Ok(c)
    }

    /// Forget the configuration: from here on the controller answers in Standby as
    /// [`Self::unconfigured`] does, until [`Self::configure`] succeeds again.
    pub fn unconfigure(&mut self) {
        self.configured = false;
    }

    /// True once a configuration and mission were accepted.
    pub fn is_configured(&self) -> bool {
        self.configured
    }

    /// [`Self::init`] in place (static storage on a flight computer): every field is reset
    /// where it lives. On an error the controller is left unconfigured.
    pub fn configure(
        &mut self,
        config: &ControllerConfig<T, NS, NN, NM>,
        mission: &MissionUpload,
    ) -> Result<(), ConfigError> {
        self.configured = false;
        let g = &config.geometry;
        if g.node_count == 0 || g.node_count > NN || g.station_count == 0 || g.station_count > NS {
            return Err(ConfigError::Geometry(GeometryError::BadSize));
        }
        // A sensor frame carries at most this many stations; a wider layout could never be read.
        if g.station_count > hal::MAX_STRAIN_STATIONS {
            return Err(ConfigError::Geometry(GeometryError::StationsExceedFrame));
        }
        if g.node_count < 2 || g.node_count - 1 > NSTRIP {
            return Err(ConfigError::StripCount);
        }
        if config.engine_nodes.iter().any(|&n| n >= g.node_count) {
            return Err(ConfigError::EngineNode);
        }
        if !config.ndi.is_valid() {
            return Err(ConfigError::Ndi);
        }
        if !config.guidance.is_valid() {
            return Err(ConfigError::Guidance);
        }
        let rate_filter =
            LowPass3::new(config.rate_filter_time_constant_s).ok_or(ConfigError::RateFilter)?;
        if !config.mass_estimator.is_valid() {
            return Err(ConfigError::MassEstimator);
        }
        // Checked here, in the order of the refusals, as the estimator would check it below.
        config
            .mass
            .validate(config.geometry.node_count.min(NN))
            .map_err(ConfigError::Mass)?;
        let supervisor = Supervisor::new(config.supervisor).map_err(|_| ConfigError::Supervisor)?;
        let path = Path::from_spec(&hal::PathSpec::line([0.0, 0.0], [0.0, 1.0]))
            .map_err(ConfigError::Path)?;
        self.config = *config;
        self.guidance = L1Guidance::new(config.guidance, path);
        self.ndi = NdiController::new(config.ndi, NdiMemory::default());
        self.supervisor = supervisor;
        self.mission = *mission;
        self.aircraft.clear();
        self.last_time_ns = None;
        self.last_guidance.clear();
        self.last_ndi = NdiOutput::default();
        self.rate_filter = rate_filter;
        self.standby_retrimmed = false;
        self.mass_estimator = MassEstimator::new(config.mass_estimator);
        self.payload_in_model_kg = T::cast_f32(mission.payload_mass_kg);
        self.last_step_inverted = false;
        self.complete_init(mission)?;
        self.configured = true;
        Ok(())
    }

    /// The rest of [`Self::configure`]: the mission and the initial trim.
    fn complete_init(&mut self, mission: &MissionUpload) -> Result<(), ConfigError> {
        let c = self;
        // In place: the estimator is most of the controller's size.
        c.estimator
            .reset(c.config.geometry, c.config.mass, c.config.rotary_inertia)
            .map_err(ConfigError::Mass)?;
        c.apply_mission(mission)?;
        // Onboard model of the undeformed shape, at rest, for the initial trim.
        let root = RootMotion::default();
        let ma = &mut c.estimator.mean_axis;
        ma.update(
            &c.estimator.shape.undeformed,
            &[Vector3::zeros(); NN],
            &[Vector3::zeros(); NN],
            &root,
        );
        c.rebuild_onboard_model(Shape::Undeformed)
            .map_err(ConfigError::Model)?;
        let trim =
            crate::ndi::trim_level_flight(&c.aircraft, T::cast_f32(mission.speed_cmd_m_s), 32);
        if !trim.converged {
            return Err(ConfigError::Trim);
        }
        c.ndi.memory = NdiMemory::from_trim(&trim);
        // Standby, safe mode and the command guard fly the onboard trim, not a generic one.
        c.config.supervisor.allocation.trim_thrust_n = trim.controls.thrust_n;
        c.config.supervisor.allocation.trim_elevator_rad = trim.controls.elevator_rad;
        c.supervisor = Supervisor::new(c.config.supervisor).map_err(|_| ConfigError::Trim)?;
        c.last_ndi.controls = trim.controls;
        c.last_ndi.theta_c_rad = trim.theta_rad;
        Ok(())
    }

    /// Replace the active mission (path, commanded speed and altitude, look-forward lengths,
    /// gains, payload estimate). An invalid mission is refused and the active one kept; an
    /// unconfigured controller refuses every mission.
    pub fn upload_mission(&mut self, mission: &MissionUpload) -> Result<(), ConfigError> {
        if !self.configured {
            return Err(ConfigError::Unconfigured);
        }
        self.apply_mission(mission)
    }

    /// [`Self::upload_mission`] without the configuration check (initialisation uses it).
    fn apply_mission(&mut self, mission: &MissionUpload) -> Result<(), ConfigError> {
        if !mission_is_valid(mission) {
            return Err(ConfigError::Mission);
        }
        // Guidance works in the estimator's local frame: remove the GNSS origin from the path.
        let [ox, oy, _] = self.config.gnss_origin_i_m;
        let mut local = mission.path;
        for p in local.points_i_m.iter_mut() {
            let [x, y] = *p;
            *p = [x - ox, y - oy];
        }
        let path = Path::from_spec(&local).map_err(ConfigError::Path)?;
        let mut g = self.config.guidance;
        g.l1_m = T::cast_f32(mission.l1_m);
        g.lh_m = T::cast_f32(mission.lh_m);
        if !g.is_valid() {
            return Err(ConfigError::Guidance);
        }
        let mut n = self.ndi.config;
        n.k_omega_rad_s = T::cast_f32(mission.gains.k_omega_per_s);
        n.k_theta_rad_s = T::cast_f32(mission.gains.k_theta_per_s);
        n.velocity_command_m_s = T::cast_f32(mission.speed_cmd_m_s);
        if !n.is_valid() {
            return Err(ConfigError::Ndi);
        }
        self.estimator
            .mean_axis
            .set_point_mass(
                self.config.payload_body,
                T::cast_f32(mission.payload_mass_kg),
            )
            .map_err(ConfigError::Mass)?;
        self.payload_in_model_kg = T::cast_f32(mission.payload_mass_kg);
        // The mission states the payload: the estimate restarts from it.
        self.mass_estimator.reset();
        self.guidance = L1Guidance::new(g, path);
        self.ndi.config = n;
        self.mission = *mission;
        Ok(())
    }

    /// The active mission.
    pub fn mission(&self) -> &MissionUpload {
        &self.mission
    }

    /// Current mode.
    pub fn mode(&self) -> ControllerMode {
        self.supervisor.mode()
    }

    /// The state estimator (shape and mean axes) after the last step.
    pub fn estimator(&self) -> &FlexibleStateEstimator<T, NS, NN, NM> {
        &self.estimator
    }

    /// The onboard rigid model of the last step's shape.
    pub fn aircraft(&self) -> &RigidAircraft<T, NSTRIP> {
        &self.aircraft
    }

    /// The last inversion output (the trim solution before the first Normal step).
    pub fn last_ndi(&self) -> &NdiOutput<T> {
        &self.last_ndi
    }

    /// The last guidance output (`None` before the first Normal step).
    pub fn last_guidance(&self) -> Option<&GuidanceOutput<T>> {
        self.last_guidance.get()
    }

    /// The filtered mass estimate (kg; `None` while the estimator is off or has no sample).
    pub fn mass_estimate_kg(&self) -> Option<T> {
        self.mass_estimator.estimate_kg()
    }

    /// One control step: the command answering `frame` and the telemetry of the step.
    pub fn step(&mut self, frame: &SensorFrame) -> StepOutput {
        if !self.configured {
            return StepOutput {
                command: ActuatorCommand {
                    answers_seq: frame.seq,
                    time_ns: frame.time_ns,
                    ..ActuatorCommand::NEUTRAL
                },
                telemetry: Telemetry {
                    answers_seq: frame.seq,
                    time_ns: frame.time_ns,
                    mode: ControllerMode::Standby,
                    ..Telemetry::ZERO
                },
            };
        }
        let assessment = self.supervisor.assess(frame, None, true);
        let inverted_before = core::mem::replace(&mut self.last_step_inverted, false);
        let report = assessment.report;
        let mut extra_flags = 0u32;
        let mut demand: Option<ControlDemand<T>> = None;

        // The estimators follow every usable frame (so their filters stay current in
        // HoldLast/Safe); guidance and inversion run only in Normal.
        if report.frame_usable {
            let dt_s = match self.last_time_ns {
                Some(t0) if frame.time_ns > t0 => {
                    T::cast_f64(frame.time_ns.saturating_sub(t0) as f64 * 1e-9)
                }
                _ => T::zero(),
            };
            self.last_time_ns = Some(frame.time_ns);
            let mut kappa = [Vector3::zeros(); NS];
            let mut valid = [false; NS];
            let strain_ok = report.channel_healthy(crate::health::Channel::Strain);
            let mapped = stations_from_hal(
                &self.config.geometry,
                &frame.strain,
                strain_ok,
                &mut kappa,
                &mut valid,
            );
            if mapped.is_ok() {
                let stations = self.config.geometry.station_count;
                for (j, v) in valid.iter_mut().enumerate().take(stations) {
                    let bit = u32::try_from(j)
                        .ok()
                        .and_then(|j| 1u64.checked_shl(j))
                        .unwrap_or(0);
                    *v = *v && (report.strain_station_healthy & bit) != 0;
                }
            }
            let (root, _q_status) =
                RootMotion::<T>::from_sensor_frame(frame, &self.config.gnss_origin_i_m);
            let (_shape_status, ma_status) = self.estimator.update(&kappa, &valid, dt_s, &root);
            // The filter follows every usable frame so that it is current when Normal resumes.
            let omega_filtered_ma = self
                .rate_filter
                .update(&self.estimator.mean_axis.out.omega_ma_ma_rad_s, dt_s);

            if assessment.mode == ControllerMode::Standby
                && !self.standby_retrimmed
                && !ma_status.non_finite_input
            {
                self.retrim_on_measured_shape();
            }
            if assessment.mode == ControllerMode::Normal && !ma_status.non_finite_input {
                let out = &self.estimator.mean_axis.out;
                let [_, _, origin_z_m] = self.config.gnss_origin_i_m;
                // Guidance works in the local frame of the estimator (GNSS origin removed).
                let h_c_local_m = f64::from(self.mission.altitude_cmd_m) - origin_z_m;
                let g = self.guidance.update(
                    &out.position_cg_i_m,
                    &out.velocity_cg_i_m_s,
                    T::cast_f64(h_c_local_m),
                );
                self.last_guidance.set(g);
                if !g.status.has_reference_point() {
                    extra_flags |= command_flags::NO_REFERENCE_POINT;
                }
                if !g.status.is_error() && self.rebuild_onboard_model(Shape::Measured).is_ok() {
                    if inverted_before && report.channel_healthy(Channel::ImuAccel) {
                        self.estimate_mass(frame, dt_s);
                    }
                    let out = &self.estimator.mean_axis.out;
                    let mut inputs = NdiInputs::from_estimates(out, &g);
                    inputs.omega_ma_rad_s = omega_filtered_ma;
                    let n = self.ndi.update_with_dt(&self.aircraft, &inputs, dt_s);
                    self.last_ndi = n;
                    if n.flags.contains(NdiFlags::NEWTON_NOT_CONVERGED) {
                        extra_flags |= command_flags::NEWTON_NOT_CONVERGED;
                    }
                    if n.flags.contains(NdiFlags::MOMENT_SINGULAR)
                        || n.flags.contains(NdiFlags::CONTROL_LIMITED)
                    {
                        extra_flags |= command_flags::MOMENT_INVERSION_DEGRADED;
                    }
                    if !n.flags.contains(NdiFlags::INVALID_INPUT) {
                        demand = Some(ControlDemand::from(n.controls));
                        self.last_step_inverted = !n.flags.contains(NdiFlags::CONTROL_LIMITED);
                    }
                }
            }
        }

        let out = self.supervisor.command(frame, demand.as_ref(), extra_flags);
        StepOutput {
            command: out.command,
            telemetry: self.telemetry(frame, &out.command, report.unhealthy_channels),
        }
    }

    /// Mass estimation ([`crate::mass`]) over the interval just flown. The sample balances the
    /// onboard model's non-gravitational loads (strips and thrusts of the model just built from
    /// this frame's shape, at the estimated
    /// motion, under the last inversion's controls) against the root IMU's specific force. The
    /// payload share of the filtered mass goes into the onboard mass model, and the mean-axis
    /// outputs use it from the next estimator update on.
    fn estimate_mass(&mut self, frame: &SensorFrame, dt_s: T) {
        if !self.mass_estimator.config.is_on() {
            return;
        }
        let ac = &self.aircraft;
        let out = &self.estimator.mean_axis.out;
        let e = &out.euler_ma;
        let motion = Motion {
            velocity_ma_m_s: out.velocity_cg_ma_m_s,
            omega_ma_rad_s: out.omega_ma_ma_rad_s,
            c_ma_i: dcm_from_euler_312(e.psi_rad, e.theta_rad, e.phi_rad),
        };
        let loads = forces_and_moments(ac, &motion, &self.last_ndi.controls);
        let [fx, fy, fz] = frame.imu.specific_force_r_m_s2;
        let f_ma = ac.c_ma_r * Vector3::new(T::cast_f32(fx), T::cast_f32(fy), T::cast_f32(fz));
        let sample = mass_from_specific_force(
            &self.mass_estimator.config,
            &(loads.aero_force_ma_n + loads.thrust_force_ma_n),
            &f_ma,
        );
        // Everything but the payload, as the onboard mass model holds it now.
        let rest_kg = out.mass_kg - self.payload_in_model_kg;
        let mission_kg = rest_kg + T::cast_f32(self.mission.payload_mass_kg);
        let Some(m) = self.mass_estimator.update(sample, mission_kg, dt_s) else {
            return;
        };
        let payload_kg = (m - rest_kg).max(T::zero());
        if self
            .estimator
            .mean_axis
            .set_point_mass(self.config.payload_body, payload_kg)
            .is_ok()
        {
            self.payload_in_model_kg = payload_kg;
        }
    }

    /// Rebuild the onboard rigid model (paper §III.C.2) in place from a shape and the current
    /// mean-axis outputs; an error leaves the previous model.
    fn rebuild_onboard_model(&mut self, which: Shape) -> Result<(), ModelError> {
        let shape = match which {
            Shape::Measured => &self.estimator.shape.shape,
            Shape::Undeformed => &self.estimator.shape.undeformed,
        };
        self.aircraft.set_from_node_shape(
            shape,
            self.config.geometry.nodes(),
            &self.config.engine_nodes,
            &self.config.section,
            &self.estimator.mean_axis.out,
            self.config.air_density_kg_m3,
            self.config.gravity_m_s2,
        )
    }

    /// Standby: re-solve the level-flight trim on the measured (reconstructed) shape, once, and
    /// fly it instead of the undeformed shape's trim from [`Self::init`]. A heavily bent wing
    /// trims at a different flap (seed wing, 181.4 kg: 0.0895 rad against 0.102 rad for the
    /// undeformed shape), and Standby lasts `recovery_frames` frames (2.5 s at 20 Hz): flying
    /// the undeformed trim pitched the heavy flexible wing down by 0.05 rad and cost 2.4 m of
    /// altitude before Normal. Not converged or invalid: the previous trim is kept (and retried
    /// on the next Standby frame). The model is built in place (nothing but Normal steps and
    /// this trim reads it, and every Normal step rebuilds it first).
    fn retrim_on_measured_shape(&mut self) {
        if self.rebuild_onboard_model(Shape::Measured).is_err() {
            return;
        }
        let trim = crate::ndi::trim_level_flight(
            &self.aircraft,
            T::cast_f32(self.mission.speed_cmd_m_s),
            32,
        );
        if !trim.converged {
            return;
        }
        if self
            .supervisor
            .set_trim(trim.controls.thrust_n, trim.controls.elevator_rad)
            .is_err()
        {
            return;
        }
        self.ndi.memory = NdiMemory::from_trim(&trim);
        self.last_ndi.controls = trim.controls;
        self.last_ndi.theta_c_rad = trim.theta_rad;
        self.standby_retrimmed = true;
    }

    fn telemetry(&self, frame: &SensorFrame, cmd: &ActuatorCommand, unhealthy: u32) -> Telemetry {
        let o = &self.estimator.mean_axis.out;
        let n = &self.last_ndi;
        let f = |x: T| {
            let v = x.as_f32();
            if v.is_finite() { v } else { 0.0 }
        };
        let v3 = |v: &Vector3<T>| [f(v.x), f(v.y), f(v.z)];
        let [ox, oy, oz] = self.config.gnss_origin_i_m;
        let pos = |x: T, o: f64| {
            let v = x.as_f64() + o;
            if v.is_finite() { v } else { 0.0 }
        };
        let e = &o.euler_ma;
        let g = self.last_guidance.get();
        let r = &n.euler_rate_demand;
        Telemetry {
            answers_seq: frame.seq,
            mission_id: self.mission.mission_id,
            time_ns: frame.time_ns,
            mode: cmd.mode,
            command_flags: cmd.flags,
            unhealthy_channels: unhealthy,
            cg_position_i_m: [
                pos(o.position_cg_i_m.x, ox),
                pos(o.position_cg_i_m.y, oy),
                pos(o.position_cg_i_m.z, oz),
            ],
            cg_velocity_i_m_s: v3(&o.velocity_cg_i_m_s),
            euler_mi_rad: [f(e.psi_rad), f(e.theta_rad), f(e.phi_rad)],
            omega_ma_rad_s: v3(&o.omega_ma_ma_rad_s),
            mass_kg: f(o.mass_kg),
            lateral_accel_cmd_m_s2: g.map_or(0.0, |g| f(g.accel_lateral_m_s2)),
            eta_rad: g.map_or(0.0, |g| f(g.eta_rad)),
            chi_rad: g.map_or(0.0, |g| f(g.chi_rad)),
            gamma_cmd_rad: g.map_or(0.0, |g| f(g.gamma_c_rad)),
            cross_track_m: g.map_or(0.0, |g| f(g.cross_track_m)),
            euler_cmd_rad: [
                g.map_or(0.0, |g| f(-g.chi_rad)),
                f(n.theta_c_rad),
                f(n.phi_c_rad),
            ],
            euler_rate_cmd_rad_s: [f(r.psi_dot_rad_s), f(r.theta_dot_rad_s), f(r.phi_dot_rad_s)],
            omega_cmd_ma_rad_s: v3(&n.omega_c_ma_rad_s),
            omega_dot_cmd_ma_rad_s2: v3(&n.omega_dot_d_ma_rad_s2),
            thrust_common_n: f(n.controls.thrust_n),
            delta_thrust_n: f(n.controls.delta_thrust_n),
            elevator_rad: f(n.controls.elevator_rad),
            aileron_rad: f(n.controls.aileron_rad),
            newton_iterations: u32::from(n.newton_iterations),
            newton_residual_n: f(n.newton_residual_n),
            step_duration_ns: 0,
            params_crc32: self.config.params_crc32,
        }
    }
}

/// Which reconstruction the onboard model is built from.
#[derive(Clone, Copy)]
enum Shape {
    /// The current one.
    Measured,
    /// The undeformed shape (the initial trim).
    Undeformed,
}
