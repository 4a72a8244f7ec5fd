//! Shared fixtures of the controller tests and benchmark.
// Fixtures measure with nalgebra's own norms (clippy.toml: disallowed-methods is for
// flight code).
#![allow(clippy::disallowed_methods)]
// Each test binary uses its own subset of the fixtures.
#![allow(dead_code)]

use fcs_core::Real;
use fcs_core::controller::{ConfigError, ControllerConfig};
use fcs_core::params::config_from_params;
use fcs_core::vehicle::FlightConfig;
use hal::messages::validity;
use hal::{SensorFrame, VehicleParams};
use std::sync::OnceLock;

/// Light payload of the seed vehicle (kg), 100 lb.
pub const PAYLOAD_LIGHT_KG: f64 = fcs_core::model::seed::SEED_LIGHT_PAYLOAD_KG;
/// Heavy payload of the seed vehicle (kg), 400 lb.
pub const PAYLOAD_HEAVY_KG: f64 = fcs_core::model::seed::SEED_HEAVY_PAYLOAD_KG;

/// The parameter set of `vehicles/<name>` as the host builds it.
pub fn vehicle_params(name: &str) -> VehicleParams {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../vehicles")
        .join(name);
    let file = sil_plant::vehicle_file::VehicleFile::load(&path).unwrap();
    sil_plant::onboard_params::onboard_params(&file).unwrap()
}

/// The seed vehicle's parameter set (`vehicles/flying-wing.toml`).
pub fn seed_params() -> VehicleParams {
    static P: OnceLock<VehicleParams> = OnceLock::new();
    *P.get_or_init(|| vehicle_params("flying-wing.toml"))
}

/// The seed vehicle's configuration in the flight controller.
pub fn seed_config<T: Real>(payload_kg: T) -> FlightConfig<T> {
    config_from_params(&seed_params(), payload_kg).unwrap()
}

/// The seed vehicle's configuration at capacities `NS`, `NN`, `NM`.
pub fn seed_config_with_capacity<T: Real, const NS: usize, const NN: usize, const NM: usize>(
    payload_kg: T,
) -> Result<ControllerConfig<T, NS, NN, NM>, ConfigError> {
    config_from_params(&seed_params(), payload_kg)
}

/// Strain stations of the seed vehicle (m).
pub fn seed_stations() -> Vec<f64> {
    seed_params().stations().to_vec()
}

/// Frame period of the fixtures (20 Hz).
pub const DT_NS: u64 = 50_000_000;

/// A plausible frame of the seed wing in level flight along +Y at 12.19 m/s, pitched 0.05 rad,
/// gently bent (tips up), with a little deterministic variation so that stuck-value checks see
/// live sensors. The controller reaches Normal on a run of these.
pub fn level_flight_frame(k: u64) -> SensorFrame {
    let mut f = SensorFrame::EMPTY;
    f.seq = k as u32;
    f.time_ns = k * DT_NS;
    f.valid = validity::ALL;
    let stations = seed_stations();
    f.strain.station_count = stations.len() as u32;
    f.strain.station_valid = (1u64 << stations.len()) - 1;
    for (j, s) in stations.iter().map(|s| *s as f32).enumerate() {
        f.strain.arc_length_m[j] = s;
        let bend = -2e-3 * (1.0 - s.abs() / 36.576) + 1e-6 * ((k + j as u64) % 7) as f32;
        f.strain.curvature_b_per_m[j] = [1e-5, bend, 1e-6];
        f.strain.temperature_k[j] = 288.0;
    }
    let theta = 0.05f32;
    f.imu.attitude_q_ir = [(theta / 2.0).cos(), (theta / 2.0).sin(), 0.0, 0.0];
    f.imu.angular_rate_r_rad_s = [1e-6 * (k % 5) as f32, 0.0, 1e-6];
    f.imu.specific_force_r_m_s2 = [0.0, 0.0, 9.8];
    f.gnss.position_i_m = [0.0, 12.19 * (k as f64) * (DT_NS as f64 * 1e-9), 0.0];
    f.gnss.velocity_i_m_s = [0.0, 12.19, 0.0];
    f.air = hal::AirData {
        airspeed_m_s: 12.19,
        alpha_rad: theta,
        beta_rad: 0.0,
    };
    f
}
