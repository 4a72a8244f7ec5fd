//! Round-trip latency of a lockstep exchange (plant publishes a sensor frame, the flight
//! software answers with a command, both sleeping on iceoryx2 events). Printed, not asserted:
//! it depends on the machine and its load. Run with `--nocapture` to see the figures.
#![cfg(feature = "host")]

use hal::transport::retire_namespace;

use std::thread;
use std::time::{Duration, Instant};

use hal::messages::*;
use hal::traits::{ActuatorSink, SensorSource};
use hal::transport::{FcsEndpoint, PacingMode, PlantEndpoint, RunNamespace, TransportQos};

const WARMUP: u32 = 200;
const EXCHANGES: u32 = 2000;

#[test]
fn lockstep_round_trip_latency_p50_p99() {
    let ns = RunNamespace::unique("latency").unwrap();
    {
        let qos = TransportQos::for_mode(PacingMode::Lockstep);
        let fcs = {
            let ns = ns.clone();
            thread::spawn(move || {
                let mut fcs = FcsEndpoint::new(&ns, &qos).unwrap();
                for _ in 0..WARMUP + EXCHANGES {
                    let f = fcs
                        .wait_sensor_frame(5_000_000_000)
                        .unwrap()
                        .expect("frame");
                    let mut c = ActuatorCommand::NEUTRAL;
                    c.answers_seq = f.seq;
                    fcs.send_actuator_command(&c).unwrap();
                }
                fcs.sensor_stats()
            })
        };
        let mut plant = PlantEndpoint::new(&ns, &qos).unwrap();
        assert!(plant.wait_for_fcs(Duration::from_secs(5)));
        let mut samples_ns = Vec::with_capacity(EXCHANGES as usize);
        let mut f = SensorFrame::EMPTY;
        for k in 0..WARMUP + EXCHANGES {
            f.seq = k;
            let t0 = Instant::now();
            let c = plant.exchange(&f).unwrap();
            let dt = t0.elapsed();
            assert_eq!(c.answers_seq, k);
            if k >= WARMUP {
                samples_ns.push(dt.as_nanos() as u64);
            }
        }
        let stats = fcs.join().unwrap();
        let m = plant.command_monitor();
        assert_eq!((m.missing, m.duplicates, m.stale), (0, 0, 0));
        samples_ns.sort_unstable();
        let pct = |p: f64| samples_ns[((samples_ns.len() - 1) as f64 * p).round() as usize];
        let mean = samples_ns.iter().sum::<u64>() / samples_ns.len() as u64;
        println!(
            "lockstep round trip over {EXCHANGES} exchanges (SensorFrame {} B, ActuatorCommand {} B): \
         min {:.1} us, p50 {:.1} us, p99 {:.1} us, max {:.1} us, mean {:.1} us; FCS wakeups {}",
            size_of::<SensorFrame>(),
            size_of::<ActuatorCommand>(),
            samples_ns[0] as f64 / 1e3,
            pct(0.5) as f64 / 1e3,
            pct(0.99) as f64 / 1e3,
            samples_ns[samples_ns.len() - 1] as f64 / 1e3,
            mean as f64 / 1e3,
            stats.wakeups
        );
    }
    retire_namespace(&ns).unwrap();
}
