//! The wire form of [`StrainArray`]: the stations in use only.
//!
//! A frame has room for [`MAX_STRAIN_STATIONS`] stations, but a vehicle uses `station_count`
//! of them (24 on the seed wing). Sending only those halves the sensor frame on a serial link
//! for such a vehicle (the PIL link is paced by it). Entries past `station_count` are ignored
//! by every consumer and decode as zero. A decoded array whose lists are not all
//! `min(station_count, MAX_STRAIN_STATIONS)` long is an error.

use crate::messages::{MAX_STRAIN_STATIONS, StrainArray};
use core::fmt;
use core::marker::PhantomData;
use serde::de::{Error, SeqAccess, Visitor};
use serde::ser::{SerializeSeq, SerializeStruct};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Stations sent for a `station_count`.
fn used(station_count: u32) -> usize {
    usize::try_from(station_count).map_or(MAX_STRAIN_STATIONS, |n| n.min(MAX_STRAIN_STATIONS))
}

/// A slice as a length-prefixed sequence.
struct Used<'a, T>(&'a [T]);

impl<T: Serialize> Serialize for Used<'_, T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut q = s.serialize_seq(Some(self.0.len()))?;
        for x in self.0 {
            q.serialize_element(x)?;
        }
        q.end()
    }
}

impl Serialize for StrainArray {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let n = used(self.station_count);
        let mut t = s.serialize_struct("StrainArray", 6)?;
        t.serialize_field("station_count", &self.station_count)?;
        t.serialize_field("station_valid", &self.station_valid)?;
        t.serialize_field(
            "arc_length_m",
            &Used(self.arc_length_m.get(..n).unwrap_or(&[])),
        )?;
        t.serialize_field(
            "curvature_b_per_m",
            &Used(self.curvature_b_per_m.get(..n).unwrap_or(&[])),
        )?;
        t.serialize_field(
            "axial_strain",
            &Used(self.axial_strain.get(..n).unwrap_or(&[])),
        )?;
        t.serialize_field(
            "temperature_k",
            &Used(self.temperature_k.get(..n).unwrap_or(&[])),
        )?;
        t.end()
    }
}

/// Up to [`MAX_STRAIN_STATIONS`] decoded entries, the rest zero.
struct Filled<T> {
    values: [T; MAX_STRAIN_STATIONS],
    len: usize,
}

struct FilledVisitor<T>(PhantomData<T>);

impl<'de, T: Deserialize<'de> + Default + Copy> Visitor<'de> for FilledVisitor<T> {
    type Value = Filled<T>;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "at most {MAX_STRAIN_STATIONS} stations")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Filled<T>, A::Error> {
        let mut out = Filled {
            values: [T::default(); MAX_STRAIN_STATIONS],
            len: 0,
        };
        fill(&mut seq, &mut out.values, &mut out.len)?;
        Ok(out)
    }
}

/// The elements of `seq` into `out`, counting them in `len`; an element beyond `out` is an
/// error. Not generic over the length, so each element type has one copy (flight flash).
#[inline(never)]
fn fill<'de, A: SeqAccess<'de>, T: Deserialize<'de>>(
    seq: &mut A,
    out: &mut [T],
    len: &mut usize,
) -> Result<(), A::Error> {
    while let Some(x) = seq.next_element()? {
        let Some(slot) = out.get_mut(*len) else {
            return Err(A::Error::invalid_length(
                *len + 1,
                &"no more stations than a frame holds",
            ));
        };
        *slot = x;
        *len += 1;
    }
    Ok(())
}

impl<'de, T: Deserialize<'de> + Default + Copy> Deserialize<'de> for Filled<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_seq(FilledVisitor(PhantomData))
    }
}

struct StrainVisitor;

const FIELDS: &[&str] = &[
    "station_count",
    "station_valid",
    "arc_length_m",
    "curvature_b_per_m",
    "axial_strain",
    "temperature_k",
];

impl<'de> Visitor<'de> for StrainVisitor {
    type Value = StrainArray;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a strain array")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<StrainArray, A::Error> {
        let missing = |i: usize| A::Error::invalid_length(i, &"six strain-array fields");
        let station_count: u32 = seq.next_element()?.ok_or_else(|| missing(0))?;
        let station_valid: u64 = seq.next_element()?.ok_or_else(|| missing(1))?;
        let arc: Filled<f32> = seq.next_element()?.ok_or_else(|| missing(2))?;
        let curvature: Filled<[f32; 3]> = seq.next_element()?.ok_or_else(|| missing(3))?;
        let axial: Filled<f32> = seq.next_element()?.ok_or_else(|| missing(4))?;
        let temperature: Filled<f32> = seq.next_element()?.ok_or_else(|| missing(5))?;
        let n = used(station_count);
        for len in [arc.len, curvature.len, axial.len, temperature.len] {
            if len != n {
                return Err(A::Error::invalid_length(len, &"station_count stations"));
            }
        }
        Ok(StrainArray {
            station_count,
            station_valid,
            arc_length_m: arc.values,
            curvature_b_per_m: curvature.values,
            axial_strain: axial.values,
            temperature_k: temperature.values,
        })
    }
}

impl<'de> Deserialize<'de> for StrainArray {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_struct("StrainArray", FIELDS, StrainVisitor)
    }
}
