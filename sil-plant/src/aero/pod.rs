//! Pod strips of the P&H 2006 configuration as point loads on the wing reference line.
//!
//! Each pod is a lifting strip of chord = wing chord, `CL_alpha = 5`, `CD0 = 0.02`, acting over
//! the 1.8288 m pod length (reference §1.1/§1.3). **(choice)** The pod is taken as a vertical
//! member hanging below the reference line (its mass hangs 0.9144 m = half the pod length below
//! the line), so the pod strip's span axis points down: in symmetric flight it adds drag only and
//! its "lift" is a side force against sideslip. Evidence: the reference rigid trim alpha at zero
//! payload (3.12 deg) is reproduced by hand (3.09 deg) without pod lift; with horizontal lifting
//! pods it would be 2.91 deg (see `docs/theory/aero.md` §8).
//!
//! The pod strip is evaluated quasi-steadily at the pod centre and integrated over its length
//! (one strip per pod); loads are returned as a force and a moment about the attachment point on
//! the reference line, in the attachment's frame B.

use super::strip::{LoadJacobian, SectionAero, SectionMotion, quasi_steady_loads};
use nalgebra::{Matrix3, Vector3};

/// Pod length over which the pod strip acts, m (reference §1.1).
pub const POD_LENGTH_M: f64 = 1.8288;
/// Distance of the pod centre (and pod mass) below the reference line, m (reference §1.1).
pub const POD_DROP_M: f64 = 0.9144;

/// One pod strip attached to a point of the wing reference line (immutable model data).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PodStrip {
    /// Section of the pod strip (in the pod's own strip frame P).
    pub section: SectionAero,
    /// Length over which the strip acts, m.
    pub length_m: f64,
    /// Pod-strip centre relative to the attachment point, attachment frame B components, m.
    pub offset_b_m: Vector3<f64>,
    /// `c_pb`: maps B components to pod-strip frame P components (rows: P axes in B).
    /// P axis 1 is the strip span axis, 2 forward (leading edge), 3 = 1 x 2.
    pub c_pb: Matrix3<f64>,
}

/// Jacobians of the pod point loads (force and moment about the attachment, B components) with
/// respect to the attachment point's air-relative motion (B components).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PodJacobian {
    /// d F / d v.
    pub d_force_d_velocity: Matrix3<f64>,
    /// d F / d omega.
    pub d_force_d_omega: Matrix3<f64>,
    /// d F / d v_dot.
    pub d_force_d_velocity_rate: Matrix3<f64>,
    /// d F / d omega_dot.
    pub d_force_d_omega_rate: Matrix3<f64>,
    /// d M / d v.
    pub d_moment_d_velocity: Matrix3<f64>,
    /// d M / d omega.
    pub d_moment_d_omega: Matrix3<f64>,
    /// d M / d v_dot.
    pub d_moment_d_velocity_rate: Matrix3<f64>,
    /// d M / d omega_dot.
    pub d_moment_d_omega_rate: Matrix3<f64>,
}

/// Point loads of a pod on its attachment point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PodLoads {
    /// Force on the attachment point, B components, N.
    pub force_b_n: Vector3<f64>,
    /// Moment about the attachment point, B components, N m.
    pub moment_b_n_m: Vector3<f64>,
}

fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a[2], a[1], a[2], 0.0, -a[0], -a[1], a[0], 0.0)
}

impl PodStrip {
    /// P&H 2006 pod: vertical, centre 0.9144 m below the attachment, span axis down
    /// (P1 = -B3, P2 = B2, P3 = P1 x P2 = B1), section [`SectionAero::pod_ph2006`].
    pub fn ph2006() -> Self {
        Self {
            section: SectionAero::pod_ph2006(),
            length_m: POD_LENGTH_M,
            offset_b_m: Vector3::new(0.0, 0.0, -POD_DROP_M),
            c_pb: Matrix3::new(0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0),
        }
    }

    /// A vertical pod strip (span axis along −3 of the attachment frame H) centred
    /// `drop_m` below the attachment point (negative: above), with `section` and `length_m`.
    /// `h` is the attachment frame relative to the node frame B (`x_H = h x_B`,
    /// [`crate::vehicle_file::attachment_frame`]); the geometry is stored in B components:
    /// `offset_b = hᵀ (0, 0, −drop_m)`, `c_pb = c_ph h` with `c_ph` of [`Self::ph2006`].
    pub fn hanging(section: SectionAero, length_m: f64, drop_m: f64, h: &Matrix3<f64>) -> Self {
        let base = Self::ph2006();
        Self {
            section,
            length_m,
            offset_b_m: h.transpose() * Vector3::new(0.0, 0.0, -drop_m),
            c_pb: base.c_pb * h,
        }
    }

    /// Quasi-steady pod loads for the attachment point's air-relative motion `motion` (B
    /// components; the pod frame is rigidly attached). Fills `jac` if given.
    pub fn loads(
        &self,
        density_kg_m3: f64,
        motion: &SectionMotion,
        jac: Option<&mut PodJacobian>,
    ) -> PodLoads {
        let r = self.offset_b_m;
        let p = self.c_pb;
        let pt = p.transpose();
        let w = motion.omega_b_rad_s;
        // Rigid attachment: v_c = v + w x r, v_c_dot = v_dot + w_dot x r (B components).
        let pm = SectionMotion {
            velocity_b_m_s: p * (motion.velocity_b_m_s + w.cross(&r)),
            omega_b_rad_s: p * w,
            velocity_rate_b_m_s2: p
                * (motion.velocity_rate_b_m_s2 + motion.omega_rate_b_rad_s2.cross(&r)),
            omega_rate_b_rad_s2: p * motion.omega_rate_b_rad_s2,
        };
        let l = self.length_m;
        let mut lj = LoadJacobian::default();
        let want = jac.is_some();
        let s = quasi_steady_loads(
            &self.section,
            density_kg_m3,
            &pm,
            0.0,
            if want { Some(&mut lj) } else { None },
        );
        let force_b_n = pt * s.force_b_n_per_m * l;
        let moment_b_n_m = pt * s.moment_b_n_m_per_m * l + r.cross(&force_b_n);
        if let Some(j) = jac {
            let rx = skew(&r);
            // d(v_c)/d(omega) = -[r]x ; same for the rates.
            let jf = |a: &Matrix3<f64>| pt * a * p * l;
            j.d_force_d_velocity = jf(&lj.d_force_d_velocity);
            j.d_force_d_omega = jf(&lj.d_force_d_omega) - jf(&lj.d_force_d_velocity) * rx;
            j.d_force_d_velocity_rate = jf(&lj.d_force_d_velocity_rate);
            j.d_force_d_omega_rate =
                jf(&lj.d_force_d_omega_rate) - jf(&lj.d_force_d_velocity_rate) * rx;
            j.d_moment_d_velocity = jf(&lj.d_moment_d_velocity) + rx * j.d_force_d_velocity;
            j.d_moment_d_omega = jf(&lj.d_moment_d_omega) - jf(&lj.d_moment_d_velocity) * rx
                + rx * j.d_force_d_omega;
            j.d_moment_d_velocity_rate =
                jf(&lj.d_moment_d_velocity_rate) + rx * j.d_force_d_velocity_rate;
            j.d_moment_d_omega_rate = jf(&lj.d_moment_d_omega_rate)
                - jf(&lj.d_moment_d_velocity_rate) * rx
                + rx * j.d_force_d_omega_rate;
        }
        PodLoads {
            force_b_n,
            moment_b_n_m,
        }
    }
}
