//! Configuration of the sensor suite: the `[sensors]` table of a vehicle file.
//!
//! Every key carries its unit; every table and key is optional (defaults: ideal sensors — no
//! noise, no bias, no latency, no dropout — and no strain stations). Errors are reported with
//! their key paths through [`crate::strict_toml`].

use crate::strict_toml::{Validate, Validator};
use hal::messages::MAX_STRAIN_STATIONS;
use serde::Deserialize;

/// Largest configurable latency, in control periods (the ring buffer holds this many past
/// samples plus the current one).
pub const MAX_LATENCY_PERIODS: u32 = 15;

/// Default section temperature reported by the strain sensors (ISA sea level, K).
pub const DEFAULT_TEMPERATURE_K: f64 = 288.15;

/// Join a key path prefix and a key (`""` + `a` = `a`, `p` + `a` = `p.a`).
pub(crate) fn key(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

/// Checks of one channel's noise standard deviations (>= 0) and biases (finite).
fn check_errors(
    v: &mut Validator,
    prefix: &str,
    std_key: &str,
    std: &[f64],
    bias_key: &str,
    bias: &[f64],
) {
    for (k, s) in std.iter().enumerate() {
        v.non_negative(&format!("{}[{k}]", key(prefix, std_key)), *s);
    }
    v.finite_all(&key(prefix, bias_key), bias);
}

/// Checks of one channel's latency (<= [`MAX_LATENCY_PERIODS`]) and dropout probability.
fn check_timing(v: &mut Validator, prefix: &str, latency_periods: u32, dropout_probability: f64) {
    if latency_periods > MAX_LATENCY_PERIODS {
        v.error(
            key(prefix, "latency_periods"),
            format!("must be <= {MAX_LATENCY_PERIODS}, got {latency_periods}"),
        );
    }
    v.in_range(
        &key(prefix, "dropout_probability"),
        dropout_probability,
        0.0,
        1.0,
    );
}

/// Defines the configuration of a channel with a 3-component value: Gaussian noise standard
/// deviations and a constant bias per component (unit-suffixed keys), latency and dropout.
macro_rules! vector_channel {
    ($(#[$doc:meta])* $name:ident, $std:ident, $bias:ident, $unit:literal) => {
        $(#[$doc])*
        #[derive(Clone, Debug, Default, PartialEq, Deserialize)]
        #[serde(default)]
        pub struct $name {
            #[doc = concat!("Standard deviation of the additive Gaussian noise per component (", $unit, ").")]
            pub $std: [f64; 3],
            #[doc = concat!("Constant bias added per component (", $unit, ").")]
            pub $bias: [f64; 3],
            /// Latency: the channel reports the sample taken this many control periods ago.
            pub latency_periods: u32,
            /// Probability that the channel's validity bit is cleared in a frame (seeded).
            pub dropout_probability: f64,
        }

        impl $name {
            /// Record every bad value, keys under `prefix`.
            pub fn validate_at(&self, prefix: &str, v: &mut Validator) {
                check_errors(v, prefix, stringify!($std), &self.$std, stringify!($bias), &self.$bias);
                check_timing(v, prefix, self.latency_periods, self.dropout_probability);
            }

            pub(crate) fn params(&self) -> ChannelParams {
                ChannelParams {
                    std: self.$std,
                    bias: self.$bias,
                    latency_periods: self.latency_periods,
                    dropout_probability: self.dropout_probability,
                }
            }
        }
    };
}

vector_channel!(
    /// Root IMU angular rate (R components, rad/s): `[sensors.imu_rate]`.
    ImuRateConfig,
    noise_std_rad_s,
    bias_rad_s,
    "rad/s"
);
vector_channel!(
    /// Root IMU specific force (R components, m/s²): `[sensors.imu_accel]`.
    ImuAccelConfig,
    noise_std_m_s2,
    bias_m_s2,
    "m/s²"
);
vector_channel!(
    /// Attitude solution: noise and bias are a small rotation vector δθ in R components (rad),
    /// applied as C^{IR}_meas = C^{IR} exp(δθ~): `[sensors.attitude]`.
    AttitudeConfig,
    noise_std_rad,
    bias_rad,
    "rad"
);
vector_channel!(
    /// GNSS position (I components, m): `[sensors.gnss_position]`.
    GnssPositionConfig,
    noise_std_m,
    bias_m,
    "m"
);
vector_channel!(
    /// GNSS velocity (I components, m/s): `[sensors.gnss_velocity]`.
    GnssVelocityConfig,
    noise_std_m_s,
    bias_m_s,
    "m/s"
);

/// Air data (`[sensors.air_data]`): noise and bias of airspeed, angle of attack and sideslip.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(default)]
pub struct AirDataConfig {
    /// Standard deviation of the airspeed noise (m/s).
    pub airspeed_noise_std_m_s: f64,
    /// Standard deviation of the angle-of-attack noise (rad).
    pub alpha_noise_std_rad: f64,
    /// Standard deviation of the sideslip noise (rad).
    pub beta_noise_std_rad: f64,
    /// Airspeed bias (m/s).
    pub airspeed_bias_m_s: f64,
    /// Angle-of-attack bias (rad).
    pub alpha_bias_rad: f64,
    /// Sideslip bias (rad).
    pub beta_bias_rad: f64,
    /// Latency in control periods.
    pub latency_periods: u32,
    /// Probability that the air-data validity bit is cleared in a frame.
    pub dropout_probability: f64,
}

impl AirDataConfig {
    /// Record every bad value, keys under `prefix`.
    pub fn validate_at(&self, prefix: &str, v: &mut Validator) {
        for (name, s) in [
            ("airspeed_noise_std_m_s", self.airspeed_noise_std_m_s),
            ("alpha_noise_std_rad", self.alpha_noise_std_rad),
            ("beta_noise_std_rad", self.beta_noise_std_rad),
        ] {
            v.non_negative(&key(prefix, name), s);
        }
        for (name, b) in [
            ("airspeed_bias_m_s", self.airspeed_bias_m_s),
            ("alpha_bias_rad", self.alpha_bias_rad),
            ("beta_bias_rad", self.beta_bias_rad),
        ] {
            v.finite(&key(prefix, name), b);
        }
        check_timing(v, prefix, self.latency_periods, self.dropout_probability);
    }

    pub(crate) fn params(&self) -> ChannelParams {
        ChannelParams {
            std: [
                self.airspeed_noise_std_m_s,
                self.alpha_noise_std_rad,
                self.beta_noise_std_rad,
            ],
            bias: [
                self.airspeed_bias_m_s,
                self.alpha_bias_rad,
                self.beta_bias_rad,
            ],
            latency_periods: self.latency_periods,
            dropout_probability: self.dropout_probability,
        }
    }
}

/// Strain-sensor array (`[sensors.strain]`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default)]
pub struct StrainConfig {
    /// Signed arc lengths of the stations from the root along the undeformed reference line (m),
    /// strictly increasing, at most [`MAX_STRAIN_STATIONS`].
    pub stations_m: Vec<f64>,
    /// Reported section temperature (K), the same at every station.
    pub temperature_k: f64,
    /// Standard deviation of the curvature noise per component `[κ1, κ2, κ3]` (1/m).
    pub curvature_noise_std_per_m: [f64; 3],
    /// Constant curvature bias per component (1/m).
    pub curvature_bias_per_m: [f64; 3],
    /// Latency in control periods.
    pub latency_periods: u32,
    /// Probability that a station's validity bit is cleared in a frame, drawn independently per
    /// station (the array's `STRAIN` bit is cleared only when no station is valid).
    pub dropout_probability: f64,
}

impl Default for StrainConfig {
    fn default() -> Self {
        Self {
            stations_m: Vec::new(),
            temperature_k: DEFAULT_TEMPERATURE_K,
            curvature_noise_std_per_m: [0.0; 3],
            curvature_bias_per_m: [0.0; 3],
            latency_periods: 0,
            dropout_probability: 0.0,
        }
    }
}

impl StrainConfig {
    /// Record every bad value, keys under `prefix`.
    pub fn validate_at(&self, prefix: &str, v: &mut Validator) {
        let p = key(prefix, "stations_m");
        if self.stations_m.len() > MAX_STRAIN_STATIONS {
            v.error(
                p.clone(),
                format!(
                    "at most {MAX_STRAIN_STATIONS} stations, got {}",
                    self.stations_m.len()
                ),
            );
        }
        let mut prev = f64::NEG_INFINITY;
        for (k, s) in self.stations_m.iter().enumerate() {
            let pk = format!("{p}[{k}]");
            if v.finite(&pk, *s) {
                if *s <= prev {
                    v.error(
                        pk,
                        format!("stations must be strictly increasing, {s} after {prev}"),
                    );
                }
                prev = *s;
            }
        }
        v.positive(&key(prefix, "temperature_k"), self.temperature_k);
        check_errors(
            v,
            prefix,
            "curvature_noise_std_per_m",
            &self.curvature_noise_std_per_m,
            "curvature_bias_per_m",
            &self.curvature_bias_per_m,
        );
        check_timing(v, prefix, self.latency_periods, self.dropout_probability);
    }

    pub(crate) fn params(&self) -> ChannelParams {
        ChannelParams {
            std: self.curvature_noise_std_per_m,
            bias: self.curvature_bias_per_m,
            latency_periods: self.latency_periods,
            dropout_probability: self.dropout_probability,
        }
    }
}

/// The whole sensor suite (`[sensors]`).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(default)]
pub struct SensorsConfig {
    /// Seed of every noise and dropout stream (same seed, same snapshots → identical frames).
    pub seed: u64,
    /// Strain-sensor array.
    pub strain: StrainConfig,
    /// IMU angular rate.
    pub imu_rate: ImuRateConfig,
    /// IMU specific force.
    pub imu_accel: ImuAccelConfig,
    /// Attitude solution.
    pub attitude: AttitudeConfig,
    /// GNSS position.
    pub gnss_position: GnssPositionConfig,
    /// GNSS velocity.
    pub gnss_velocity: GnssVelocityConfig,
    /// Air data.
    pub air_data: AirDataConfig,
}

impl SensorsConfig {
    /// Record every bad value, keys under `prefix` (e.g. `"sensors"` inside a vehicle file).
    pub fn validate_at(&self, prefix: &str, v: &mut Validator) {
        self.strain.validate_at(&key(prefix, "strain"), v);
        self.imu_rate.validate_at(&key(prefix, "imu_rate"), v);
        self.imu_accel.validate_at(&key(prefix, "imu_accel"), v);
        self.attitude.validate_at(&key(prefix, "attitude"), v);
        self.gnss_position
            .validate_at(&key(prefix, "gnss_position"), v);
        self.gnss_velocity
            .validate_at(&key(prefix, "gnss_velocity"), v);
        self.air_data.validate_at(&key(prefix, "air_data"), v);
    }
}

impl Validate for SensorsConfig {
    fn validate(&self, v: &mut Validator) {
        self.validate_at("", v);
    }
}

/// One channel's error model in the form the suite uses (components in the channel's order).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct ChannelParams {
    pub std: [f64; 3],
    pub bias: [f64; 3],
    pub latency_periods: u32,
    pub dropout_probability: f64,
}
