//! Zero heap allocations across thousands of controller steps, proved with a counting global
//! allocator (fcs-core is `no_std` without `alloc`; this checks that nothing sneaks in through a
//! dependency either).

use fcs_core::vehicle::{self, STATION_COUNT, SeedController};
use hal::messages::validity;
use hal::{MissionUpload, PathSpec, SensorFrame, TurnDirection};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn frame(k: u64) -> SensorFrame {
    let mut f = SensorFrame::EMPTY;
    f.seq = k as u32;
    f.time_ns = k * 50_000_000;
    f.valid = validity::ALL;
    f.strain.station_count = STATION_COUNT as u32;
    f.strain.station_valid = (1u32 << STATION_COUNT) - 1;
    for (j, s) in vehicle::station_arc_lengths::<f32>().iter().enumerate() {
        f.strain.arc_length_m[j] = *s;
        f.strain.curvature_b_per_m[j] = [0.0, -2e-3 + 1e-6 * ((k + j as u64) % 7) as f32, 0.0];
        f.strain.temperature_k[j] = 288.0;
    }
    f.imu.attitude_q_ir = [0.9997, 0.025, 0.0, 0.0];
    f.imu.angular_rate_r_rad_s = [1e-6 * (k % 5) as f32, 0.0, 0.0];
    f.gnss.position_i_m = [0.0, 0.6095 * k as f64, 0.0];
    f.gnss.velocity_i_m_s = [0.0, 12.19, 0.0];
    f.air = hal::AirData {
        airspeed_m_s: 12.19,
        alpha_rad: 0.05,
        beta_rad: 0.0,
    };
    // Every 97th frame is damaged, so HoldLast and Safe paths run too.
    if k.is_multiple_of(97) {
        f.imu.attitude_q_ir = [f32::NAN; 4];
    }
    f
}

#[test]
fn controller_steps_never_allocate() {
    let mission = MissionUpload {
        path: PathSpec::circle([3048.0, 0.0], 3048.0, TurnDirection::Clockwise),
        ..MissionUpload::default()
    };
    for steps_f64 in [false, true] {
        let frames: Vec<SensorFrame> = (0..5000).map(frame).collect();
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        let mut modes = [0usize; 4];
        if steps_f64 {
            let mut c = SeedController::<f64>::init(vehicle::seed_config(45.35).unwrap(), &mission)
                .unwrap();
            for f in &frames {
                modes[c.step(f).command.mode as usize] += 1;
            }
        } else {
            let mut c = SeedController::<f32>::init(vehicle::seed_config(45.35).unwrap(), &mission)
                .unwrap();
            for f in &frames {
                modes[c.step(f).command.mode as usize] += 1;
            }
        }
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert_eq!(
            after - before,
            0,
            "heap allocations during 5000 steps (f64: {steps_f64})"
        );
        assert!(
            modes[hal::ControllerMode::Normal as usize] > 4000,
            "{modes:?}"
        );
        assert!(
            modes[hal::ControllerMode::HoldLast as usize] > 0,
            "{modes:?}"
        );
    }
}
