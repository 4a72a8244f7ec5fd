//! The controller's configuration from a vehicle parameter set ([`hal::VehicleParams`]): the
//! vehicle's numbers come from its file (built on the host, sent over the link), the flight
//! software adds its own tuning (gains, limits, filters, sensor-processing settings).
//!
//! What the flight software chooses, for every vehicle (`docs/porting.md`):
//! - the reference line's curvature tapers to zero at the free tips, with 4 integration
//!   sub-steps per interval and a 0.1-s deformation-rate filter ([`WingGeometry::new`]);
//! - the wing's mass is lumped on the nodes (trapezoidal rule), rotary inertia included;
//! - gains and limits of every stage are the seed tuning (paper values where it gives them),
//!   with the thrust limits set to the vehicle's engine limit;
//! - a 0.2-s structural-mode filter on Ω_M; onboard mass estimation off.

use crate::Real;
use crate::controller::{ConfigError, ControllerConfig};
use crate::guidance::GuidanceConfig;
use crate::health::SupervisorConfig;
use crate::mass::MassEstimatorConfig;
use crate::mean_axis::{MassModel, PointMass, RotaryInertia};
use crate::model::{AeroCoefficients, ENGINE_COUNT, SectionProperties};
use crate::ndi::NdiConfig;
use crate::shape::{Extrapolation, HalfWing, WingGeometry};
use hal::VehicleParams;
use hal::params::{HalfWingParams, MAX_PARAM_KINKS, MAX_PARAM_NODES, MAX_PARAM_STATIONS};
use nalgebra::{Matrix3, Vector3};

/// Integration sub-steps per interval of the shape reconstruction.
const SHAPE_SUBSTEPS: usize = 4;
/// Time constant of the deformation-rate filter of the shape estimator (s).
const SHAPE_RATE_FILTER_S: f64 = 0.1;
/// Time constant of the structural-mode low-pass on Ω_M (s).
const OMEGA_FILTER_S: f64 = 0.2;

#[inline(never)]
fn half_wing<T: Real>(h: &HalfWingParams) -> HalfWing<T> {
    let mut kinks = [(T::zero(), T::zero()); MAX_PARAM_KINKS];
    let used = VehicleParams::kinks(h);
    for (slot, k) in kinks.iter_mut().zip(used) {
        *slot = (T::cast_f64(k.abs_arc_length_m), T::cast_f64(k.dihedral_rad));
    }
    HalfWing::straight_with_kinks(
        T::cast_f64(h.tip_abs_arc_length_m),
        kinks.get(..used.len()).unwrap_or(&[]),
    )
}

fn vec3<T: Real>(v: [f64; 3]) -> Vector3<T> {
    Vector3::new(T::cast_f64(v[0]), T::cast_f64(v[1]), T::cast_f64(v[2]))
}

/// The controller configuration of the vehicle `p` with the payload estimate `payload_kg`, in
/// a controller of capacities `NS` stations, `NN` nodes, `NM` mass bodies (module docs). The
/// set is checked first ([`VehicleParams::check`]: [`ConfigError::Params`]); a layout the
/// capacities cannot hold is refused ([`ConfigError::Geometry`], [`ConfigError::Mass`]).
pub fn config_from_params<T: Real, const NS: usize, const NN: usize, const NM: usize>(
    p: &VehicleParams,
    payload_kg: T,
) -> Result<ControllerConfig<T, NS, NN, NM>, ConfigError> {
    p.check().map_err(ConfigError::Params)?;
    let mut nodes = [T::zero(); MAX_PARAM_NODES];
    for (n, s) in nodes.iter_mut().zip(p.nodes()) {
        *n = T::cast_f64(*s);
    }
    let nodes = nodes.get(..p.nodes().len()).unwrap_or(&[]);
    let mut stations = [T::zero(); MAX_PARAM_STATIONS];
    for (n, s) in stations.iter_mut().zip(p.stations()) {
        *n = T::cast_f64(*s);
    }
    let stations = stations.get(..p.stations().len()).unwrap_or(&[]);
    let geometry = WingGeometry::new(
        half_wing(&p.right),
        half_wing(&p.left),
        nodes,
        stations,
        Extrapolation::TaperToTip,
        SHAPE_SUBSTEPS,
        T::cast_f64(SHAPE_RATE_FILTER_S),
    )
    .map_err(ConfigError::Geometry)?;

    let s = &p.section;
    let inertia = [
        T::cast_f64(s.inertia_per_length_b_kg_m[0]),
        T::cast_f64(s.inertia_per_length_b_kg_m[1]),
        T::cast_f64(s.inertia_per_length_b_kg_m[2]),
    ];
    let mut mass = MassModel::default();
    mass.add_beam(nodes, T::cast_f64(s.mass_per_length_kg_m), inertia)
        .map_err(ConfigError::Mass)?;
    let payload_body = mass.active().len();
    mass.push(PointMass {
        node: p.payload_node as usize,
        offset_b_m: vec3(p.payload_offset_b_m),
        mass_kg: payload_kg,
        inertia_b_kg_m2: Matrix3::zeros(),
    })
    .map_err(ConfigError::Mass)?;
    for m in p.point_masses() {
        mass.push(PointMass {
            node: m.node as usize,
            offset_b_m: vec3(m.offset_b_m),
            mass_kg: T::cast_f64(m.mass_kg),
            inertia_b_kg_m2: Matrix3::from_diagonal(&vec3(m.inertia_b_kg_m2)),
        })
        .map_err(ConfigError::Mass)?;
    }

    let mut engine_nodes = [0usize; ENGINE_COUNT];
    for (e, n) in engine_nodes.iter_mut().zip(p.engine_node) {
        *e = n as usize;
    }
    let thrust_max_n = T::cast_f64(p.engine_max_thrust_n);
    let mut ndi = NdiConfig::seed();
    ndi.thrust_max_n = thrust_max_n;
    let mut supervisor = SupervisorConfig::seed();
    supervisor.allocation.thrust_max_n = thrust_max_n;

    Ok(ControllerConfig {
        geometry,
        mass,
        payload_body,
        rotary_inertia: RotaryInertia::Include,
        engine_nodes,
        section: SectionProperties {
            mass_per_length_kg_m: T::cast_f64(s.mass_per_length_kg_m),
            inertia_per_length_b_kg_m: Vector3::new(inertia[0], inertia[1], inertia[2]),
            chord_m: T::cast_f64(s.chord_m),
            reference_axis_chord_fraction: T::cast_f64(s.reference_axis_chord_fraction),
            aero: AeroCoefficients {
                cl_alpha_per_rad: T::cast_f64(s.cl_alpha_per_rad),
                cl0: T::cast_f64(s.cl0),
                cd0: T::cast_f64(s.cd0),
                cm0: T::cast_f64(s.cm0),
                cl_delta_per_rad: T::cast_f64(s.cl_delta_per_rad),
                cm_delta_per_rad: T::cast_f64(s.cm_delta_per_rad),
            },
        },
        air_density_kg_m3: T::cast_f64(p.air_density_kg_m3),
        gravity_m_s2: T::cast_f64(p.gravity_m_s2),
        ndi,
        rate_filter_time_constant_s: T::cast_f64(OMEGA_FILTER_S),
        mass_estimator: MassEstimatorConfig::seed(),
        supervisor,
        guidance: GuidanceConfig::seed(),
        gnss_origin_i_m: [0.0; 3],
        params_crc32: p.crc32,
    })
}
