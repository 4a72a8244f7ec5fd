//! The vehicle parameter set: everything the flight software takes from a vehicle, as one
//! versioned, CRC-sealed message.
//!
//! Host code builds it from a vehicle file (`sil_plant::onboard_params`) and sends it to the
//! flight software before the first mission, over iceoryx2 in SIL and over the serial link in
//! PIL or on flight hardware. The flight software flies nothing until it holds a parameter set
//! that passes [`VehicleParams::check`]; the CRC of the set it flies is in its telemetry
//! ([`crate::Telemetry::params_crc32`]), so the ground can tell which vehicle is on board.
//!
//! Capacities are fixed here ([`MAX_PARAM_NODES`], [`MAX_PARAM_STATIONS`], …); the counts in
//! use travel with the set. Arc lengths `s` are signed from the wing centre (root), positive
//! toward the right tip, along the undeformed reference line.
//!
//! Gains, limits and filter settings are not vehicle parameters: they are the flight
//! software's tuning (`docs/porting.md`).

use serde::{Deserialize, Serialize};
use serde_big_array::BigArray;

#[cfg(feature = "host")]
use iceoryx2::prelude::ZeroCopySend;

/// Layout version of [`VehicleParams`]; a set of another version is refused.
pub const PARAMS_FORMAT_VERSION: u16 = 1;
/// Node capacity of the onboard grid: 48 elements over the span.
pub const MAX_PARAM_NODES: usize = 49;
/// Strain-station capacity: one per element of a 48-element grid.
pub const MAX_PARAM_STATIONS: usize = 48;
/// Kink capacity per half wing.
pub const MAX_PARAM_KINKS: usize = 8;
/// Capacity of point masses besides the payload (pods, engines, ballast).
pub const MAX_PARAM_POINT_MASSES: usize = 12;

/// CRC of a parameter set: CRC-32/ISO-HDLC, as on the wire.
const PARAMS_CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// A dihedral break of one half wing.
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::KinkParams")
)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct KinkParams {
    /// Distance |s| of the kink from the root (m).
    pub abs_arc_length_m: f64,
    /// Change of dihedral at the kink, positive raising the tip (rad).
    pub dihedral_rad: f64,
}

/// One half wing's reference line: straight pieces joined at kinks.
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::HalfWingParams")
)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct HalfWingParams {
    /// Distance |s| of the tip from the root (m).
    pub tip_abs_arc_length_m: f64,
    /// Kinks in use.
    pub kink_count: u32,
    /// Kinks, sorted by increasing distance from the root.
    pub kinks: [KinkParams; MAX_PARAM_KINKS],
}

/// A point mass carried by a node of the onboard grid (pod, payload).
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::PointMassParams")
)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct PointMassParams {
    /// Index of the onboard node that carries it.
    pub node: u32,
    /// Offset of its cg from the node, node-frame B components (m).
    pub offset_b_m: [f64; 3],
    /// Mass (kg).
    pub mass_kg: f64,
    /// Principal inertia about its own cg, B axes (kg m²).
    pub inertia_b_kg_m2: [f64; 3],
}

/// The wing section of the onboard model (one section over the span).
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::SectionParams")
)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct SectionParams {
    /// Mass per length (kg/m).
    pub mass_per_length_kg_m: f64,
    /// Section mass moments of inertia per length i11, i22, i33 (kg m).
    pub inertia_per_length_b_kg_m: [f64; 3],
    /// Chord (m).
    pub chord_m: f64,
    /// Chordwise position of the reference line, fraction of chord from the leading edge.
    pub reference_axis_chord_fraction: f64,
    /// Lift-curve slope CLα (1/rad).
    pub cl_alpha_per_rad: f64,
    /// Lift coefficient at zero angle of attack and flap.
    pub cl0: f64,
    /// Profile drag coefficient.
    pub cd0: f64,
    /// Pitching-moment coefficient about the aerodynamic centre.
    pub cm0: f64,
    /// Flap lift effectiveness (1/rad).
    pub cl_delta_per_rad: f64,
    /// Flap moment effectiveness (1/rad).
    pub cm_delta_per_rad: f64,
}

/// Everything the flight software takes from a vehicle (module docs).
#[cfg_attr(
    feature = "host",
    derive(ZeroCopySend),
    type_name("flexwing::VehicleParams")
)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct VehicleParams {
    /// [`PARAMS_FORMAT_VERSION`] of the sender.
    pub format_version: u16,
    /// CRC-32 of the set with this field zero ([`VehicleParams::seal`]).
    pub crc32: u32,
    /// Right half wing.
    pub right: HalfWingParams,
    /// Left half wing.
    pub left: HalfWingParams,
    /// Onboard grid nodes in use.
    pub node_count: u32,
    /// Signed arc length of each node (m), strictly increasing, tip to tip.
    #[serde(with = "BigArray")]
    pub node_arc_length_m: [f64; MAX_PARAM_NODES],
    /// Strain stations in use.
    pub station_count: u32,
    /// Signed arc length of each strain station (m), strictly increasing.
    #[serde(with = "BigArray")]
    pub station_arc_length_m: [f64; MAX_PARAM_STATIONS],
    /// The wing section.
    pub section: SectionParams,
    /// Onboard node of each engine, left tip engine first.
    pub engine_node: [u32; crate::ENGINE_COUNT],
    /// Maximum thrust of one engine (N).
    pub engine_max_thrust_n: f64,
    /// Onboard node carrying the payload.
    pub payload_node: u32,
    /// Offset of the payload's cg from its node, B components (m).
    pub payload_offset_b_m: [f64; 3],
    /// Point masses in use besides the payload.
    pub point_mass_count: u32,
    /// Point masses (pods …).
    pub point_masses: [PointMassParams; MAX_PARAM_POINT_MASSES],
    /// Air density of the onboard model (kg/m³).
    pub air_density_kg_m3: f64,
    /// Magnitude of gravity (m/s²), acting along −Z of I.
    pub gravity_m_s2: f64,
}

/// Why a parameter set was refused ([`VehicleParams::check`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamsError {
    /// Written for another layout version.
    Version,
    /// The CRC does not match the contents.
    Crc,
    /// A count exceeds its capacity, or nodes/stations are too few.
    Count,
    /// A value is non-finite or outside its physical range.
    Value,
    /// Node or station arc lengths are not strictly increasing or leave the span.
    Layout,
    /// A node index (engine, payload, point mass) is beyond the nodes in use.
    NodeIndex,
}

impl ParamsError {
    /// Every error with its code and meaning, in code order.
    pub const TABLE: [(ParamsError, u32, &'static str); 6] = [
        (Self::Version, 1, "parameter-set version not supported"),
        (
            Self::Crc,
            2,
            "parameter-set CRC does not match its contents",
        ),
        (
            Self::Count,
            3,
            "a count exceeds its capacity or is too small",
        ),
        (
            Self::Value,
            4,
            "a value is non-finite or out of its physical range",
        ),
        (
            Self::Layout,
            5,
            "nodes or stations unsorted or off the span",
        ),
        (
            Self::NodeIndex,
            6,
            "an engine, payload or mass node is out of range",
        ),
    ];

    /// A small number naming the error (1 …), for the telemetry.
    pub const fn code(self) -> u32 {
        match self {
            Self::Version => 1,
            Self::Crc => 2,
            Self::Count => 3,
            Self::Value => 4,
            Self::Layout => 5,
            Self::NodeIndex => 6,
        }
    }

    /// What the error means.
    pub fn describe(self) -> &'static str {
        Self::TABLE
            .iter()
            .find(|(e, _, _)| *e == self)
            .map_or("", |(_, _, d)| d)
    }
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self::EMPTY
    }
}

/// A digest fed by postcard's serializer: the CRC of a message's encoding without a buffer.
struct CrcFlavor<'a>(crc::Digest<'a, u32>);

impl postcard::ser_flavors::Flavor for CrcFlavor<'_> {
    type Output = u32;
    fn try_push(&mut self, data: u8) -> postcard::Result<()> {
        self.0.update(&[data]);
        Ok(())
    }
    fn try_extend(&mut self, data: &[u8]) -> postcard::Result<()> {
        self.0.update(data);
        Ok(())
    }
    fn finalize(self) -> postcard::Result<u32> {
        Ok(self.0.finalize())
    }
}

fn finite(x: f64) -> bool {
    x.is_finite()
}

fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

impl VehicleParams {
    /// An empty set (no nodes): refused by [`check`](Self::check).
    pub const EMPTY: Self = Self {
        format_version: PARAMS_FORMAT_VERSION,
        crc32: 0,
        right: HalfWingParams {
            tip_abs_arc_length_m: 0.0,
            kink_count: 0,
            kinks: [KinkParams {
                abs_arc_length_m: 0.0,
                dihedral_rad: 0.0,
            }; MAX_PARAM_KINKS],
        },
        left: HalfWingParams {
            tip_abs_arc_length_m: 0.0,
            kink_count: 0,
            kinks: [KinkParams {
                abs_arc_length_m: 0.0,
                dihedral_rad: 0.0,
            }; MAX_PARAM_KINKS],
        },
        node_count: 0,
        node_arc_length_m: [0.0; MAX_PARAM_NODES],
        station_count: 0,
        station_arc_length_m: [0.0; MAX_PARAM_STATIONS],
        section: SectionParams {
            mass_per_length_kg_m: 0.0,
            inertia_per_length_b_kg_m: [0.0; 3],
            chord_m: 0.0,
            reference_axis_chord_fraction: 0.0,
            cl_alpha_per_rad: 0.0,
            cl0: 0.0,
            cd0: 0.0,
            cm0: 0.0,
            cl_delta_per_rad: 0.0,
            cm_delta_per_rad: 0.0,
        },
        engine_node: [0; crate::ENGINE_COUNT],
        engine_max_thrust_n: 0.0,
        payload_node: 0,
        payload_offset_b_m: [0.0; 3],
        point_mass_count: 0,
        point_masses: [PointMassParams {
            node: 0,
            offset_b_m: [0.0; 3],
            mass_kg: 0.0,
            inertia_b_kg_m2: [0.0; 3],
        }; MAX_PARAM_POINT_MASSES],
        air_density_kg_m3: 0.0,
        gravity_m_s2: 0.0,
    };

    /// CRC-32 of the set's postcard encoding with [`crc32`](Self::crc32) zero.
    pub fn compute_crc32(&self) -> u32 {
        let mut unsealed = *self;
        unsealed.crc32 = 0;
        postcard::serialize_with_flavor(&unsealed, CrcFlavor(PARAMS_CRC.digest())).unwrap_or(0)
    }

    /// The set with its CRC filled in (the sender's last step).
    pub fn seal(mut self) -> Self {
        self.crc32 = self.compute_crc32();
        self
    }

    /// Nodes in use.
    pub fn nodes(&self) -> &[f64] {
        let n = (self.node_count as usize).min(MAX_PARAM_NODES);
        self.node_arc_length_m.get(..n).unwrap_or(&[])
    }

    /// Stations in use.
    pub fn stations(&self) -> &[f64] {
        let n = (self.station_count as usize).min(MAX_PARAM_STATIONS);
        self.station_arc_length_m.get(..n).unwrap_or(&[])
    }

    /// Point masses in use besides the payload.
    pub fn point_masses(&self) -> &[PointMassParams] {
        let n = (self.point_mass_count as usize).min(MAX_PARAM_POINT_MASSES);
        self.point_masses.get(..n).unwrap_or(&[])
    }

    /// Kinks in use of one half wing.
    pub fn kinks(half: &HalfWingParams) -> &[KinkParams] {
        let n = (half.kink_count as usize).min(MAX_PARAM_KINKS);
        half.kinks.get(..n).unwrap_or(&[])
    }

    /// The checks a flight computer makes before it accepts the set: version, CRC, counts,
    /// ranges and layout. The flight software's configuration adds its own (geometry,
    /// trim) when it builds the controller.
    pub fn check(&self) -> Result<(), ParamsError> {
        if self.format_version != PARAMS_FORMAT_VERSION {
            return Err(ParamsError::Version);
        }
        if self.crc32 != self.compute_crc32() {
            return Err(ParamsError::Crc);
        }
        let n = self.node_count as usize;
        if n < 3
            || n > MAX_PARAM_NODES
            || self.station_count == 0
            || self.station_count as usize > MAX_PARAM_STATIONS
            || self.point_mass_count as usize > MAX_PARAM_POINT_MASSES
            || self.left.kink_count as usize > MAX_PARAM_KINKS
            || self.right.kink_count as usize > MAX_PARAM_KINKS
        {
            return Err(ParamsError::Count);
        }
        let s = &self.section;
        let values_ok = positive(self.left.tip_abs_arc_length_m)
            && positive(self.right.tip_abs_arc_length_m)
            && positive(s.mass_per_length_kg_m)
            && s.inertia_per_length_b_kg_m
                .iter()
                .all(|x| finite(*x) && *x >= 0.0)
            && positive(s.chord_m)
            && (0.0..=1.0).contains(&s.reference_axis_chord_fraction)
            && positive(s.cl_alpha_per_rad)
            && [s.cl0, s.cm0, s.cl_delta_per_rad, s.cm_delta_per_rad]
                .iter()
                .all(|x| finite(*x))
            && finite(s.cd0)
            && s.cd0 >= 0.0
            && positive(self.engine_max_thrust_n)
            && self.payload_offset_b_m.iter().all(|x| finite(*x))
            && self.point_masses().iter().all(|m| {
                finite(m.mass_kg)
                    && m.mass_kg >= 0.0
                    && m.offset_b_m.iter().all(|x| finite(*x))
                    && m.inertia_b_kg_m2.iter().all(|x| finite(*x) && *x >= 0.0)
            })
            && positive(self.air_density_kg_m3)
            && positive(self.gravity_m_s2)
            && [&self.left, &self.right].iter().all(|h| {
                Self::kinks(h).iter().all(|k| {
                    positive(k.abs_arc_length_m)
                        && k.abs_arc_length_m < h.tip_abs_arc_length_m
                        && finite(k.dihedral_rad)
                        && k.dihedral_rad.abs() < core::f64::consts::FRAC_PI_2
                })
            });
        if !values_ok {
            return Err(ParamsError::Value);
        }
        let (lo, hi) = (
            -self.left.tip_abs_arc_length_m,
            self.right.tip_abs_arc_length_m,
        );
        let strictly_inside = |v: &[f64]| {
            v.iter().all(|x| x.is_finite() && *x >= lo && *x <= hi)
                && v.windows(2).all(|w| matches!(w, [a, b] if b > a))
        };
        if !strictly_inside(self.nodes()) || !strictly_inside(self.stations()) {
            return Err(ParamsError::Layout);
        }
        let in_range = |i: u32| (i as usize) < n;
        if !self.engine_node.iter().all(|i| in_range(*i))
            || !in_range(self.payload_node)
            || !self.point_masses().iter().all(|m| in_range(m.node))
        {
            return Err(ParamsError::NodeIndex);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> VehicleParams {
        let mut p = VehicleParams::EMPTY;
        p.left.tip_abs_arc_length_m = 10.0;
        p.right.tip_abs_arc_length_m = 10.0;
        p.right.kink_count = 1;
        p.right.kinks[0] = KinkParams {
            abs_arc_length_m: 5.0,
            dihedral_rad: 0.1,
        };
        p.node_count = 5;
        for (k, s) in p.node_arc_length_m.iter_mut().take(5).enumerate() {
            *s = -10.0 + 5.0 * k as f64;
        }
        p.station_count = 4;
        for (k, s) in p.station_arc_length_m.iter_mut().take(4).enumerate() {
            *s = -7.5 + 5.0 * k as f64;
        }
        p.section = SectionParams {
            mass_per_length_kg_m: 1.0,
            inertia_per_length_b_kg_m: [0.1, 0.01, 0.09],
            chord_m: 1.0,
            reference_axis_chord_fraction: 0.25,
            cl_alpha_per_rad: 6.0,
            cl0: 0.0,
            cd0: 0.01,
            cm0: 0.0,
            cl_delta_per_rad: 1.0,
            cm_delta_per_rad: -0.25,
        };
        p.engine_node = [0, 1, 2, 3, 4];
        p.engine_max_thrust_n = 10.0;
        p.payload_node = 2;
        p.air_density_kg_m3 = 1.2;
        p.gravity_m_s2 = 9.8;
        p.seal()
    }

    #[test]
    fn a_sealed_set_passes_and_any_change_breaks_the_crc() {
        let p = sample();
        assert_eq!(p.check(), Ok(()));
        let mut q = p;
        q.section.chord_m = 1.0 + 1e-12;
        assert_eq!(q.check(), Err(ParamsError::Crc));
        assert_eq!(q.seal().check(), Ok(()));
        assert_ne!(q.seal().crc32, p.crc32);
    }

    #[test]
    fn each_check_refuses_with_its_own_reason() {
        let mut v = sample();
        v.format_version = 99;
        assert_eq!(v.check(), Err(ParamsError::Version));
        let mut c = sample();
        c.node_count = MAX_PARAM_NODES as u32 + 1;
        assert_eq!(c.seal().check(), Err(ParamsError::Count));
        let mut x = sample();
        x.air_density_kg_m3 = f64::NAN;
        assert_eq!(x.seal().check(), Err(ParamsError::Value));
        let mut l = sample();
        l.node_arc_length_m.swap(1, 2);
        assert_eq!(l.seal().check(), Err(ParamsError::Layout));
        let mut n = sample();
        n.engine_node[4] = 5;
        assert_eq!(n.seal().check(), Err(ParamsError::NodeIndex));
    }

    #[test]
    fn codes_are_distinct_and_described() {
        for (i, (e, c, d)) in ParamsError::TABLE.iter().enumerate() {
            assert_eq!(e.code(), *c);
            assert_eq!(*c as usize, i + 1);
            assert!(!d.is_empty() && e.describe() == *d);
        }
    }

    #[test]
    fn the_crc_is_that_of_the_postcard_encoding() {
        let p = sample();
        let mut unsealed = p;
        unsealed.crc32 = 0;
        let mut buf = [0u8; 4096];
        let bytes = postcard::to_slice(&unsealed, &mut buf).unwrap();
        assert_eq!(p.crc32, PARAMS_CRC.checksum(bytes));
    }
}
