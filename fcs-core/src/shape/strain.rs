//! Mapping of the hal strain frame (f32 wire data) onto the stations of a geometry.

use super::WingGeometry;
use crate::Real;
use nalgebra::Vector3;

#[cfg(doc)]
use super::ShapeEstimator;

/// Why a [`hal::StrainArray`] could not be mapped onto a geometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StrainMappingError {
    /// `station_count` differs from the geometry's.
    CountMismatch,
    /// A station's arc length differs from the geometry's by more than 1 mm.
    ArcLengthMismatch,
}

/// Map one [`hal::StrainArray`] (f32 wire data) onto the stations of a geometry: fills the
/// curvatures and validity flags of the stations in use (`station_valid` bit j; a station is also invalid if the
/// frame-level `strain_channel_valid` is false). The station layout must match the geometry (count
/// and arc lengths within 1 mm); otherwise every station is marked invalid and the mismatch is
/// returned, so [`ShapeEstimator::update`] then holds the previous shape.
pub fn stations_from_hal<T: Real, const NS: usize, const NN: usize>(
    geometry: &WingGeometry<T, NS, NN>,
    strain: &hal::StrainArray,
    strain_channel_valid: bool,
    kappa_b_per_m: &mut [Vector3<T>; NS],
    valid: &mut [bool; NS],
) -> Result<(), StrainMappingError> {
    *valid = [false; NS];
    let n = geometry.station_count;
    if usize::try_from(strain.station_count).ok() != Some(n) || n > hal::MAX_STRAIN_STATIONS {
        return Err(StrainMappingError::CountMismatch);
    }
    let tol = T::cast_f64(1.0e-3);
    if geometry
        .stations()
        .iter()
        .zip(strain.arc_length_m.iter())
        .any(|(g, h)| (*g - T::cast_f32(*h)).abs() > tol)
    {
        return Err(StrainMappingError::ArcLengthMismatch);
    }
    for (j, ((k, v), src)) in kappa_b_per_m
        .iter_mut()
        .zip(valid.iter_mut())
        .zip(strain.curvature_b_per_m.iter())
        .take(n)
        .enumerate()
    {
        let [a, b, c] = *src;
        *k = Vector3::new(T::cast_f32(a), T::cast_f32(b), T::cast_f32(c));
        let bit = u32::try_from(j)
            .ok()
            .and_then(|j| 1u64.checked_shl(j))
            .unwrap_or(0);
        *v = strain_channel_valid && (strain.station_valid & bit) != 0;
    }
    Ok(())
}
