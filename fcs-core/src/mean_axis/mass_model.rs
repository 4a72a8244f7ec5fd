//! The onboard mass model (point masses with rotary inertia on the shape's nodes) and the choice
//! of which inertias enter the mean-axis angular velocity.

use super::INPUT_LIMIT;
use crate::FNorm;
use crate::Real;
use crate::real::{zero_matrix3, zero_vector3};
use nalgebra::{Matrix3, Vector3};

// Named only in documentation.
#[cfg(doc)]
use super::MeanAxisEstimator;

/// One rigid body of the mass model: a point mass with rotary inertia, attached to a node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointMass<T> {
    /// Index of the node (in the shape's node list) that carries the body.
    pub node: usize,
    /// Offset of the body's cg from the node's reference-line point, node-frame B components (m)
    /// (e.g. a pod hanging below the wing: (0, 0, −0.9144)).
    pub offset_b_m: Vector3<T>,
    /// Mass (kg), >= 0.
    pub mass_kg: T,
    /// Inertia about the body's own cg, node-frame B components (kg m²), symmetric.
    pub inertia_b_kg_m2: Matrix3<T>,
}

impl<T: Real> Default for PointMass<T> {
    fn default() -> Self {
        Self {
            node: 0,
            offset_b_m: Vector3::zeros(),
            mass_kg: T::zero(),
            inertia_b_kg_m2: Matrix3::zeros(),
        }
    }
}

/// Why a mass model was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MassModelError {
    /// No room left (capacity `NM`).
    Full,
    /// A node index is not below the shape's node count.
    BadNode,
    /// Negative, non-finite or implausible (> [`INPUT_LIMIT`]) mass, offset or inertia, or a
    /// non-symmetric inertia.
    BadValue,
    /// Fewer than two nodes for a beam, or node arc lengths not increasing.
    BadBeam,
}

/// Onboard mass model: a fixed-capacity array of point masses (built by host code from the
/// vehicle file; the payload entry can be changed in flight with
/// [`MeanAxisEstimator::set_point_mass`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassModel<T, const NM: usize> {
    /// Entries in use.
    pub count: usize,
    /// The bodies; entries past `count` are ignored.
    pub points: [PointMass<T>; NM],
}

impl<T: Real, const NM: usize> Default for MassModel<T, NM> {
    fn default() -> Self {
        Self {
            count: 0,
            points: [PointMass::default(); NM],
        }
    }
}

impl<T: Real> PointMass<T> {
    /// No mass at node 0, in `const` contexts.
    pub const fn blank() -> Self {
        Self {
            node: 0,
            offset_b_m: zero_vector3(),
            mass_kg: T::ZERO,
            inertia_b_kg_m2: zero_matrix3(),
        }
    }
}

impl<T: Real, const NM: usize> MassModel<T, NM> {
    /// No body (the default), in `const` contexts.
    pub const fn blank() -> Self {
        Self {
            count: 0,
            points: [PointMass::blank(); NM],
        }
    }

    /// The bodies in use.
    pub fn active(&self) -> &[PointMass<T>] {
        self.points.get(..self.count).unwrap_or(&[])
    }

    /// Total mass (kg).
    pub fn total_mass_kg(&self) -> T {
        self.active()
            .iter()
            .fold(T::zero(), |acc, p| acc + p.mass_kg)
    }

    /// Append a body; returns its index.
    pub fn push(&mut self, p: PointMass<T>) -> Result<usize, MassModelError> {
        check_point(&p)?;
        let i = self.count;
        let slot = self.points.get_mut(i).ok_or(MassModelError::Full)?;
        *slot = p;
        self.count += 1;
        Ok(i)
    }

    /// Lump a uniform beam onto its nodes: node n gets the mass μ L_n and the rotary inertia
    /// diag(i11, i22, i33) L_n (B components, per-length section inertias of reference §1.2),
    /// where L_n is the tributary length (half the distance to each neighbour; the end nodes are
    /// taken as the beam ends). This is the trapezoidal rule for the mass integrals: the
    /// translational inertia of a uniform straight wing is over-estimated by h²/(2a²) relative
    /// (h node spacing, a half span; 0.35 % for 24 elements on the 73-m wing).
    pub fn add_beam(
        &mut self,
        node_arc_length_m: &[T],
        mass_per_length_kg_m: T,
        section_inertia_per_length_kg_m: [T; 3],
    ) -> Result<(), MassModelError> {
        let nn = node_arc_length_m.len();
        if nn < 2
            || node_arc_length_m.windows(2).any(|w| match w {
                [a, b] => b <= a,
                _ => false,
            })
        {
            return Err(MassModelError::BadBeam);
        }
        let [i11, i22, i33] = section_inertia_per_length_kg_m;
        let half = T::cast_f64(0.5);
        for n in 0..nn {
            let s = node_arc_length_m.get(n).copied().unwrap_or_else(T::zero);
            let prev = n
                .checked_sub(1)
                .and_then(|k| node_arc_length_m.get(k))
                .copied()
                .unwrap_or(s);
            let next = node_arc_length_m.get(n + 1).copied().unwrap_or(s);
            let l = (next - prev) * half;
            self.push(PointMass {
                node: n,
                offset_b_m: Vector3::zeros(),
                mass_kg: mass_per_length_kg_m * l,
                inertia_b_kg_m2: Matrix3::from_diagonal(&Vector3::new(i11 * l, i22 * l, i33 * l)),
            })?;
        }
        Ok(())
    }
}

impl<T: Real, const NM: usize> MassModel<T, NM> {
    /// Every body in use on one of the first `node_count` nodes and physically valid (what
    /// [`MeanAxisEstimator::new`] requires).
    pub fn validate(&self, node_count: usize) -> Result<(), MassModelError> {
        for p in self.active() {
            if p.node >= node_count {
                return Err(MassModelError::BadNode);
            }
            check_point(p)?;
        }
        Ok(())
    }
}

fn check_point<T: Real>(p: &PointMass<T>) -> Result<(), MassModelError> {
    let finite = p.mass_kg.is_finite_real()
        && p.offset_b_m.iter().all(|x| x.is_finite_real())
        && p.inertia_b_kg_m2.iter().all(|x| x.is_finite_real());
    let asym = (p.inertia_b_kg_m2 - p.inertia_b_kg_m2.transpose()).fnorm();
    let scale = p.inertia_b_kg_m2.fnorm() + T::one();
    let lim = T::cast_f64(INPUT_LIMIT);
    let bounded = p.mass_kg <= lim
        && p.offset_b_m.iter().all(|x| x.abs() <= lim)
        && p.inertia_b_kg_m2.iter().all(|x| x.abs() <= lim);
    if !finite || !bounded || p.mass_kg < T::zero() || asym > scale * T::cast_f64(1e-6) {
        return Err(MassModelError::BadValue);
    }
    Ok(())
}

/// Which rigid-body inertias enter the mean-axis angular velocity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RotaryInertia {
    /// I_cg and H_cg include the bodies' own inertias (default; zero total relative angular
    /// momentum).
    #[default]
    Include,
    /// The paper's Eq. 13 literally: Ω_M = (Eq. 6 inertia)^{-1} Σ ρ × μ V.
    PaperEq13,
}
