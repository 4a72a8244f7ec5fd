//! The message contract between plant (or flight hardware), flight software and ground/runner.
//!
//! Every type here is plain old data: `#[repr(C)]`, fixed capacity (arrays plus a count), no
//! pointers, `Copy`. That makes each message
//! - zero-copy sendable over iceoryx2 shared memory (feature `host`, `ZeroCopySend`), and
//! - serde-serializable, so the postcard wire codec ([`crate::codec`]) carries the same types over
//!   a serial link to a flight computer.
//!
//! Conventions (see `docs/NOTATION.md`): SI units; the unit is the last part of a field name
//! (`_m`, `_m_s`, `_m_s2`, `_rad`, `_rad_s`, `_n`, `_kg`, `_ns`, `_per_m`); the frame of a vector's
//! components comes before it (`_i` inertial, `_r` root, `_ma` mean axis, `_b` local beam, `_v`
//! heading frame). Inertial Z is up; body-type axes are 1 spanwise to the right, 2 forward, 3 up.
//! Vectors are `[x1, x2, x3]` arrays in the named frame.

use serde::{Deserialize, Serialize};

#[cfg(feature = "host")]
use iceoryx2::prelude::ZeroCopySend;

/// Number of engines on the flying wing (paper §II, Fig. 1).
pub const ENGINE_COUNT: usize = 5;
/// Capacity of the strain-sensor array in a [`SensorFrame`]: a station per element of a
/// 48-element wing, the flight controller's capacity (`fcs_core::vehicle::MAX_STATIONS`).
pub const MAX_STRAIN_STATIONS: usize = 48;
/// Capacity of the waypoint list in a [`PathSpec`].
pub const MAX_WAYPOINTS: usize = 16;
/// Version of this message contract; bumped on any incompatible change and carried in every
/// wire frame header.
pub const CONTRACT_VERSION: u8 = 2;

/// Validity bits of a [`SensorFrame`]: a set bit means the channel holds a fresh, self-tested
/// sample.
pub mod validity {
    /// Strain-sensor array (per-station validity is in [`super::StrainArray::station_valid`]).
    pub const STRAIN: u32 = 1 << 0;
    /// IMU angular rate.
    pub const IMU_RATE: u32 = 1 << 1;
    /// IMU specific force.
    pub const IMU_ACCEL: u32 = 1 << 2;
    /// Attitude solution of the root inertial unit.
    pub const ATTITUDE: u32 = 1 << 3;
    /// GNSS position.
    pub const GNSS_POSITION: u32 = 1 << 4;
    /// GNSS velocity.
    pub const GNSS_VELOCITY: u32 = 1 << 5;
    /// Air data (airspeed, angle of attack, sideslip).
    pub const AIR_DATA: u32 = 1 << 6;
    /// Every channel.
    pub const ALL: u32 =
        STRAIN | IMU_RATE | IMU_ACCEL | ATTITUDE | GNSS_POSITION | GNSS_VELOCITY | AIR_DATA;
}

/// Strain-sensor array along the wing reference line (fibre-optic Bragg gratings or strain-gauge
/// rosettes reduced to section strains at each station).
///
/// Station `j < station_count` is at signed arc length `arc_length_m[j]` from the root (wing
/// centre), positive toward the right tip. Stations are sorted by arc length.
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::StrainArray")
)]
/// On the wire only the stations in use are sent (`crate::strain_wire`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct StrainArray {
    /// Number of stations in use (`<= MAX_STRAIN_STATIONS`).
    pub station_count: u32,
    /// Bit `j` set: station `j` delivered a valid sample this frame.
    pub station_valid: u64,
    /// Signed arc length of each station from the root along the undeformed reference line (m).
    pub arc_length_m: [f32; MAX_STRAIN_STATIONS],
    /// Elastic curvature in the local beam frame B: `[κ1 twist rate, κ2 flat bending, κ3 edgewise
    /// bending]` (1/m), i.e. the change from the undeformed curvature.
    pub curvature_b_per_m: [[f32; 3]; MAX_STRAIN_STATIONS],
    /// Axial strain of the reference line γ11 (dimensionless); ~0 for this wing.
    pub axial_strain: [f32; MAX_STRAIN_STATIONS],
    /// Section temperature at each station (K), for thermal compensation of the gratings.
    pub temperature_k: [f32; MAX_STRAIN_STATIONS],
}

/// Root inertial measurement unit (at the wing centre, aligned with the root frame R).
#[cfg_attr(feature = "host", derive(ZeroCopySend), type_name("flexwing::RootImu"))]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct RootImu {
    /// Angular velocity of R relative to I, components in R (rad/s).
    pub angular_rate_r_rad_s: [f32; 3],
    /// Specific force (non-gravitational acceleration) of the root, components in R (m/s²).
    pub specific_force_r_m_s2: [f32; 3],
    /// Attitude of R from the inertial navigation solution: unit quaternion `[w, x, y, z]` of the
    /// rotation that maps R components to I components (`v_i = q_ir ⊗ v_r ⊗ q_ir*`).
    pub attitude_q_ir: [f32; 4],
}

/// GNSS receiver (antenna at the root reference point).
#[cfg_attr(feature = "host", derive(ZeroCopySend), type_name("flexwing::Gnss"))]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct Gnss {
    /// Root position in the local inertial frame I (m). f64: kilometres at millimetre resolution.
    pub position_i_m: [f64; 3],
    /// Root velocity in I (m/s).
    pub velocity_i_m_s: [f32; 3],
}

/// Air data at the root (a boom probe ahead of the centre section).
#[cfg_attr(feature = "host", derive(ZeroCopySend), type_name("flexwing::AirData"))]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct AirData {
    /// True airspeed (m/s).
    pub airspeed_m_s: f32,
    /// Angle of attack in the root frame: atan2(−v3, v2) of the air-relative root velocity (rad).
    pub alpha_rad: f32,
    /// Sideslip angle: asin(v1/|v|) of the air-relative root velocity in R (rad).
    pub beta_rad: f32,
}

/// One sample of every onboard sensor, published by the plant (or the sensor drivers) at the
/// control rate.
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::SensorFrame")
)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct SensorFrame {
    /// Sequence number, +1 per frame from 0; gaps and duplicates are detected from it.
    pub seq: u32,
    /// Bits of [`validity`]: which channels hold a valid sample.
    pub valid: u32,
    /// Time at which the samples were taken, on the sensor time base (ns since start of run).
    pub time_ns: u64,
    /// Strain-sensor array.
    pub strain: StrainArray,
    /// Root IMU and attitude solution.
    pub imu: RootImu,
    /// GNSS.
    pub gnss: Gnss,
    /// Air data.
    pub air: AirData,
}

/// Operating mode of the flight controller.
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::ControllerMode")
)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[repr(C)]
pub enum ControllerMode {
    /// No mission yet, or not yet initialised: commands hold the configured trim.
    #[default]
    Standby,
    /// Guidance and dynamic inversion active.
    Normal,
    /// An input is unhealthy: the last good command is held (for a bounded number of frames).
    HoldLast,
    /// Failsafe: wings level, constant thrust, until a run of healthy frames.
    Safe,
}

/// Saturation and status flags of an [`ActuatorCommand`].
pub mod command_flags {
    /// At least one engine thrust was clipped to its limits [0, T_max].
    pub const THRUST_SATURATED: u32 = 1 << 0;
    /// At least one flap section was clipped to its deflection limit.
    pub const FLAP_SATURATED: u32 = 1 << 1;
    /// Yaw control saturated: |ΔT| ≥ T/2, an outboard engine at zero thrust (paper §IV.C.2).
    pub const YAW_SATURATED: u32 = 1 << 2;
    /// The force-equation Newton–Raphson solve did not converge this step (fallback used).
    pub const NEWTON_NOT_CONVERGED: u32 = 1 << 3;
    /// The moment-equation inversion was singular or clipped this step.
    pub const MOMENT_INVERSION_DEGRADED: u32 = 1 << 4;
    /// Guidance found no reference point on the path (fallback law used).
    pub const NO_REFERENCE_POINT: u32 = 1 << 5;
    /// A non-finite demand or command value was replaced by a safe one (the saturation flag of
    /// the affected actuator is set as well).
    pub const INPUT_SANITIZED: u32 = 1 << 6;
}

/// Actuator demands, answering one [`SensorFrame`]. Held by the plant over the control interval
/// (zero-order hold).
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::ActuatorCommand")
)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct ActuatorCommand {
    /// `seq` of the sensor frame this command answers.
    pub answers_seq: u32,
    /// Bits of [`command_flags`].
    pub flags: u32,
    /// `time_ns` of the sensor frame this command answers.
    pub time_ns: u64,
    /// Left trailing-edge flap section deflection, positive trailing edge down (rad).
    pub flap_left_rad: f32,
    /// Right trailing-edge flap section deflection, positive trailing edge down (rad).
    pub flap_right_rad: f32,
    /// Thrust of each engine, positive forward along the local axis 2 (N). Index 0 is the left
    /// tip engine (s = −24.384 m), 2 the centre, 4 the right tip (paper's i = −2 … 2).
    pub thrust_n: [f32; ENGINE_COUNT],
    /// Controller mode that produced this command.
    pub mode: ControllerMode,
}

/// Kind of ground path in a [`PathSpec`].
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::PathKind")
)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[repr(C)]
pub enum PathKind {
    /// Infinite straight line through `points_i_m[0]`, directed toward `points_i_m[1]`.
    #[default]
    Line,
    /// Circle centred at `points_i_m[0]` with `radius_m` and `turn`.
    Circle,
    /// Polyline through `points_i_m[0..point_count]`, flown in order.
    Waypoints,
}

/// Turn direction of a circular path, seen from above (inertial Z up).
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::TurnDirection")
)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[repr(C)]
pub enum TurnDirection {
    /// Clockwise seen from above (a right turn).
    #[default]
    Clockwise,
    /// Counter-clockwise seen from above (a left turn).
    CounterClockwise,
}

/// A ground path in the inertial XY plane.
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::PathSpec")
)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct PathSpec {
    /// Which kind of path; decides how the other fields are read.
    pub kind: PathKind,
    /// Turn direction (circles only).
    pub turn: TurnDirection,
    /// Number of points in use in `points_i_m` (line: 2, circle: 1, waypoints: 2…16).
    pub point_count: u32,
    /// Circle radius (m); unused for the other kinds.
    pub radius_m: f64,
    /// Path points `[X, Y]` in I (m).
    #[serde(with = "crate::fixed_array")]
    pub points_i_m: [[f64; 2]; MAX_WAYPOINTS],
}

/// Controller gains of the multistep dynamic inversion (paper §IV.B.2).
#[cfg_attr(feature = "host", derive(ZeroCopySend), type_name("flexwing::Gains"))]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct Gains {
    /// Angular-rate loop gain K_Ω of Eq. (24) (1/s); paper default 1.
    pub k_omega_per_s: f32,
    /// Attitude loop gain K_θ of Eqs. (21)–(23) (1/s); paper default 0.1.
    pub k_theta_per_s: f32,
}

/// A mission, uploaded by the ground station (the runner) to the flight software. A new upload
/// replaces the active mission.
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::MissionUpload")
)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct MissionUpload {
    /// Mission identifier, echoed in telemetry.
    pub mission_id: u32,
    /// Commanded airspeed V_c (m/s); paper default 12.19.
    pub speed_cmd_m_s: f32,
    /// Commanded altitude h_c (inertial Z, m).
    pub altitude_cmd_m: f32,
    /// Look-forward length L1 of the lateral guidance, Eq. (16) (m); paper default 1219.
    pub l1_m: f32,
    /// Look-forward length L_h of the altitude law, Eq. (17) (m); paper default 1219.
    pub lh_m: f32,
    /// Payload mass estimate for the onboard mass model (kg).
    pub payload_mass_kg: f32,
    /// Inner-loop gains.
    pub gains: Gains,
    /// Commanded ground path.
    pub path: PathSpec,
}

/// Controller internals of one step, for the ground station and the SIL recorder.
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::Telemetry")
)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct Telemetry {
    /// `seq` of the sensor frame this step answered.
    pub answers_seq: u32,
    /// Active mission id.
    pub mission_id: u32,
    /// Sensor time of the step (ns).
    pub time_ns: u64,
    /// Controller mode after the step.
    pub mode: ControllerMode,
    /// Bits of [`command_flags`] of the emitted command.
    pub command_flags: u32,
    /// Health bits: a set bit marks an unhealthy input channel (bit layout of [`validity`]).
    pub unhealthy_channels: u32,
    /// Centre-of-gravity position in I (m).
    pub cg_position_i_m: [f64; 3],
    /// Centre-of-gravity velocity V_cg (Eq. 12), components in I (m/s).
    pub cg_velocity_i_m_s: [f32; 3],
    /// Mean-axis 3-1-2 Euler angles `[ψ_mi, θ_mi, φ_mi]` (rad).
    pub euler_mi_rad: [f32; 3],
    /// Mean-axis angular velocity Ω_M (Eq. 13), components in MA (rad/s).
    pub omega_ma_rad_s: [f32; 3],
    /// Total mass of the onboard model (kg).
    pub mass_kg: f32,
    /// Guidance: demanded lateral acceleration a_l^d of Eq. (16), positive to the right of the
    /// ground track (m/s²).
    pub lateral_accel_cmd_m_s2: f32,
    /// Guidance: η, angle from ground velocity to the reference point (rad).
    pub eta_rad: f32,
    /// Guidance: ground-track heading χ = atan2(V_X, V_Y) (rad).
    pub chi_rad: f32,
    /// Guidance: commanded flight-path angle γ_c of Eq. (17) (rad).
    pub gamma_cmd_rad: f32,
    /// Guidance: signed cross-track distance (m), positive when the path is to the right.
    pub cross_track_m: f32,
    /// Commanded mean-axis Euler angles `[ψ, θ_mi_c, φ_mi_c]` from the force inversion (rad);
    /// ψ entry holds −χ, the heading target of Eq. (23).
    pub euler_cmd_rad: [f32; 3],
    /// Demanded Euler-angle rates `[ψ̇, θ̇, φ̇]` of Eqs. (21)–(23) (rad/s).
    pub euler_rate_cmd_rad_s: [f32; 3],
    /// Commanded angular velocity Ω_Mc from Eq. (18), MA components (rad/s).
    pub omega_cmd_ma_rad_s: [f32; 3],
    /// Demanded angular acceleration of Eq. (24), MA components (rad/s²).
    pub omega_dot_cmd_ma_rad_s2: [f32; 3],
    /// NDI solution: common thrust per engine T (N).
    pub thrust_common_n: f32,
    /// NDI solution: differential thrust step ΔT (N); engine i gets T + i ΔT.
    pub delta_thrust_n: f32,
    /// NDI solution: elevator (symmetric flap) δe (rad).
    pub elevator_rad: f32,
    /// NDI solution: aileron (differential flap) δa (rad).
    pub aileron_rad: f32,
    /// Newton–Raphson iterations used by the force inversion.
    pub newton_iterations: u32,
    /// Final residual norm of the force inversion (N).
    pub newton_residual_n: f32,
    /// Wall-clock duration of the controller step as measured by the flight software (ns).
    pub step_duration_ns: u32,
    /// CRC of the vehicle parameter set flown ([`crate::VehicleParams::crc32`]); 0 while
    /// unconfigured.
    pub params_crc32: u32,
}

/// What the executive of a flight computer (a PIL board or flight hardware) is doing.
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::BoardState")
)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[repr(C)]
pub enum BoardState {
    /// Up, holding no valid vehicle parameter set: flies nothing, answers frames in Standby.
    #[default]
    Unconfigured,
    /// The last parameter set was refused (`refusal_code`); still unconfigured.
    ParamsRefused,
    /// Holding a valid parameter set, waiting for the first mission (the controller is
    /// initialised with it).
    WaitingForMission,
    /// The controller is initialised and answers every sensor frame.
    Running,
    /// The last mission was refused at initialisation; still waiting for a valid one.
    MissionRefused,
}

/// The executive's own figures, sent by a flight computer after initialisation and after every
/// step: what a processor-in-the-loop run reports about the target (step cost, stack).
///
/// Times are in ticks of the board's cycle or timer clock (`clock_hz`): the board does not know
/// how its clock relates to instructions (on an emulator that is the host's business).
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::BoardReport")
)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[repr(C)]
pub struct BoardReport {
    /// `seq` of the sensor frame stepped last (0 before the first).
    pub answers_seq: u32,
    /// Executive state.
    pub state: BoardState,
    /// Code of the last refusal of a mission or configuration (0: none); the flight software's
    /// error table names it.
    pub refusal_code: u32,
    /// Tick rate of `init_ticks` and `step_ticks` (Hz).
    pub clock_hz: u32,
    /// Ticks spent initialising the controller (last initialisation).
    pub init_ticks: u32,
    /// Ticks of the last controller step (frame decoded to command ready, no I/O).
    pub step_ticks: u32,
    /// Controller steps since initialisation.
    pub steps: u32,
    /// Deepest stack use since reset (bytes), measured by painting.
    pub stack_peak_bytes: u32,
    /// Size of the stack region (bytes).
    pub stack_size_bytes: u32,
    /// Wire frames rejected by the decoder (corrupted, wrong version ...).
    pub frames_rejected: u32,
    /// Missions refused since reset (invalid uploads).
    pub missions_refused: u32,
}

impl StrainArray {
    /// An empty array (no stations).
    pub const EMPTY: Self = Self {
        station_count: 0,
        station_valid: 0,
        arc_length_m: [0.0; MAX_STRAIN_STATIONS],
        curvature_b_per_m: [[0.0; 3]; MAX_STRAIN_STATIONS],
        axial_strain: [0.0; MAX_STRAIN_STATIONS],
        temperature_k: [0.0; MAX_STRAIN_STATIONS],
    };
}

impl SensorFrame {
    /// A frame with every channel invalid and every value zero (identity attitude).
    pub const EMPTY: Self = Self {
        seq: 0,
        valid: 0,
        time_ns: 0,
        strain: StrainArray::EMPTY,
        imu: RootImu {
            angular_rate_r_rad_s: [0.0; 3],
            specific_force_r_m_s2: [0.0; 3],
            attitude_q_ir: [1.0, 0.0, 0.0, 0.0],
        },
        gnss: Gnss {
            position_i_m: [0.0; 3],
            velocity_i_m_s: [0.0; 3],
        },
        air: AirData {
            airspeed_m_s: 0.0,
            alpha_rad: 0.0,
            beta_rad: 0.0,
        },
    };
}

impl Default for SensorFrame {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl ActuatorCommand {
    /// All actuators neutral (zero thrust, zero flap), standby mode.
    pub const NEUTRAL: Self = Self {
        answers_seq: 0,
        flags: 0,
        time_ns: 0,
        flap_left_rad: 0.0,
        flap_right_rad: 0.0,
        thrust_n: [0.0; ENGINE_COUNT],
        mode: ControllerMode::Standby,
    };
}

impl Default for ActuatorCommand {
    fn default() -> Self {
        Self::NEUTRAL
    }
}

impl PathSpec {
    /// The infinite straight line through `from` directed toward `to` (inertial XY, m).
    pub fn line(from_i_m: [f64; 2], to_i_m: [f64; 2]) -> Self {
        let mut points_i_m = [[0.0; 2]; MAX_WAYPOINTS];
        points_i_m[0] = from_i_m;
        points_i_m[1] = to_i_m;
        Self {
            kind: PathKind::Line,
            turn: TurnDirection::Clockwise,
            point_count: 2,
            radius_m: 0.0,
            points_i_m,
        }
    }

    /// A circle with the given centre (inertial XY, m), radius (m) and direction.
    pub fn circle(centre_i_m: [f64; 2], radius_m: f64, turn: TurnDirection) -> Self {
        let mut points_i_m = [[0.0; 2]; MAX_WAYPOINTS];
        points_i_m[0] = centre_i_m;
        Self {
            kind: PathKind::Circle,
            turn,
            point_count: 1,
            radius_m,
            points_i_m,
        }
    }

    /// A waypoint polyline; points beyond [`MAX_WAYPOINTS`] are ignored (the count says how many
    /// were taken).
    pub fn waypoints(points: &[[f64; 2]]) -> Self {
        let mut points_i_m = [[0.0; 2]; MAX_WAYPOINTS];
        let mut count = 0u32;
        for (slot, p) in points_i_m.iter_mut().zip(points.iter()) {
            *slot = *p;
            count += 1;
        }
        Self {
            kind: PathKind::Waypoints,
            turn: TurnDirection::Clockwise,
            point_count: count,
            radius_m: 0.0,
            points_i_m,
        }
    }
}

impl Default for Gains {
    /// The paper's gains: K_Ω = 1 rad/s, K_θ = 0.1 rad/s (§IV.B.2).
    fn default() -> Self {
        Self {
            k_omega_per_s: 1.0,
            k_theta_per_s: 0.1,
        }
    }
}

impl MissionUpload {
    /// Every field zero (no valid mission: a controller refuses it), in `const` contexts.
    pub const EMPTY: Self = Self {
        mission_id: 0,
        speed_cmd_m_s: 0.0,
        altitude_cmd_m: 0.0,
        l1_m: 0.0,
        lh_m: 0.0,
        payload_mass_kg: 0.0,
        gains: Gains {
            k_omega_per_s: 0.0,
            k_theta_per_s: 0.0,
        },
        path: PathSpec {
            kind: PathKind::Line,
            turn: TurnDirection::Clockwise,
            point_count: 0,
            radius_m: 0.0,
            points_i_m: [[0.0; 2]; MAX_WAYPOINTS],
        },
    };
}

impl Default for MissionUpload {
    /// The paper's defaults: V_c = 12.19 m/s, L1 = L_h = 1219 m, straight line along +Y through
    /// the origin at zero altitude, light payload 45.35 kg.
    fn default() -> Self {
        Self {
            mission_id: 0,
            speed_cmd_m_s: 12.19,
            altitude_cmd_m: 0.0,
            l1_m: 1219.0,
            lh_m: 1219.0,
            payload_mass_kg: 45.35,
            gains: Gains::default(),
            path: PathSpec::line([0.0, 0.0], [0.0, 1.0]),
        }
    }
}

impl Telemetry {
    /// All-zero telemetry (identity attitude, standby).
    pub const ZERO: Self = Self {
        answers_seq: 0,
        mission_id: 0,
        time_ns: 0,
        mode: ControllerMode::Standby,
        command_flags: 0,
        unhealthy_channels: 0,
        cg_position_i_m: [0.0; 3],
        cg_velocity_i_m_s: [0.0; 3],
        euler_mi_rad: [0.0; 3],
        omega_ma_rad_s: [0.0; 3],
        mass_kg: 0.0,
        lateral_accel_cmd_m_s2: 0.0,
        eta_rad: 0.0,
        chi_rad: 0.0,
        gamma_cmd_rad: 0.0,
        cross_track_m: 0.0,
        euler_cmd_rad: [0.0; 3],
        euler_rate_cmd_rad_s: [0.0; 3],
        omega_cmd_ma_rad_s: [0.0; 3],
        omega_dot_cmd_ma_rad_s2: [0.0; 3],
        thrust_common_n: 0.0,
        delta_thrust_n: 0.0,
        elevator_rad: 0.0,
        aileron_rad: 0.0,
        newton_iterations: 0,
        newton_residual_n: 0.0,
        step_duration_ns: 0,
        params_crc32: 0,
    };
}

impl Default for Telemetry {
    fn default() -> Self {
        Self::ZERO
    }
}
