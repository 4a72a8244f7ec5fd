//! The valid inputs every mutator starts from: the shipped vehicles' parameter sets, plausible
//! sensor frames, and controllers flying the seed vehicle in each mode.

use fcs_core::Real;
use fcs_core::vehicle::{FlightConfig, FlightController, flight_config};
use hal::messages::validity;
use hal::{
    ActuatorCommand, ControllerMode, MissionUpload, PathSpec, SensorFrame, TurnDirection,
    VehicleParams,
};
use std::path::{Path, PathBuf};

/// Frame period of the fixtures (20 Hz, the scenarios' control rate).
pub const DT_NS: u64 = 50_000_000;
/// Light payload of the seed vehicle (kg).
pub const PAYLOAD_KG: f32 = 45.35;

/// The repository root (scenarios, vehicles, campaigns live under it).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The parameter set of `vehicles/<name>` as the host builds it for the flight software.
pub fn vehicle_params(name: &str) -> Result<VehicleParams, String> {
    let path = repo_root().join("vehicles").join(name);
    let file = sil_plant::vehicle_file::VehicleFile::load(&path).map_err(|e| e.to_string())?;
    sil_plant::onboard_params::onboard_params(&file).map_err(|e| e.to_string())
}

/// A plausible frame of a wing with strain stations at `stations_m` in level flight along +Y
/// at 12.19 m/s, pitched 0.05 rad, gently bent, with a little deterministic variation so that
/// stuck-value checks see live sensors. The controller reaches Normal on a run of these.
pub fn level_flight_frame(stations_m: &[f64], k: u64) -> SensorFrame {
    let mut f = SensorFrame::EMPTY;
    f.seq = k as u32;
    f.time_ns = k * DT_NS;
    f.valid = validity::ALL;
    let n = stations_m.len().min(hal::MAX_STRAIN_STATIONS);
    f.strain.station_count = n as u32;
    f.strain.station_valid = if n >= 64 { u64::MAX } else { (1u64 << n) - 1 };
    let half_span_m = stations_m
        .iter()
        .fold(1.0f64, |m, s| m.max(s.abs()))
        .max(1.0) as f32;
    for (j, s) in stations_m.iter().take(n).map(|s| *s as f32).enumerate() {
        f.strain.arc_length_m[j] = s;
        let bend =
            -2e-3 * (1.0 - s.abs() / (1.05 * half_span_m)) + 1e-6 * ((k + j as u64) % 7) as f32;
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

/// Actuator limits of a configuration: thrust in `[0, thrust_max_n]`, flaps within
/// `±flap_limit_rad`.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Largest thrust of one engine (N).
    pub thrust_max_n: f32,
    /// Largest flap deflection (rad).
    pub flap_limit_rad: f32,
}

impl Limits {
    /// The limits a configuration flies.
    pub fn of<T: Real>(cfg: &FlightConfig<T>) -> Self {
        let a = &cfg.supervisor.allocation;
        Self {
            thrust_max_n: a.thrust_max_n.as_f32(),
            flap_limit_rad: a.flap_limit_rad.as_f32(),
        }
    }

    /// Every command is finite, within the limits, and answers `frame`.
    pub fn check(&self, cmd: &ActuatorCommand, frame: &SensorFrame) -> Result<(), String> {
        if cmd.answers_seq != frame.seq || cmd.time_ns != frame.time_ns {
            return Err(format!(
                "command answers seq {} t {} ns, frame was seq {} t {} ns",
                cmd.answers_seq, cmd.time_ns, frame.seq, frame.time_ns
            ));
        }
        for (k, t) in cmd.thrust_n.iter().enumerate() {
            if !(t.is_finite() && (0.0..=self.thrust_max_n).contains(t)) {
                return Err(format!(
                    "thrust_n[{k}] = {t} outside [0, {}] N",
                    self.thrust_max_n
                ));
            }
        }
        for (name, d) in [
            ("flap_left_rad", cmd.flap_left_rad),
            ("flap_right_rad", cmd.flap_right_rad),
        ] {
            if !(d.is_finite() && d.abs() <= self.flap_limit_rad * (1.0 + 1e-6)) {
                return Err(format!("{name} = {d} outside ±{} rad", self.flap_limit_rad));
            }
        }
        Ok(())
    }
}

/// A controller state to start cases from, with the index of the next clean frame.
#[derive(Clone, Copy)]
pub struct Flying<T: Real> {
    /// The controller.
    pub controller: FlightController<T>,
    /// Index of the next clean frame ([`level_flight_frame`]).
    pub next_frame: u64,
}

/// The shared, read-only inputs of the controller, mission and parameter mutators.
pub struct Fixture {
    /// Parameter sets of the shipped vehicles (seed wing first).
    pub params: Vec<VehicleParams>,
    /// Seed-wing configuration (f32) and its limits.
    pub config_f32: FlightConfig<f32>,
    /// Seed-wing configuration (f64).
    pub config_f64: FlightConfig<f64>,
    /// Limits of the seed configuration.
    pub limits: Limits,
    /// Strain stations of the seed wing (m).
    pub stations_m: Vec<f64>,
    /// f32 controllers of the seed wing: Normal on a circle, Normal on waypoints, freshly
    /// initialised (Standby), Safe after a long fault.
    pub flying_f32: Vec<Flying<f32>>,
    /// An f64 controller of the seed wing, Normal on a circle.
    pub flying_f64: Vec<Flying<f64>>,
    /// The missions those controllers fly.
    pub missions: Vec<MissionUpload>,
}

fn run_clean<T: Real>(
    c: &mut FlightController<T>,
    stations_m: &[f64],
    from: u64,
    n: u64,
) -> Result<u64, String> {
    let mut k = from;
    while k < from + n {
        let out = c.step(&level_flight_frame(stations_m, k));
        if !out.command.thrust_n.iter().all(|t| t.is_finite()) {
            return Err(format!("fixture: non-finite command on clean frame {k}"));
        }
        k += 1;
    }
    Ok(k)
}

/// The paper's missions the fixtures fly: a clockwise 3048-m circle, a waypoint polyline and
/// the default straight line.
pub fn seed_missions() -> Vec<MissionUpload> {
    vec![
        MissionUpload {
            mission_id: 1,
            path: PathSpec::circle([3048.0, 0.0], 3048.0, TurnDirection::Clockwise),
            ..MissionUpload::default()
        },
        MissionUpload {
            mission_id: 2,
            path: PathSpec::waypoints(&[
                [0.0, 0.0],
                [0.0, 2000.0],
                [1500.0, 3500.0],
                [3000.0, 3500.0],
            ]),
            altitude_cmd_m: 12.19,
            ..MissionUpload::default()
        },
        MissionUpload {
            mission_id: 3,
            ..MissionUpload::default()
        },
    ]
}

impl Fixture {
    /// Build the fixture: load the shipped vehicles, configure and fly the controllers into
    /// their modes. An error here is a broken fixture, not a fuzz finding.
    pub fn new() -> Result<Self, String> {
        let params = vec![
            vehicle_params("flying-wing.toml")?,
            vehicle_params("patil-hodges-2006.toml")?,
        ];
        let seed = params[0];
        let config_f32 = flight_config::<f32>(&seed, PAYLOAD_KG).map_err(|e| format!("{e:?}"))?;
        let config_f64 =
            flight_config::<f64>(&seed, f64::from(PAYLOAD_KG)).map_err(|e| format!("{e:?}"))?;
        let limits = Limits::of(&config_f32);
        let stations_m = seed.stations().to_vec();
        let missions = seed_missions();
        let init32 = |m: &MissionUpload| {
            FlightController::<f32>::init(config_f32, m).map_err(|e| format!("fixture init: {e:?}"))
        };
        let mut flying_f32 = Vec::new();
        for (mission, mode) in [
            (&missions[0], ControllerMode::Normal),
            (&missions[1], ControllerMode::Normal),
        ] {
            let mut c = init32(mission)?;
            let k = run_clean(&mut c, &stations_m, 0, 80)?;
            if c.mode() != mode {
                return Err(format!("fixture: mode {:?} after 80 frames", c.mode()));
            }
            flying_f32.push(Flying {
                controller: c,
                next_frame: k,
            });
        }
        flying_f32.push(Flying {
            controller: init32(&missions[2])?,
            next_frame: 0,
        });
        let mut safe = flying_f32[0];
        let mut k = safe.next_frame;
        for _ in 0..20 {
            let mut f = level_flight_frame(&stations_m, k);
            f.imu.attitude_q_ir = [f32::NAN; 4];
            safe.controller.step(&f);
            k += 1;
        }
        if safe.controller.mode() != ControllerMode::Safe {
            return Err(format!(
                "fixture: {:?} after a fault",
                safe.controller.mode()
            ));
        }
        safe.next_frame = k;
        flying_f32.push(safe);
        let mut c64 = FlightController::<f64>::init(config_f64, &missions[0])
            .map_err(|e| format!("fixture init f64: {e:?}"))?;
        let k = run_clean(&mut c64, &stations_m, 0, 80)?;
        let flying_f64 = vec![Flying {
            controller: c64,
            next_frame: k,
        }];
        Ok(Self {
            params,
            config_f32,
            config_f64,
            limits,
            stations_m,
            flying_f32,
            flying_f64,
            missions,
        })
    }
}
