//! End to end across crates: the flight controller (`fcs-core`) served through the HAL traits
//! over the serial wire codec (`hal::serial`), as a flight computer would be on its UART, gives
//! bit-identical commands to calling it directly — the codec and the link lose nothing.

use fcs_core::vehicle::{self, FlightController, STATION_COUNT};
use hal::messages::validity;
use hal::serial::{ByteStream, SerialLink};
use hal::traits::{ActuatorSink, GroundLink, MonotonicClock, SensorSource};
use hal::{ActuatorCommand, MissionUpload, PathSpec, SensorFrame, TurnDirection};
use std::cell::{Cell, RefCell};
use std::collections::VecDeque;
use std::rc::Rc;

#[derive(Clone)]
struct Pipe {
    rx: Rc<RefCell<VecDeque<u8>>>,
    tx: Rc<RefCell<VecDeque<u8>>>,
}

impl ByteStream for Pipe {
    type Error = ();
    fn read_byte(&mut self) -> Result<Option<u8>, ()> {
        Ok(self.rx.borrow_mut().pop_front())
    }
    fn write_bytes(&mut self, bytes: &[u8]) -> Result<(), ()> {
        self.tx.borrow_mut().extend(bytes.iter().copied());
        Ok(())
    }
}

#[derive(Default)]
struct TickClock(Cell<u64>);
impl MonotonicClock for TickClock {
    fn now_ns(&self) -> u64 {
        self.0.set(self.0.get() + 1_000);
        self.0.get()
    }
}

fn frame(k: u64) -> SensorFrame {
    let mut f = SensorFrame::EMPTY;
    f.seq = k as u32;
    f.time_ns = k * 50_000_000;
    f.valid = validity::ALL;
    f.strain.station_count = STATION_COUNT as u32;
    f.strain.station_valid = (1u32 << STATION_COUNT) - 1;
    for (j, s) in vehicle::station_arc_lengths::<f32>().iter().enumerate() {
        f.strain.arc_length_m[j] = *s;
        f.strain.curvature_b_per_m[j] = [0.0, -1e-3 + 1e-6 * ((k + j as u64) % 5) as f32, 0.0];
        f.strain.temperature_k[j] = 288.0;
    }
    f.imu.attitude_q_ir = [0.9997, 0.025, 0.0, 0.0];
    f.imu.angular_rate_r_rad_s = [1e-6 * (k % 3) as f32, 0.0, 0.0];
    f.gnss.position_i_m = [0.0, 0.6095 * k as f64, 0.0];
    f.gnss.velocity_i_m_s = [0.0, 12.19, 0.0];
    f.air = hal::AirData {
        airspeed_m_s: 12.19,
        alpha_rad: 0.05,
        beta_rad: 0.0,
    };
    f
}

#[test]
fn controller_over_the_serial_link_matches_direct_calls_bit_for_bit() {
    let mission = MissionUpload {
        mission_id: 7,
        path: PathSpec::circle([3048.0, 0.0], 3048.0, TurnDirection::Clockwise),
        ..MissionUpload::default()
    };
    let a_to_b = Rc::new(RefCell::new(VecDeque::new()));
    let b_to_a = Rc::new(RefCell::new(VecDeque::new()));
    let mut ground = SerialLink::new(
        Pipe {
            rx: b_to_a.clone(),
            tx: a_to_b.clone(),
        },
        TickClock::default(),
    );
    let mut flight = SerialLink::new(
        Pipe {
            rx: a_to_b,
            tx: b_to_a,
        },
        TickClock::default(),
    );

    let cfg = vehicle::seed_config::<f32>(45.35).unwrap();
    let mut direct = FlightController::<f32>::init(cfg, &mission).unwrap();
    // The flight computer starts with a default mission and receives the real one on the link.
    let mut remote = FlightController::<f32>::init(cfg, &MissionUpload::default()).unwrap();
    ground.send(&mission).unwrap();
    let uploaded = flight.try_recv_mission().unwrap().expect("mission arrives");
    remote.upload_mission(&uploaded).unwrap();

    let mut normal = 0;
    for k in 0..300 {
        let f = frame(k);
        let expected: ActuatorCommand = direct.step(&f).command;
        // Ground/plant side sends the frame; the flight side runs its executive loop.
        ground.send(&f).unwrap();
        let received = flight
            .wait_sensor_frame(1_000_000)
            .unwrap()
            .expect("frame arrives");
        let out = remote.step(&received);
        flight.send_actuator_command(&out.command).unwrap();
        flight.send_telemetry(&out.telemetry).unwrap();
        let got = ground
            .try_recv_actuator_command()
            .unwrap()
            .expect("command arrives");
        assert_eq!(got, expected, "step {k}");
        let tel = ground
            .try_recv_telemetry()
            .unwrap()
            .expect("telemetry arrives");
        assert_eq!((tel.answers_seq, tel.mission_id), (f.seq, 7));
        if got.mode == hal::ControllerMode::Normal {
            normal += 1;
        }
    }
    assert!(
        normal > 200,
        "the controller flew in Normal mode ({normal} steps)"
    );
    assert_eq!(
        flight.stats.frames_rejected + ground.stats.frames_rejected,
        0
    );
}
