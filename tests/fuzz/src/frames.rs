//! Damaged and adversarial sensor frames: one field or a whole channel replaced by a special
//! value, counts and validity bits at their edges, stale or reordered sequence numbers and
//! times, frames of random bits.

use crate::values::{CaseRng, index, wild_f32, wild_f64, wild_u32, wild_u64};
use hal::SensorFrame;
use hal::messages::validity;
use rand::RngExt;

const NS: usize = hal::MAX_STRAIN_STATIONS;

/// A frame with every field drawn from random bits.
pub fn random_frame(r: &mut CaseRng) -> SensorFrame {
    let mut f = SensorFrame::EMPTY;
    f.seq = r.random();
    f.valid = r.random();
    f.time_ns = r.random();
    f.strain.station_count = r.random();
    f.strain.station_valid = r.random();
    for j in 0..NS {
        f.strain.arc_length_m[j] = f32::from_bits(r.random());
        f.strain.curvature_b_per_m[j] = [
            f32::from_bits(r.random()),
            f32::from_bits(r.random()),
            f32::from_bits(r.random()),
        ];
        f.strain.axial_strain[j] = f32::from_bits(r.random());
        f.strain.temperature_k[j] = f32::from_bits(r.random());
    }
    let v3 = |r: &mut CaseRng| -> [f32; 3] { [0; 3].map(|_: u8| f32::from_bits(r.random())) };
    f.imu.angular_rate_r_rad_s = v3(r);
    f.imu.specific_force_r_m_s2 = v3(r);
    f.imu.attitude_q_ir = [0; 4].map(|_: u8| f32::from_bits(r.random()));
    f.gnss.position_i_m = [0; 3].map(|_: u8| f64::from_bits(r.random()));
    f.gnss.velocity_i_m_s = v3(r);
    f.air.airspeed_m_s = f32::from_bits(r.random());
    f.air.alpha_rad = f32::from_bits(r.random());
    f.air.beta_rad = f32::from_bits(r.random());
    f
}

/// Apply one damage to `f`; `prev` is the frame sent before it (for stale and reordered
/// sequence numbers and times).
pub fn damage(r: &mut CaseRng, f: &mut SensorFrame, prev: &SensorFrame) {
    let n = (f.strain.station_count as usize).clamp(1, NS);
    match r.random_range(0..26u32) {
        0..=3 => {
            let (j, a) = (index(r, n), index(r, 3));
            let c = &mut f.strain.curvature_b_per_m[j][a];
            *c = wild_f32(r, *c);
        }
        4 => {
            let j = index(r, n);
            f.strain.arc_length_m[j] = wild_f32(r, f.strain.arc_length_m[j]);
        }
        5 => {
            let j = index(r, n);
            f.strain.axial_strain[j] = wild_f32(r, f.strain.axial_strain[j]);
            f.strain.temperature_k[j] = wild_f32(r, f.strain.temperature_k[j]);
        }
        6 => {
            f.strain.station_count = match r.random_range(0..6u32) {
                0 => 0,
                1 => NS as u32,
                2 => NS as u32 + 1,
                3 => f.strain.station_count.saturating_sub(1),
                4 => f.strain.station_count + 1,
                _ => wild_u32(r, f.strain.station_count),
            }
        }
        7 => {
            f.strain.station_valid = match r.random_range(0..4u32) {
                0 => 0,
                1 => u64::MAX,
                2 => f.strain.station_valid & !(1 << index(r, 64)),
                _ => r.random(),
            }
        }
        8 => {
            // Stations reordered or collapsed onto one another.
            let (i, j) = (index(r, n), index(r, n));
            if r.random_bool(0.5) {
                f.strain.arc_length_m.swap(i, j);
            } else {
                f.strain.arc_length_m[i] = f.strain.arc_length_m[j];
            }
        }
        9 => {
            let scale = [1e3f32, 1e6, 1e30, -1.0, 0.0][index(r, 5)];
            for c in f.strain.curvature_b_per_m.iter_mut().take(n) {
                *c = c.map(|x| x * scale);
            }
        }
        10 | 11 => {
            let a = index(r, 3);
            let w = &mut f.imu.angular_rate_r_rad_s[a];
            *w = wild_f32(r, *w);
        }
        12 => {
            let a = index(r, 3);
            let s = &mut f.imu.specific_force_r_m_s2[a];
            *s = wild_f32(r, *s);
        }
        13 | 14 => {
            let q = &mut f.imu.attitude_q_ir;
            match r.random_range(0..4u32) {
                0 => *q = [0.0; 4],
                1 => *q = q.map(|x| x * [1e-20f32, 1e20, 2.0, -1.0][index(r, 4)]),
                2 => {
                    let a = index(r, 4);
                    q[a] = wild_f32(r, q[a]);
                }
                _ => *q = [0; 4].map(|_: u8| wild_f32(r, 0.5)),
            }
        }
        15 | 16 => {
            let a = index(r, 3);
            f.gnss.position_i_m[a] = wild_f64(r, f.gnss.position_i_m[a]);
        }
        17 => {
            let a = index(r, 3);
            f.gnss.velocity_i_m_s[a] = wild_f32(r, f.gnss.velocity_i_m_s[a]);
        }
        18 | 19 => {
            let air = &mut f.air;
            match r.random_range(0..3u32) {
                0 => air.airspeed_m_s = wild_f32(r, air.airspeed_m_s),
                1 => air.alpha_rad = wild_f32(r, air.alpha_rad),
                _ => air.beta_rad = wild_f32(r, air.beta_rad),
            }
        }
        20 => {
            f.valid = match r.random_range(0..4u32) {
                0 => 0,
                1 => u32::MAX,
                2 => validity::ALL & !(1 << index(r, 7)),
                _ => r.random(),
            }
        }
        21 => {
            f.seq = match r.random_range(0..5u32) {
                0 => prev.seq,
                1 => prev.seq.wrapping_sub(1),
                2 => prev.seq.wrapping_add(1 << 31),
                3 => u32::MAX,
                _ => wild_u32(r, f.seq),
            }
        }
        22 => {
            f.time_ns = match r.random_range(0..5u32) {
                0 => prev.time_ns,
                1 => prev.time_ns.wrapping_sub(1),
                2 => prev.time_ns.saturating_add(1),
                3 => u64::MAX,
                _ => wild_u64(r, f.time_ns),
            }
        }
        23 => *f = *prev,
        24 => *f = random_frame(r),
        _ => {
            // Every float of the frame special at once.
            let x = wild_f32(r, 0.0);
            for j in 0..NS {
                f.strain.curvature_b_per_m[j] = [x; 3];
                f.strain.arc_length_m[j] = x;
            }
            f.imu.angular_rate_r_rad_s = [x; 3];
            f.imu.specific_force_r_m_s2 = [x; 3];
            f.imu.attitude_q_ir = [x; 4];
            f.gnss.position_i_m = [f64::from(x); 3];
            f.gnss.velocity_i_m_s = [x; 3];
            f.air.airspeed_m_s = x;
            f.air.alpha_rad = x;
            f.air.beta_rad = x;
        }
    }
}
