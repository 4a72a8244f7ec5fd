//! Sensor models: strain array, root IMU, GNSS and air data from a plant snapshot, producing a
//! `hal::SensorFrame`; truth outputs for the recorder. See `docs/theory/sensors.md`.
//!
//! The contract between the aeroelastic plant and the sensors is [`PlantSnapshot`]: the plant
//! fills one preallocated snapshot per control step with the kinematics of the deformed aircraft,
//! [`SensorSuite::sample`] turns it into the frame the flight software sees (error models:
//! seeded Gaussian noise, constant bias, latency in whole control periods, dropout), and
//! [`TruthSample::from_snapshot`] gives the exact values beside it. Frames, signs and units follow
//! `docs/NOTATION.md`: I inertial (Z up), R root and B local beam frames (1 right, 2 forward,
//! 3 up), `c_ab` maps B components to A.

pub mod config;
pub mod noise;

pub use config::{
    AirDataConfig, AttitudeConfig, DEFAULT_TEMPERATURE_K, GnssPositionConfig, GnssVelocityConfig,
    ImuAccelConfig, ImuRateConfig, MAX_LATENCY_PERIODS, SensorsConfig, StrainConfig,
};

use crate::strict_toml::{FieldError, Validator};
use config::ChannelParams;
use hal::messages::{MAX_STRAIN_STATIONS, SensorFrame, validity};
use nalgebra::{Matrix3, Vector3};
use noise::NoiseStream;
use serde::Serialize;
use std::fmt;

/// Kinematic snapshot of the deformed aircraft at one control step: the sensors' input contract.
///
/// Plain data, allocated once by [`PlantSnapshot::new`] and overwritten in place every step (no
/// allocation in the loop). Nodes are the structural nodes ordered by increasing signed arc
/// length (left tip first, right tip last); elements join consecutive nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantSnapshot {
    /// Plant time of the snapshot (ns since the start of the run); becomes the frame time stamp.
    pub time_ns: u64,
    /// Index of the root node (s = 0); its beam frame is the root frame R.
    pub root_node: usize,
    /// Signed arc length of each node along the undeformed reference line (m; root 0, right
    /// tip positive), increasing.
    pub node_arc_length_m: Vec<f64>,
    /// Inertial position of each node's reference-line point, I components (m).
    pub node_position_i_m: Vec<Vector3<f64>>,
    /// C^{BI} of each node: maps inertial components to the node's local beam components
    /// (`v_b = c_bi v_i`). At the root node this is C^{RI}.
    pub node_c_bi: Vec<Matrix3<f64>>,
    /// Inertial velocity of each node, I components (m/s).
    pub node_velocity_i_m_s: Vec<Vector3<f64>>,
    /// Angular velocity of each node's frame relative to I, components in that node's B (rad/s).
    pub node_omega_b_rad_s: Vec<Vector3<f64>>,
    /// Signed arc length of each element midpoint (m), non-decreasing.
    pub element_arc_length_m: Vec<f64>,
    /// Elastic curvature κ at each element midpoint, midpoint B components (1/m), with the
    /// paper's convention C' = −K~C, K = k + κ (κ1 twist rate, κ2 flat bending — positive bends
    /// the tips down — κ3 edgewise bending).
    pub element_curvature_b_per_m: Vec<Vector3<f64>>,
    /// Specific force (non-gravitational acceleration: inertial acceleration minus gravity) of
    /// the root point, R components (m/s²). In steady level flight ≈ (0, 0, +g).
    pub root_specific_force_r_m_s2: Vector3<f64>,
    /// Velocity of the root point relative to the air (inertial velocity minus wind), R
    /// components (m/s); the air data are computed from it.
    pub root_air_velocity_r_m_s: Vector3<f64>,
    /// Wind velocity at the aircraft, I components (m/s).
    pub wind_i_m_s: Vector3<f64>,
    /// Centre of gravity of the whole aircraft in I (m), if the plant computes it.
    pub cg_position_i_m: Option<Vector3<f64>>,
}

/// An inconsistent [`PlantSnapshot`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SnapshotError {
    /// A per-node or per-element array has the wrong length (name of the field).
    Length(&'static str),
    /// `root_node` is not a node index.
    RootNode,
    /// Element arc lengths are not non-decreasing.
    UnsortedElements,
}

impl fmt::Display for SnapshotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Length(name) => write!(f, "snapshot field {name} has the wrong length"),
            Self::RootNode => write!(f, "snapshot root_node is not a node index"),
            Self::UnsortedElements => write!(f, "snapshot element arc lengths are not sorted"),
        }
    }
}

impl std::error::Error for SnapshotError {}

impl PlantSnapshot {
    /// A snapshot for `node_count` nodes and `element_count` elements: time 0, root node 0,
    /// every node at the origin with identity frame and zero motion, zero curvature, zero
    /// specific force, air velocity and wind, no cg. The plant overwrites it in place.
    pub fn new(node_count: usize, element_count: usize) -> Self {
        Self {
            time_ns: 0,
            root_node: 0,
            node_arc_length_m: vec![0.0; node_count],
            node_position_i_m: vec![Vector3::zeros(); node_count],
            node_c_bi: vec![Matrix3::identity(); node_count],
            node_velocity_i_m_s: vec![Vector3::zeros(); node_count],
            node_omega_b_rad_s: vec![Vector3::zeros(); node_count],
            element_arc_length_m: vec![0.0; element_count],
            element_curvature_b_per_m: vec![Vector3::zeros(); element_count],
            root_specific_force_r_m_s2: Vector3::zeros(),
            root_air_velocity_r_m_s: Vector3::zeros(),
            wind_i_m_s: Vector3::zeros(),
            cg_position_i_m: None,
        }
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.node_position_i_m.len()
    }

    /// Check array lengths, the root index and the element ordering.
    pub fn check(&self) -> Result<(), SnapshotError> {
        let n = self.node_position_i_m.len();
        if self.node_arc_length_m.len() != n {
            return Err(SnapshotError::Length("node_arc_length_m"));
        }
        if self.node_c_bi.len() != n {
            return Err(SnapshotError::Length("node_c_bi"));
        }
        if self.node_velocity_i_m_s.len() != n {
            return Err(SnapshotError::Length("node_velocity_i_m_s"));
        }
        if self.node_omega_b_rad_s.len() != n {
            return Err(SnapshotError::Length("node_omega_b_rad_s"));
        }
        if self.element_curvature_b_per_m.len() != self.element_arc_length_m.len() {
            return Err(SnapshotError::Length("element_curvature_b_per_m"));
        }
        if self.root_node >= n {
            return Err(SnapshotError::RootNode);
        }
        if self
            .element_arc_length_m
            .windows(2)
            .any(|w| w[0].partial_cmp(&w[1]).is_none_or(|o| o.is_gt()))
        {
            return Err(SnapshotError::UnsortedElements);
        }
        Ok(())
    }

    /// C^{RI} (inertial to root components): the root node's beam frame.
    pub fn c_ri(&self) -> Matrix3<f64> {
        self.node_c_bi[self.root_node]
    }

    /// Set `root_air_velocity_r_m_s` from the root's inertial velocity and `wind_i_m_s`
    /// (uniform wind): C^{RI}(V_root − W).
    pub fn set_root_air_velocity_from_wind(&mut self) {
        let v_i = self.node_velocity_i_m_s[self.root_node] - self.wind_i_m_s;
        self.root_air_velocity_r_m_s = self.c_ri() * v_i;
    }

    /// Set `root_specific_force_r_m_s2` from the root's inertial acceleration and the gravity
    /// vector (both I components, m/s²): C^{RI}(a − g).
    pub fn set_root_specific_force(
        &mut self,
        acceleration_i_m_s2: &Vector3<f64>,
        gravity_i_m_s2: &Vector3<f64>,
    ) {
        self.root_specific_force_r_m_s2 = self.c_ri() * (acceleration_i_m_s2 - gravity_i_m_s2);
    }

    /// Elastic curvature at signed arc length `s_m`, interpolated linearly between element
    /// midpoints and held constant beyond the outermost midpoints (B components, 1/m). Zero
    /// without elements.
    pub fn curvature_at(&self, s_m: f64) -> Vector3<f64> {
        interpolate_curvature(
            &self.element_arc_length_m,
            &self.element_curvature_b_per_m,
            s_m,
        )
    }
}

/// Linear interpolation of `kappa` (given at sorted abscissae `s`) at `x`, constant beyond the
/// ends; zero for empty input. Exact for a curvature field linear in s.
pub fn interpolate_curvature(s: &[f64], kappa: &[Vector3<f64>], x: f64) -> Vector3<f64> {
    let n = s.len().min(kappa.len());
    if n == 0 {
        return Vector3::zeros();
    }
    if x <= s[0] {
        return kappa[0];
    }
    if x >= s[n - 1] {
        return kappa[n - 1];
    }
    // First index with s[j] > x; 1 <= j <= n - 1 here.
    let j = s[..n].partition_point(|&sj| sj <= x);
    let (s0, s1) = (s[j - 1], s[j]);
    let w = if s1 > s0 { (x - s0) / (s1 - s0) } else { 0.0 };
    kappa[j - 1] * (1.0 - w) + kappa[j] * w
}

/// Unit quaternion `[w, x, y, z]` (w ≥ 0) of C^{AB}, in the convention of
/// `hal::RootImu::attitude_q_ir` (`v_a = q ⊗ v_b ⊗ q*`), by Shepperd's method (largest of
/// w², x², y², z² first, so no division by a small number).
pub fn quaternion_from_dcm(c: &Matrix3<f64>) -> [f64; 4] {
    let tr = c.trace();
    let q = if tr >= c.m11 && tr >= c.m22 && tr >= c.m33 {
        let w = 0.5 * (1.0 + tr).max(0.0).sqrt();
        let f = 0.25 / w;
        [
            w,
            (c.m32 - c.m23) * f,
            (c.m13 - c.m31) * f,
            (c.m21 - c.m12) * f,
        ]
    } else if c.m11 >= c.m22 && c.m11 >= c.m33 {
        let x = 0.5 * (1.0 + 2.0 * c.m11 - tr).max(0.0).sqrt();
        let f = 0.25 / x;
        [
            (c.m32 - c.m23) * f,
            x,
            (c.m12 + c.m21) * f,
            (c.m13 + c.m31) * f,
        ]
    } else if c.m22 >= c.m33 {
        let y = 0.5 * (1.0 + 2.0 * c.m22 - tr).max(0.0).sqrt();
        let f = 0.25 / y;
        [
            (c.m13 - c.m31) * f,
            (c.m12 + c.m21) * f,
            y,
            (c.m23 + c.m32) * f,
        ]
    } else {
        let z = 0.5 * (1.0 + 2.0 * c.m33 - tr).max(0.0).sqrt();
        let f = 0.25 / z;
        [
            (c.m21 - c.m12) * f,
            (c.m13 + c.m31) * f,
            (c.m23 + c.m32) * f,
            z,
        ]
    };
    let n = q.iter().map(|a| a * a).sum::<f64>().sqrt();
    let s = if q[0] < 0.0 { -1.0 / n } else { 1.0 / n };
    [q[0] * s, q[1] * s, q[2] * s, q[3] * s]
}

/// C^{AB} of the unit quaternion `q_ab = [w, x, y, z]` (inverse of [`quaternion_from_dcm`]; the
/// quaternion is normalised first).
pub fn dcm_from_quaternion(q: &[f64; 4]) -> Matrix3<f64> {
    let n = q.iter().map(|a| a * a).sum::<f64>().sqrt();
    let [w, x, y, z] = q.map(|a| a / n);
    Matrix3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
}

/// 3-1-2 Euler angles `[ψ, θ, φ]` (rad) of C^{RI} = C2(φ) C1(θ) C3(ψ) (docs/NOTATION.md, paper
/// Eq. 18): θ = atan2(C23, √(C21² + C22²)), ψ = atan2(−C21, C22),
/// φ = atan2(C31 cψ + C32 sψ, C11 cψ + C12 sψ).
pub fn euler_312_from_dcm(c_ri: &Matrix3<f64>) -> [f64; 3] {
    let c = c_ri;
    let theta = c.m23.atan2((c.m21 * c.m21 + c.m22 * c.m22).sqrt());
    let psi = (-c.m21).atan2(c.m22);
    let (sp, cp) = psi.sin_cos();
    let phi = (c.m31 * cp + c.m32 * sp).atan2(c.m11 * cp + c.m12 * sp);
    [psi, theta, phi]
}

/// exp(θ~) (Rodrigues): the rotation matrix of the rotation vector θ.
fn exp_so3(t: &Vector3<f64>) -> Matrix3<f64> {
    let a = t.norm();
    let k = t.cross_matrix();
    if a < 1e-8 {
        return Matrix3::identity() + k + 0.5 * k * k;
    }
    Matrix3::identity() + k * (a.sin() / a) + k * k * ((1.0 - a.cos()) / (a * a))
}

/// Air data `(airspeed, alpha, beta)` of an air-relative velocity in R components:
/// |v|, atan2(−v3, v2), asin(v1/|v|) (β = 0 at zero speed).
pub fn air_data_from_velocity(v_r_m_s: &Vector3<f64>) -> (f64, f64, f64) {
    let speed = v_r_m_s.norm();
    let alpha = (-v_r_m_s.z).atan2(v_r_m_s.y);
    let beta = if speed > 0.0 {
        (v_r_m_s.x / speed).clamp(-1.0, 1.0).asin()
    } else {
        0.0
    };
    (speed, alpha, beta)
}

/// Channel index of each validity bit (bit k = 1 << k).
const CHANNELS: usize = 7;
const CH_STRAIN: usize = 0;
const CH_IMU_RATE: usize = 1;
const CH_IMU_ACCEL: usize = 2;
const CH_ATTITUDE: usize = 3;
const CH_GNSS_POSITION: usize = 4;
const CH_GNSS_VELOCITY: usize = 5;
const CH_AIR_DATA: usize = 6;
const _: () = assert!(
    validity::STRAIN == 1 << CH_STRAIN
        && validity::IMU_RATE == 1 << CH_IMU_RATE
        && validity::IMU_ACCEL == 1 << CH_IMU_ACCEL
        && validity::ATTITUDE == 1 << CH_ATTITUDE
        && validity::GNSS_POSITION == 1 << CH_GNSS_POSITION
        && validity::GNSS_VELOCITY == 1 << CH_GNSS_VELOCITY
        && validity::AIR_DATA == 1 << CH_AIR_DATA
);

/// Capacity of the latency ring buffer (current sample plus [`MAX_LATENCY_PERIODS`] past ones).
const HISTORY: usize = MAX_LATENCY_PERIODS as usize + 1;

/// The sensor suite: configuration, noise streams, latency ring buffer and frame counter.
///
/// [`SensorSuite::sample`] is called once per control step with the current snapshot and
/// returns the frame of that step. It does not allocate.
#[derive(Clone, Debug)]
pub struct SensorSuite {
    params: [ChannelParams; CHANNELS],
    /// Station arc lengths (m), the first `template.strain.station_count` in use.
    stations: [f64; MAX_STRAIN_STATIONS],
    streams: [NoiseStream; CHANNELS],
    /// Frame with the configured strain layout and every channel invalid (used for channels
    /// whose latency reaches back before the first sample).
    template: SensorFrame,
    /// Undelayed measured frames, ring buffer; `head` is the latest.
    history: Box<[SensorFrame; HISTORY]>,
    head: usize,
    /// Number of samples taken so far (saturating).
    taken: u64,
    seq: u32,
}

impl SensorSuite {
    /// Build the suite; every configuration error is returned with its key path (relative to
    /// the `[sensors]` table).
    pub fn new(config: &SensorsConfig) -> Result<Self, Vec<FieldError>> {
        let mut v = Validator::new();
        config.validate_at("", &mut v);
        if !v.errors().is_empty() {
            return Err(v.into_errors());
        }
        let mut template = SensorFrame::EMPTY;
        let st = &config.strain;
        template.strain.station_count = st.stations_m.len() as u32;
        for (j, s) in st.stations_m.iter().enumerate() {
            template.strain.arc_length_m[j] = *s as f32;
            template.strain.temperature_k[j] = st.temperature_k as f32;
        }
        let params = [
            config.strain.params(),
            config.imu_rate.params(),
            config.imu_accel.params(),
            config.attitude.params(),
            config.gnss_position.params(),
            config.gnss_velocity.params(),
            config.air_data.params(),
        ];
        let streams = core::array::from_fn(|k| NoiseStream::new(config.seed, k as u64));
        Ok(Self {
            params,
            streams,
            template,
            history: Box::new([template; HISTORY]),
            head: 0,
            taken: 0,
            seq: 0,
            stations: {
                let mut s = [0.0; MAX_STRAIN_STATIONS];
                s[..st.stations_m.len()].copy_from_slice(&st.stations_m);
                s
            },
        })
    }

    /// Sequence number the next frame will carry.
    pub fn next_seq(&self) -> u32 {
        self.seq
    }

    /// Sample every sensor at the snapshot: measure (truth + bias + noise, dropout), store the
    /// measurement in the latency buffer, and assemble the frame from each channel's sample of
    /// `latency_periods` steps ago (invalid while the buffer does not reach that far back).
    /// The frame's `time_ns` is the snapshot time; `seq` counts frames from 0.
    pub fn sample(&mut self, snap: &PlantSnapshot) -> Result<SensorFrame, SnapshotError> {
        snap.check()?;
        self.head = (self.head + 1) % HISTORY;
        let fresh = self.measure(snap);
        self.history[self.head] = fresh;
        self.taken = self.taken.saturating_add(1);

        let mut out = self.template;
        for ch in 0..CHANNELS {
            let k = self.params[ch].latency_periods as usize;
            if (k as u64) < self.taken {
                let src = &self.history[(self.head + HISTORY - k) % HISTORY];
                copy_channel(&mut out, src, ch);
            }
        }
        out.seq = self.seq;
        out.time_ns = snap.time_ns;
        self.seq = self.seq.wrapping_add(1);
        Ok(out)
    }

    /// One undelayed measurement of every channel.
    fn measure(&mut self, snap: &PlantSnapshot) -> SensorFrame {
        let mut f = self.template;
        let mut valid = 0u32;

        // Strain array: curvature at each station, per-station dropout.
        {
            let p = self.params[CH_STRAIN];
            let rng = &mut self.streams[CH_STRAIN];
            let count = f.strain.station_count as usize;
            let mut station_valid = 0u64;
            for j in 0..count {
                let kappa = snap.curvature_at(self.stations[j]);
                for c in 0..3 {
                    f.strain.curvature_b_per_m[j][c] =
                        (kappa[c] + p.bias[c] + rng.gaussian(p.std[c])) as f32;
                }
                f.strain.axial_strain[j] = 0.0;
                if !rng.bernoulli(p.dropout_probability) {
                    station_valid |= 1 << j;
                }
            }
            f.strain.station_valid = station_valid;
            if station_valid != 0 {
                valid |= validity::STRAIN;
            }
        }

        let root = snap.root_node;
        let c_ri = snap.c_ri();
        let omega_r = snap.node_omega_b_rad_s[root];
        f.imu.angular_rate_r_rad_s = self
            .vector(CH_IMU_RATE, &omega_r, &mut valid)
            .map(|x| x as f32);
        f.imu.specific_force_r_m_s2 = self
            .vector(CH_IMU_ACCEL, &snap.root_specific_force_r_m_s2, &mut valid)
            .map(|x| x as f32);

        // Attitude: error rotation δθ (R components) applied on the body side.
        {
            let err = self.vector(CH_ATTITUDE, &Vector3::zeros(), &mut valid);
            let c_ir = c_ri.transpose() * exp_so3(&Vector3::from(err));
            f.imu.attitude_q_ir = quaternion_from_dcm(&c_ir).map(|x| x as f32);
        }

        f.gnss.position_i_m =
            self.vector(CH_GNSS_POSITION, &snap.node_position_i_m[root], &mut valid);
        f.gnss.velocity_i_m_s = self
            .vector(
                CH_GNSS_VELOCITY,
                &snap.node_velocity_i_m_s[root],
                &mut valid,
            )
            .map(|x| x as f32);

        let (speed, alpha, beta) = air_data_from_velocity(&snap.root_air_velocity_r_m_s);
        let air = self.vector(CH_AIR_DATA, &Vector3::new(speed, alpha, beta), &mut valid);
        f.air.airspeed_m_s = air[0] as f32;
        f.air.alpha_rad = air[1] as f32;
        f.air.beta_rad = air[2] as f32;

        f.valid = valid;
        f
    }

    /// Truth + bias + noise of a 3-component channel, and its dropout draw (sets the channel's
    /// validity bit unless dropped).
    fn vector(&mut self, ch: usize, truth: &Vector3<f64>, valid: &mut u32) -> [f64; 3] {
        let p = self.params[ch];
        let rng = &mut self.streams[ch];
        let mut out = [0.0; 3];
        for c in 0..3 {
            out[c] = truth[c] + p.bias[c] + rng.gaussian(p.std[c]);
        }
        if !rng.bernoulli(p.dropout_probability) {
            *valid |= 1 << ch;
        }
        out
    }
}

/// Copy channel `ch` (values and validity bit) from `src` into `out`.
fn copy_channel(out: &mut SensorFrame, src: &SensorFrame, ch: usize) {
    let bit = 1u32 << ch;
    out.valid = (out.valid & !bit) | (src.valid & bit);
    match ch {
        CH_STRAIN => out.strain = src.strain,
        CH_IMU_RATE => out.imu.angular_rate_r_rad_s = src.imu.angular_rate_r_rad_s,
        CH_IMU_ACCEL => out.imu.specific_force_r_m_s2 = src.imu.specific_force_r_m_s2,
        CH_ATTITUDE => out.imu.attitude_q_ir = src.imu.attitude_q_ir,
        CH_GNSS_POSITION => out.gnss.position_i_m = src.gnss.position_i_m,
        CH_GNSS_VELOCITY => out.gnss.velocity_i_m_s = src.gnss.velocity_i_m_s,
        _ => out.air = src.air,
    }
}

/// Exact values beside each sensor frame, for the recorder (f64, no errors, no latency).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TruthSample {
    /// Snapshot time (ns).
    pub time_ns: u64,
    /// Root position in I (m).
    pub root_position_i_m: [f64; 3],
    /// Root velocity in I (m/s).
    pub root_velocity_i_m_s: [f64; 3],
    /// Root attitude: unit quaternion `[w, x, y, z]` mapping R components to I (w ≥ 0).
    pub root_attitude_q_ir: [f64; 4],
    /// Root attitude as 3-1-2 Euler angles `[ψ, θ, φ]` of C^{RI} (rad).
    pub root_euler_312_rad: [f64; 3],
    /// Root angular velocity relative to I, R components (rad/s).
    pub root_omega_r_rad_s: [f64; 3],
    /// Root specific force, R components (m/s²).
    pub root_specific_force_r_m_s2: [f64; 3],
    /// True airspeed of the root (m/s).
    pub airspeed_m_s: f64,
    /// Angle of attack atan2(−v3, v2) of the air-relative root velocity in R (rad).
    pub alpha_rad: f64,
    /// Sideslip asin(v1/|v|) (rad).
    pub beta_rad: f64,
    /// Centre of gravity in I (m), if the plant supplied it.
    pub cg_position_i_m: Option<[f64; 3]>,
    /// Right-tip (last node) position relative to the root, R components (m).
    pub tip_position_r_m: [f64; 3],
    /// Tip deflection: height of the right tip above the root's 1–2 plane, the 3-component of
    /// `tip_position_r_m` (m; positive up).
    pub tip_deflection_m: f64,
}

impl TruthSample {
    /// The truth of a snapshot (which must pass [`PlantSnapshot::check`]).
    pub fn from_snapshot(snap: &PlantSnapshot) -> Result<Self, SnapshotError> {
        snap.check()?;
        let root = snap.root_node;
        let c_ri = snap.c_ri();
        let tip = snap.node_count() - 1;
        let tip_r = c_ri * (snap.node_position_i_m[tip] - snap.node_position_i_m[root]);
        let (airspeed_m_s, alpha_rad, beta_rad) =
            air_data_from_velocity(&snap.root_air_velocity_r_m_s);
        Ok(Self {
            time_ns: snap.time_ns,
            root_position_i_m: snap.node_position_i_m[root].into(),
            root_velocity_i_m_s: snap.node_velocity_i_m_s[root].into(),
            root_attitude_q_ir: quaternion_from_dcm(&c_ri.transpose()),
            root_euler_312_rad: euler_312_from_dcm(&c_ri),
            root_omega_r_rad_s: snap.node_omega_b_rad_s[root].into(),
            root_specific_force_r_m_s2: snap.root_specific_force_r_m_s2.into(),
            airspeed_m_s,
            alpha_rad,
            beta_rad,
            cg_position_i_m: snap.cg_position_i_m.map(Into::into),
            tip_position_r_m: tip_r.into(),
            tip_deflection_m: tip_r.z,
        })
    }
}
