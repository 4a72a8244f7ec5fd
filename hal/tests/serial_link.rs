//! The HAL traits over the serial codec: an in-memory full-duplex pipe between a "ground/plant"
//! end and a "flight computer" end.

use hal::messages::*;
use hal::serial::{ByteStream, SerialLink};
use hal::traits::{ActuatorSink, GroundLink, MonotonicClock, SensorSource};
use std::cell::{Cell, RefCell};
use std::collections::VecDeque;
use std::rc::Rc;

#[derive(Clone, Default)]
struct Pipe {
    rx: Rc<RefCell<VecDeque<u8>>>,
    tx: Rc<RefCell<VecDeque<u8>>>,
    /// Corrupt every n-th transmitted byte (0 = never).
    corrupt_every: usize,
    sent: Rc<Cell<usize>>,
}

impl ByteStream for Pipe {
    type Error = ();
    fn read_byte(&mut self) -> Result<Option<u8>, ()> {
        Ok(self.rx.borrow_mut().pop_front())
    }
    fn write_bytes(&mut self, bytes: &[u8]) -> Result<(), ()> {
        for b in bytes {
            let n = self.sent.get() + 1;
            self.sent.set(n);
            let b = if self.corrupt_every != 0 && n.is_multiple_of(self.corrupt_every) {
                b ^ 0x5a
            } else {
                *b
            };
            self.tx.borrow_mut().push_back(b);
        }
        Ok(())
    }
}

fn pair(corrupt_every: usize) -> (Pipe, Pipe) {
    let a_to_b = Rc::new(RefCell::new(VecDeque::new()));
    let b_to_a = Rc::new(RefCell::new(VecDeque::new()));
    let a = Pipe {
        rx: b_to_a.clone(),
        tx: a_to_b.clone(),
        corrupt_every,
        sent: Rc::default(),
    };
    let b = Pipe {
        rx: a_to_b,
        tx: b_to_a,
        corrupt_every: 0,
        sent: Rc::default(),
    };
    (a, b)
}

/// A fake clock advancing 1 µs per reading.
#[derive(Default)]
struct TickClock(Cell<u64>);
impl MonotonicClock for TickClock {
    fn now_ns(&self) -> u64 {
        let t = self.0.get() + 1_000;
        self.0.set(t);
        t
    }
}

#[test]
fn messages_cross_the_link_in_both_directions() {
    let (ground_end, flight_end) = pair(0);
    let mut ground = SerialLink::new(ground_end, TickClock::default());
    let mut flight = SerialLink::new(flight_end, TickClock::default());

    let mission = MissionUpload {
        mission_id: 9,
        altitude_cmd_m: 12.19,
        ..MissionUpload::default()
    };
    ground.send(&mission).unwrap();
    let mut frame = SensorFrame::EMPTY;
    frame.seq = 3;
    frame.air.airspeed_m_s = 12.19;
    ground.send(&frame).unwrap();

    assert_eq!(flight.try_recv_mission().unwrap(), Some(mission));
    assert_eq!(flight.wait_sensor_frame(1_000_000).unwrap(), Some(frame));
    assert_eq!(
        flight.try_recv_sensor_frame().unwrap(),
        None,
        "slots are emptied by reading"
    );

    let cmd = ActuatorCommand {
        answers_seq: 3,
        thrust_n: [37.4; 5],
        ..ActuatorCommand::NEUTRAL
    };
    flight.send_actuator_command(&cmd).unwrap();
    let tel = Telemetry {
        answers_seq: 3,
        newton_iterations: 4,
        ..Telemetry::ZERO
    };
    flight.send_telemetry(&tel).unwrap();
    assert_eq!(ground.try_recv_actuator_command().unwrap(), Some(cmd));
    assert_eq!(ground.try_recv_telemetry().unwrap(), Some(tel));
    assert_eq!(
        flight.stats.frames_rejected + ground.stats.frames_rejected,
        0
    );
}

#[test]
fn wait_times_out_on_the_clock() {
    let (_ground_end, flight_end) = pair(0);
    let mut flight = SerialLink::new(flight_end, TickClock::default());
    assert_eq!(flight.wait_sensor_frame(50_000).unwrap(), None);
}

#[test]
fn corrupted_frames_are_counted_and_good_ones_still_arrive() {
    // Corrupt one byte in 500: most full sensor frames (48 stations, ~1.2 KB) are hit.
    let (ground_end, flight_end) = pair(500);
    let mut ground = SerialLink::new(ground_end, TickClock::default());
    let mut flight = SerialLink::new(flight_end, TickClock::default());
    let mut received = Vec::new();
    for seq in 0..200u32 {
        let mut frame = SensorFrame::EMPTY;
        frame.seq = seq;
        frame.strain.station_count = hal::MAX_STRAIN_STATIONS as u32;
        ground.send(&frame).unwrap();
        if let Some(f) = flight.try_recv_sensor_frame().unwrap() {
            received.push(f.seq);
        }
    }
    let rejected = flight.stats.frames_rejected as usize;
    assert!(rejected > 0, "corruption was injected");
    assert_eq!(
        received.len() + rejected,
        200,
        "every frame is either delivered intact or rejected"
    );
    assert!(received.windows(2).all(|w| w[0] < w[1]));
}
