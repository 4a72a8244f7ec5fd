//! Property tests of the wire codec: round trips of every message type, random byte strings and
//! corrupted frames. 4 × 10 000 round trips + 30 000 random strings + 40 000 corrupted frames
//! = 110 000 cases; none may panic, every corruption must be rejected.

use hal::codec::{self, AnyMessage, DecodeError, FrameReceiver, MAX_FRAME_LEN, WireMessage};
use hal::messages::*;
use proptest::prelude::*;

/// Fills message fields from a word stream, so that every bit pattern (NaN, ±inf, subnormals,
/// any enum variant, any count) is reachable.
struct Filler<'a> {
    words: &'a [u32],
    at: usize,
}

impl Filler<'_> {
    fn u32(&mut self) -> u32 {
        let w =
            self.words[self.at % self.words.len()].rotate_left((self.at / self.words.len()) as u32);
        self.at += 1;
        w
    }
    fn f32(&mut self) -> f32 {
        f32::from_bits(self.u32())
    }
    fn f64(&mut self) -> f64 {
        f64::from_bits((u64::from(self.u32()) << 32) | u64::from(self.u32()))
    }
    fn u64(&mut self) -> u64 {
        (u64::from(self.u32()) << 32) | u64::from(self.u32())
    }
    fn v3(&mut self) -> [f32; 3] {
        [self.f32(), self.f32(), self.f32()]
    }
    fn mode(&mut self) -> ControllerMode {
        [
            ControllerMode::Standby,
            ControllerMode::Normal,
            ControllerMode::HoldLast,
            ControllerMode::Safe,
        ][(self.u32() % 4) as usize]
    }

    fn sensor_frame(&mut self) -> SensorFrame {
        let mut f = SensorFrame::EMPTY;
        f.seq = self.u32();
        f.valid = self.u32();
        f.time_ns = self.u64();
        f.strain.station_count = self.u32();
        f.strain.station_valid = u64::from(self.u32());
        for j in 0..MAX_STRAIN_STATIONS {
            f.strain.arc_length_m[j] = self.f32();
            f.strain.curvature_b_per_m[j] = self.v3();
            f.strain.axial_strain[j] = self.f32();
            f.strain.temperature_k[j] = self.f32();
        }
        f.imu.angular_rate_r_rad_s = self.v3();
        f.imu.specific_force_r_m_s2 = self.v3();
        f.imu.attitude_q_ir = [self.f32(), self.f32(), self.f32(), self.f32()];
        f.gnss.position_i_m = [self.f64(), self.f64(), self.f64()];
        f.gnss.velocity_i_m_s = self.v3();
        f.air = AirData {
            airspeed_m_s: self.f32(),
            alpha_rad: self.f32(),
            beta_rad: self.f32(),
        };
        f
    }

    fn command(&mut self) -> ActuatorCommand {
        ActuatorCommand {
            answers_seq: self.u32(),
            flags: self.u32(),
            time_ns: self.u64(),
            flap_left_rad: self.f32(),
            flap_right_rad: self.f32(),
            thrust_n: [self.f32(), self.f32(), self.f32(), self.f32(), self.f32()],
            mode: self.mode(),
        }
    }

    fn mission(&mut self) -> MissionUpload {
        let mut points_i_m = [[0.0; 2]; MAX_WAYPOINTS];
        for p in &mut points_i_m {
            *p = [self.f64(), self.f64()];
        }
        MissionUpload {
            mission_id: self.u32(),
            speed_cmd_m_s: self.f32(),
            altitude_cmd_m: self.f32(),
            l1_m: self.f32(),
            lh_m: self.f32(),
            payload_mass_kg: self.f32(),
            gains: Gains {
                k_omega_per_s: self.f32(),
                k_theta_per_s: self.f32(),
            },
            path: PathSpec {
                kind: [PathKind::Line, PathKind::Circle, PathKind::Waypoints]
                    [(self.u32() % 3) as usize],
                turn: [TurnDirection::Clockwise, TurnDirection::CounterClockwise]
                    [(self.u32() % 2) as usize],
                point_count: self.u32(),
                radius_m: self.f64(),
                points_i_m,
            },
        }
    }

    fn telemetry(&mut self) -> Telemetry {
        Telemetry {
            answers_seq: self.u32(),
            mission_id: self.u32(),
            time_ns: self.u64(),
            mode: self.mode(),
            command_flags: self.u32(),
            unhealthy_channels: self.u32(),
            cg_position_i_m: [self.f64(), self.f64(), self.f64()],
            cg_velocity_i_m_s: self.v3(),
            euler_mi_rad: self.v3(),
            omega_ma_rad_s: self.v3(),
            mass_kg: self.f32(),
            lateral_accel_cmd_m_s2: self.f32(),
            eta_rad: self.f32(),
            chi_rad: self.f32(),
            gamma_cmd_rad: self.f32(),
            cross_track_m: self.f32(),
            euler_cmd_rad: self.v3(),
            euler_rate_cmd_rad_s: self.v3(),
            omega_cmd_ma_rad_s: self.v3(),
            omega_dot_cmd_ma_rad_s2: self.v3(),
            thrust_common_n: self.f32(),
            delta_thrust_n: self.f32(),
            elevator_rad: self.f32(),
            aileron_rad: self.f32(),
            newton_iterations: self.u32(),
            newton_residual_n: self.f32(),
            step_duration_ns: self.u32(),
            params_crc32: self.u32(),
        }
    }
}

fn encode_vec<M: WireMessage>(m: &M) -> Vec<u8> {
    let mut buf = [0u8; MAX_FRAME_LEN];
    let n = codec::encode(m, &mut buf).expect("every contract message fits MAX_FRAME_LEN");
    buf[..n].to_vec()
}

/// Round trip compared bit for bit (NaN != NaN, so compare re-encodings, which are canonical).
fn assert_round_trip<M: WireMessage + std::fmt::Debug>(m: &M) {
    let frame = encode_vec(m);
    assert_eq!(frame.last(), Some(&0), "frame ends with the delimiter");
    assert!(
        !frame[..frame.len() - 1].contains(&0),
        "COBS removed every zero"
    );
    let back: M = codec::decode(&frame).expect("valid frame decodes");
    assert_eq!(encode_vec(&back), frame, "re-encoding is identical");
    // Also without the delimiter.
    let back2: M =
        codec::decode(&frame[..frame.len() - 1]).expect("frame without delimiter decodes");
    assert_eq!(encode_vec(&back2), frame);
}

fn any_frame(words: &[u32], which: u8) -> Vec<u8> {
    let mut f = Filler { words, at: 0 };
    match which % 4 {
        0 => encode_vec(&f.sensor_frame()),
        1 => encode_vec(&f.command()),
        2 => encode_vec(&f.mission()),
        _ => encode_vec(&f.telemetry()),
    }
}

fn words() -> impl Strategy<Value = Vec<u32>> {
    prop::collection::vec(any::<u32>(), 1..64)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn sensor_frame_round_trips(w in words()) {
        assert_round_trip(&Filler { words: &w, at: 0 }.sensor_frame());
    }

    #[test]
    fn actuator_command_round_trips(w in words()) {
        assert_round_trip(&Filler { words: &w, at: 0 }.command());
    }

    #[test]
    fn mission_upload_round_trips(w in words()) {
        assert_round_trip(&Filler { words: &w, at: 0 }.mission());
    }

    #[test]
    fn telemetry_round_trips(w in words()) {
        assert_round_trip(&Filler { words: &w, at: 0 }.telemetry());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 30_000, failure_persistence: None, ..ProptestConfig::default() })]

    /// Random byte strings: a typed error (a random string passing a CRC-32 has probability
    /// 2^-32 per case), never a panic; the stream receiver survives them too.
    #[test]
    fn random_bytes_are_rejected_without_panic(bytes in prop::collection::vec(any::<u8>(), 0..1400)) {
        prop_assert!(codec::decode_any(&bytes).is_err());
        prop_assert!(codec::decode::<SensorFrame>(&bytes).is_err());
        let mut rx = FrameReceiver::new();
        for b in &bytes {
            if let Some(result) = rx.push(*b) {
                prop_assert!(result.is_err());
            }
        }
    }
}

/// A corruption of a valid frame.
#[derive(Debug, Clone)]
enum Corruption {
    /// XOR bytes at positions (mod length) with non-zero masks.
    Flip(Vec<(usize, u8)>),
    /// Drop the last `n` bytes before the delimiter.
    Truncate(usize),
    /// Insert a byte at a position.
    Insert(usize, u8),
    /// Delete the byte at a position.
    Delete(usize),
}

fn corruption() -> impl Strategy<Value = Corruption> {
    prop_oneof![
        prop::collection::vec((any::<usize>(), 1u8..=255), 1..8).prop_map(Corruption::Flip),
        (1usize..64).prop_map(Corruption::Truncate),
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Corruption::Insert(p, b)),
        any::<usize>().prop_map(Corruption::Delete),
    ]
}

fn apply(frame: &[u8], c: &Corruption) -> Vec<u8> {
    // Corrupt the stuffed bytes, keep the delimiter where a receiver would see it.
    let mut body = frame[..frame.len() - 1].to_vec();
    match c {
        Corruption::Flip(flips) => {
            let mut seen = std::collections::HashSet::new();
            for (p, mask) in flips {
                let i = p % body.len();
                // Distinct positions only, so two flips never cancel.
                if seen.insert(i) {
                    body[i] ^= mask;
                }
            }
        }
        Corruption::Truncate(n) => body.truncate(body.len().saturating_sub(*n).max(1)),
        Corruption::Insert(p, b) => body.insert(p % (body.len() + 1), *b),
        Corruption::Delete(p) => {
            let i = p % body.len();
            body.remove(i);
        }
    }
    body.push(0);
    body
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40_000, failure_persistence: None, ..ProptestConfig::default() })]

    /// Every corruption of a valid frame is detected (CRC, COBS, length or header) — never
    /// decoded as a message, never a panic.
    #[test]
    fn every_corrupted_frame_is_rejected(w in words(), which in any::<u8>(), c in corruption()) {
        let frame = any_frame(&w, which);
        let bad = apply(&frame, &c);
        prop_assume!(bad != frame);
        let decoded = codec::decode_any(&bad);
        prop_assert!(decoded.is_err(), "corruption {:?} accepted", c);
    }
}

#[test]
fn typed_errors_for_specific_faults() {
    let cmd = ActuatorCommand {
        answers_seq: 7,
        thrust_n: [37.0; 5],
        ..ActuatorCommand::NEUTRAL
    };
    let frame = encode_vec(&cmd);
    assert_eq!(codec::decode_any(&[]), Err(DecodeError::Empty));
    assert_eq!(codec::decode_any(&[0]), Err(DecodeError::Empty));
    assert!(matches!(
        codec::decode::<SensorFrame>(&frame),
        Err(DecodeError::WrongKind { received: 2 })
    ));
    let mut two = frame.clone();
    two.extend_from_slice(&frame);
    assert_eq!(
        codec::decode_any(&two),
        Err(DecodeError::UnexpectedDelimiter)
    );
    assert_eq!(
        codec::decode_any(&vec![1u8; MAX_FRAME_LEN + 1]),
        Err(DecodeError::TooLong)
    );
    // A single flipped bit inside the payload is a CRC error.
    let mut flipped = frame.clone();
    flipped[5] ^= 0x10;
    if flipped[5] != 0 {
        assert!(matches!(
            codec::decode_any(&flipped),
            Err(DecodeError::Crc { .. }) | Err(DecodeError::Cobs)
        ));
    }
}

#[test]
fn stream_receiver_resynchronises_after_garbage() {
    let cmd = ActuatorCommand {
        answers_seq: 42,
        flap_left_rad: 0.1,
        ..ActuatorCommand::NEUTRAL
    };
    let tel = Telemetry {
        answers_seq: 43,
        thrust_common_n: 37.4,
        ..Telemetry::ZERO
    };
    let mut stream = vec![0x55, 0x13, 0x07]; // garbage, no delimiter: joins the first frame
    stream.extend(encode_vec(&cmd));
    stream.extend(encode_vec(&tel));
    let mut rx = FrameReceiver::new();
    let results: Vec<_> = stream.iter().filter_map(|b| rx.push(*b)).collect();
    assert_eq!(results.len(), 2);
    assert!(
        results[0].is_err(),
        "the frame polluted by leading garbage is rejected"
    );
    assert_eq!(results[1], Ok(AnyMessage::Telemetry(tel)));
}

#[test]
fn worst_case_bodies_fit_the_declared_bounds() {
    // Max-length varints everywhere: all-ones words.
    let w = vec![u32::MAX; 8];
    for which in 0..4 {
        let frame = any_frame(&w, which);
        assert!(
            frame.len() <= MAX_FRAME_LEN,
            "kind {which}: {} > {MAX_FRAME_LEN}",
            frame.len()
        );
    }
    let sensor = encode_vec(&Filler { words: &w, at: 0 }.sensor_frame());
    // The largest message is the sensor frame; keep 10 % headroom for growth.
    assert!(
        sensor.len() * 11 / 10 <= MAX_FRAME_LEN,
        "sensor frame {} bytes",
        sensor.len()
    );
}

#[test]
fn the_largest_parameter_set_fits_a_frame_and_round_trips() {
    use hal::params::{MAX_PARAM_KINKS, MAX_PARAM_POINT_MASSES, VehicleParams};
    // Every integer at its longest varint, every float at full width.
    let mut p = VehicleParams::EMPTY;
    p.format_version = u16::MAX;
    p.crc32 = u32::MAX;
    for h in [&mut p.left, &mut p.right] {
        h.kink_count = u32::MAX;
        h.tip_abs_arc_length_m = 1.0;
        for k in h.kinks.iter_mut().take(MAX_PARAM_KINKS) {
            k.dihedral_rad = 0.1;
        }
    }
    p.node_count = u32::MAX;
    p.station_count = u32::MAX;
    p.engine_node = [u32::MAX; 5];
    p.payload_node = u32::MAX;
    p.point_mass_count = u32::MAX;
    for m in p.point_masses.iter_mut().take(MAX_PARAM_POINT_MASSES) {
        m.node = u32::MAX;
    }
    let frame = encode_vec(&p);
    assert!(frame.len() <= MAX_FRAME_LEN, "{} bytes", frame.len());
    let mut rx = FrameReceiver::new();
    let got: Vec<_> = frame.iter().filter_map(|b| rx.push(*b)).collect();
    assert_eq!(got, vec![Ok(AnyMessage::VehicleParams(p))]);
}

/// A frame sends only the stations in use: a 24-station frame is about half a full one,
/// entries past `station_count` arrive as zero, and lists that disagree with the count are
/// refused.
#[test]
fn strain_arrays_send_the_stations_in_use_only() {
    let frame_with = |count: usize| {
        let mut f = SensorFrame::EMPTY;
        f.strain.station_count = count as u32;
        for j in 0..MAX_STRAIN_STATIONS {
            f.strain.arc_length_m[j] = 1.5 + j as f32;
            f.strain.curvature_b_per_m[j] = [1e-3, -2e-3, 3e-4];
            f.strain.axial_strain[j] = 1e-6;
            f.strain.temperature_k[j] = 250.0;
        }
        f
    };
    let full = encode_vec(&frame_with(MAX_STRAIN_STATIONS));
    let half = encode_vec(&frame_with(24));
    // 24 stations × (4 + 12 + 4 + 4) bytes fewer, give or take the varint prefixes.
    let saved = full.len() - half.len();
    assert!(
        (24 * 24..=24 * 24 + 8).contains(&saved),
        "{saved} bytes saved"
    );

    let mut rx = FrameReceiver::new();
    let got: Vec<_> = half.iter().filter_map(|b| rx.push(*b)).collect();
    let Ok(AnyMessage::SensorFrame(f)) = &got[0] else {
        panic!("{got:?}")
    };
    let sent = frame_with(24);
    assert_eq!(f.strain.arc_length_m[..24], sent.strain.arc_length_m[..24]);
    assert_eq!(
        f.strain.curvature_b_per_m[..24],
        sent.strain.curvature_b_per_m[..24]
    );
    assert!(f.strain.arc_length_m[24..].iter().all(|x| *x == 0.0));
    assert!(f.strain.temperature_k[24..].iter().all(|x| *x == 0.0));

    // The strain array's own wire form with one arc length too few for its count.
    #[derive(serde::Serialize)]
    struct Short<'a>(u32, u64, &'a [f32], &'a [[f32; 3]], &'a [f32], &'a [f32]);
    let mut buf = [0u8; 256];
    let body = postcard::to_slice(
        &Short(3, 7, &[0.0; 2], &[[0.0; 3]; 3], &[0.0; 3], &[0.0; 3]),
        &mut buf,
    )
    .unwrap();
    assert!(postcard::from_bytes::<StrainArray>(body).is_err());
    let mut buf = [0u8; 256];
    let good = postcard::to_slice(
        &Short(3, 7, &[0.5; 3], &[[0.0; 3]; 3], &[0.0; 3], &[0.0; 3]),
        &mut buf,
    )
    .unwrap();
    let a = postcard::from_bytes::<StrainArray>(good).unwrap();
    assert_eq!(
        (a.station_count, a.station_valid, a.arc_length_m[2]),
        (3, 7, 0.5)
    );
}
