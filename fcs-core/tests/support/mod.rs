//! Shared fixtures of the controller tests and benchmark.
// Fixtures measure with nalgebra's own norms (clippy.toml: disallowed-methods is for
// flight code).
#![allow(clippy::disallowed_methods)]

use fcs_core::vehicle::{self, STATION_COUNT};
use hal::SensorFrame;
use hal::messages::validity;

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
    f.strain.station_count = STATION_COUNT as u32;
    f.strain.station_valid = (1u32 << STATION_COUNT) - 1;
    for (j, s) in vehicle::station_arc_lengths::<f32>().iter().enumerate() {
        f.strain.arc_length_m[j] = *s;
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
