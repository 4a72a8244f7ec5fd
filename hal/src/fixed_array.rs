//! Serde for fixed arrays as a tuple of `N` elements, as serde writes arrays (the wire format
//! is the same), with two differences that matter on a flight computer: any length (serde's own
//! impls stop at 32), and one decoding loop per element type instead of serde's unrolled code
//! per length (flash). The deserializer is panic-free: a short sequence is an error.

use core::fmt;
use core::marker::PhantomData;
use serde::de::{Error, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Serialize `a` as a tuple.
pub fn serialize<S: Serializer, T: Serialize, const N: usize>(
    a: &[T; N],
    s: S,
) -> Result<S::Ok, S::Error> {
    let mut t = s.serialize_tuple(N)?;
    for x in a {
        t.serialize_element(x)?;
    }
    t.end()
}

struct ArrayVisitor<T, const N: usize>(PhantomData<T>);

impl<'de, T: Deserialize<'de> + Default + Copy, const N: usize> Visitor<'de>
    for ArrayVisitor<T, N>
{
    type Value = [T; N];
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "an array of {N} elements")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; N], A::Error> {
        let mut out = [T::default(); N];
        fill(&mut seq, &mut out)?;
        Ok(out)
    }
}

/// The elements of `seq` into `out`; not generic over the length, so every array of one
/// element type shares one copy of the decoding code (flash on the flight computer).
#[inline(never)]
fn fill<'de, A: SeqAccess<'de>, T: Deserialize<'de>>(
    seq: &mut A,
    out: &mut [T],
) -> Result<(), A::Error> {
    for (i, slot) in out.iter_mut().enumerate() {
        *slot = seq
            .next_element()?
            .ok_or_else(|| A::Error::invalid_length(i, &"a longer array"))?;
    }
    Ok(())
}

/// Deserialize a tuple of `N` elements.
pub fn deserialize<'de, D: Deserializer<'de>, T, const N: usize>(d: D) -> Result<[T; N], D::Error>
where
    T: Deserialize<'de> + Default + Copy,
{
    d.deserialize_tuple(N, ArrayVisitor::<T, N>(PhantomData))
}
