//! Round-trip latency of a lockstep exchange (plant publishes a sensor frame, the flight
//! software answers with a command, both sleeping on iceoryx2 events). Printed, not asserted:
//! it depends on the machine and its load. Run with `--nocapture` to see the figures. Measured
//! between two threads and between two processes (the test binary re-executes itself as the
//! flight-software child).
#![cfg(feature = "host")]

use hal::transport::retire_namespace;

use std::thread;
use std::time::{Duration, Instant};

use hal::messages::*;
use hal::traits::{ActuatorSink, SensorSource};
use hal::transport::{FcsEndpoint, PacingMode, PlantEndpoint, RunNamespace, TransportQos};

/// The two measurements run one after the other, not on each other's cores.
static MEASURING: std::sync::Mutex<()> = std::sync::Mutex::new(());

const WARMUP: u32 = 200;
const EXCHANGES: u32 = 2000;

#[test]
fn lockstep_round_trip_latency_p50_p99() {
    let _serial = MEASURING.lock().unwrap_or_else(|e| e.into_inner());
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

const CHILD_ENV: &str = "FLEXWING_TRANSPORT_LATENCY_CHILD_RUN_ID";

/// Child process body (no-op as an ordinary test): answer every frame until the last one.
#[test]
fn child_fcs_echo() {
    let Ok(run_id) = std::env::var(CHILD_ENV) else {
        return;
    };
    let ns = RunNamespace::new(&run_id).unwrap();
    let mut fcs = FcsEndpoint::new(&ns, &TransportQos::for_mode(PacingMode::Lockstep)).unwrap();
    for _ in 0..WARMUP + EXCHANGES {
        let Some(f) = fcs.wait_sensor_frame(10_000_000_000).unwrap() else {
            return;
        };
        let mut c = ActuatorCommand::NEUTRAL;
        c.answers_seq = f.seq;
        fcs.send_actuator_command(&c).unwrap();
    }
    let m = fcs.sensor_monitor();
    assert_eq!((m.missing, m.duplicates, m.stale), (0, 0, 0));
}

#[test]
fn cross_process_lockstep_round_trip_latency() {
    let _serial = MEASURING.lock().unwrap_or_else(|e| e.into_inner());
    use std::process::{Command, Stdio};

    let ns = RunNamespace::unique("latency-proc").unwrap();
    {
        let qos = TransportQos::for_mode(PacingMode::Lockstep);
        let mut plant = PlantEndpoint::new(&ns, &qos).unwrap();
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args(["child_fcs_echo", "--exact", "--test-threads=1"])
            .env(CHILD_ENV, ns.run_id())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        assert!(plant.wait_for_fcs(Duration::from_secs(10)));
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
        assert!(child.wait().unwrap().success(), "child saw gaps or failed");
        let m = plant.command_monitor();
        assert_eq!(
            (m.received, m.missing, m.duplicates, m.stale),
            (u64::from(WARMUP + EXCHANGES), 0, 0, 0)
        );
        samples_ns.sort_unstable();
        let pct = |p: f64| samples_ns[((samples_ns.len() - 1) as f64 * p).round() as usize];
        println!(
            "cross-process lockstep round trip over {EXCHANGES} exchanges: min {:.1} us, \
             p50 {:.1} us, p99 {:.1} us, max {:.1} us",
            samples_ns[0] as f64 / 1e3,
            pct(0.5) as f64 / 1e3,
            pct(0.99) as f64 / 1e3,
            samples_ns[samples_ns.len() - 1] as f64 / 1e3,
        );
    }
    retire_namespace(&ns).unwrap();
}
