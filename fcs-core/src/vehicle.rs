//! The seed vehicle's onboard configuration: geometry, sensor layout and mass model of the
//! flying wing the paper flies (reference §1: P&H 2006 wing without pods, torsional stiffness
//! ×5, payload as a point mass at the centre).
//!
//! A flight build embeds this default; host code (the SIL runner) builds the same structures
//! from `vehicles/flying-wing.toml` and the tests check that both agree.
//!
//! The flight controller's sizes are capacities ([`MAX_STATIONS`], [`MAX_NODES`],
//! [`MAX_MASS_BODIES`], [`MAX_STRIPS`]; [`FlightController`]): the seed vehicle fills 24 / 25 /
//! 26 / 24 of them, and another vehicle's counts come with its configuration. The `*_with_capacity`
//! builders give the same vehicle in a controller of any capacities that hold it
//! ([`SeedController`] is the smallest).

use crate::Real;
use crate::controller::{ConfigError, ControllerConfig};
use crate::guidance::GuidanceConfig;
use crate::health::SupervisorConfig;
use crate::mean_axis::{MassModel, MassModelError, PointMass, RotaryInertia};
use crate::model::{AeroCoefficients, SectionProperties};
use crate::ndi::NdiConfig;
use crate::shape::{Extrapolation, GeometryError, HalfWing, WingGeometry};
use nalgebra::{Matrix3, Vector3};

/// Half span along the beam (m): 24.384 m flat plus 12.192 m at 10° dihedral.
pub const HALF_SPAN_M: f64 = 36.576;
/// Arc length of the dihedral break from the root (m).
pub const KINK_ABS_ARC_LENGTH_M: f64 = 24.384;
/// Dihedral of the outboard sections (rad), 10°.
pub const DIHEDRAL_RAD: f64 = 10.0 * core::f64::consts::PI / 180.0;
/// Chord (m).
pub const CHORD_M: f64 = 2.4384;
/// Mass per length (kg/m).
pub const MASS_PER_LENGTH_KG_M: f64 = 8.929;
/// Section mass moments of inertia per length i11, i22, i33 (kg m).
pub const SECTION_INERTIA_KG_M: [f64; 3] = [4.147, 0.691, 3.456];
/// Signed arc lengths of the five engines, left tip engine first (m).
pub const ENGINE_ARC_LENGTH_M: [f64; 5] = [-24.384, -12.192, 0.0, 12.192, 24.384];
/// Spacing of the engines along the span (m): engine k sits at s = (k − 2) × 12.192 m.
pub const ENGINE_SPACING_M: f64 = 12.192;
/// Sea-level air density (kg/m³), reference §1.4.
pub const AIR_DENSITY_KG_M3: f64 = 1.225;
/// Standard gravity (m/s²).
pub const GRAVITY_M_S2: f64 = 9.80665;
/// Light payload (kg), 100 lb.
pub const PAYLOAD_LIGHT_KG: f64 = 45.35;
/// Heavy payload (kg), 400 lb.
pub const PAYLOAD_HEAVY_KG: f64 = 181.4;
/// Number of onboard nodes: 24 elements of 3.048 m (10 ft) over the span, so the kinks
/// (±24.384 m) and every engine station fall on nodes.
pub const NODE_COUNT: usize = 25;
/// Number of strain-sensor stations: one at each element midpoint.
pub const STATION_COUNT: usize = 24;
/// Element length of the onboard grid (m).
pub const ELEMENT_LENGTH_M: f64 = 2.0 * HALF_SPAN_M / (NODE_COUNT as f64 - 1.0);
/// Bodies in the onboard mass model: one per node, plus the payload.
pub const MASS_COUNT: usize = NODE_COUNT + 1;
/// Index of the payload body in [`seed_mass_model`].
pub const PAYLOAD_BODY: usize = NODE_COUNT;
/// Index of the centre node (s = 0).
pub const CENTRE_NODE: usize = NODE_COUNT / 2;

/// Strain-station capacity of the flight controller: a station per element of a 48-element
/// wing (a [`hal::SensorFrame`] carries [`hal::MAX_STRAIN_STATIONS`] of them today, and the
/// controller refuses a layout wider than that).
pub const MAX_STATIONS: usize = 48;
/// Node capacity of the flight controller: 48 elements over the span.
pub const MAX_NODES: usize = MAX_STRIPS + 1;
/// Mass-body capacity of the flight controller: one per node plus payload, pods and engines.
pub const MAX_MASS_BODIES: usize = 64;
/// Strip capacity of the flight controller (one strip per element).
pub const MAX_STRIPS: usize = 48;

/// The flight controller: capacities fixed at compile time, the vehicle's counts from its
/// configuration. One build flies the seed vehicle ([`seed_config`]) or any vehicle that fits.
pub type FlightController<T> =
    crate::controller::Controller<T, MAX_STATIONS, MAX_NODES, MAX_MASS_BODIES, MAX_STRIPS>;

/// The configuration of a [`FlightController`].
pub type FlightConfig<T> = ControllerConfig<T, MAX_STATIONS, MAX_NODES, MAX_MASS_BODIES>;

/// Signed arc lengths of the onboard nodes (m), left tip to right tip.
pub fn node_arc_lengths<T: Real>() -> [T; NODE_COUNT] {
    let mut s = [T::zero(); NODE_COUNT];
    for (k, v) in s.iter_mut().enumerate() {
        *v = T::cast_f64(-HALF_SPAN_M + ELEMENT_LENGTH_M * k as f64);
    }
    s
}

/// Signed arc lengths of the strain-sensor stations (m): element midpoints.
pub fn station_arc_lengths<T: Real>() -> [T; STATION_COUNT] {
    let mut s = [T::zero(); STATION_COUNT];
    for (k, v) in s.iter_mut().enumerate() {
        *v = T::cast_f64(-HALF_SPAN_M + ELEMENT_LENGTH_M * (k as f64 + 0.5));
    }
    s
}

/// The seed wing's undeformed geometry at the flight controller's capacities
/// ([`seed_geometry_with_capacity`]).
pub fn seed_geometry<T: Real>() -> Result<WingGeometry<T, MAX_STATIONS, MAX_NODES>, GeometryError> {
    seed_geometry_with_capacity()
}

/// The seed wing's undeformed geometry with the default sensor layout, in a geometry of
/// capacities `NS` ≥ 24 stations and `NN` ≥ 25 nodes: 4 integration sub-steps per interval,
/// 0.1 s deformation-rate filter, curvature tapered to zero at the free tips.
pub fn seed_geometry_with_capacity<T: Real, const NS: usize, const NN: usize>()
-> Result<WingGeometry<T, NS, NN>, GeometryError> {
    let kinks = [(
        T::cast_f64(KINK_ABS_ARC_LENGTH_M),
        T::cast_f64(DIHEDRAL_RAD),
    )];
    let half = HalfWing::straight_with_kinks(T::cast_f64(HALF_SPAN_M), &kinks);
    WingGeometry::new(
        half,
        half,
        &node_arc_lengths(),
        &station_arc_lengths(),
        Extrapolation::TaperToTip,
        4,
        T::cast_f64(0.1),
    )
}

/// The seed vehicle's mass model at the flight controller's capacity
/// ([`seed_mass_model_with_capacity`]).
pub fn seed_mass_model<T: Real>(
    payload_kg: T,
) -> Result<MassModel<T, MAX_MASS_BODIES>, MassModelError> {
    seed_mass_model_with_capacity(payload_kg)
}

/// The seed vehicle's mass model in a model of capacity `NM` ≥ 26: the wing lumped on the nodes
/// (trapezoidal rule) and the payload point mass at the centre node (body [`PAYLOAD_BODY`]).
/// The five engines are massless in the reference data.
pub fn seed_mass_model_with_capacity<T: Real, const NM: usize>(
    payload_kg: T,
) -> Result<MassModel<T, NM>, MassModelError> {
    let mut m = MassModel::default();
    let [i11, i22, i33] = SECTION_INERTIA_KG_M;
    m.add_beam(
        &node_arc_lengths::<T>(),
        T::cast_f64(MASS_PER_LENGTH_KG_M),
        [T::cast_f64(i11), T::cast_f64(i22), T::cast_f64(i33)],
    )?;
    m.push(PointMass {
        node: CENTRE_NODE,
        offset_b_m: Vector3::zeros(),
        mass_kg: payload_kg,
        inertia_b_kg_m2: Matrix3::zeros(),
    })?;
    Ok(m)
}

/// Nodes carrying the five engines, left tip engine first.
pub const ENGINE_NODES: [usize; 5] = [4, 8, 12, 16, 20];
/// Aerodynamic strips of the onboard model: one per element.
pub const STRIP_COUNT: usize = NODE_COUNT - 1;

/// The smallest controller that flies the seed vehicle: capacities equal to its counts
/// (configure it with [`seed_config_with_capacity`]). The flight build uses
/// [`FlightController`]; both compute the same bits for the seed vehicle.
pub type SeedController<T> =
    crate::controller::Controller<T, STATION_COUNT, NODE_COUNT, MASS_COUNT, STRIP_COUNT>;

/// The flight build's entry point: one step of the f32 flight controller. Non-generic, so a
/// library build for the flight computer contains the whole monomorphised step (this is what
/// the `.text` size figure in the README measures).
pub fn step_seed_f32(
    controller: &mut FlightController<f32>,
    frame: &hal::SensorFrame,
) -> crate::controller::StepOutput {
    controller.step(frame)
}

/// The seed vehicle's configuration for the [`FlightController`]
/// ([`seed_config_with_capacity`]).
pub fn seed_config<T: Real>(payload_kg: T) -> Result<FlightConfig<T>, ConfigError> {
    seed_config_with_capacity(payload_kg)
}

/// The seed vehicle's controller configuration in a controller of capacities `NS` ≥ 24, `NN` ≥
/// 25, `NM` ≥ 26 (smaller ones are refused: `ConfigError::Geometry` / `ConfigError::Mass`):
/// geometry and sensor layout, mass model with the given payload estimate, reference §1.3
/// section aerodynamics, sea-level air, and the seed gains and limits of every stage.
pub fn seed_config_with_capacity<T: Real, const NS: usize, const NN: usize, const NM: usize>(
    payload_kg: T,
) -> Result<ControllerConfig<T, NS, NN, NM>, ConfigError> {
    let [i11, i22, i33] = SECTION_INERTIA_KG_M;
    Ok(ControllerConfig {
        geometry: seed_geometry_with_capacity().map_err(ConfigError::Geometry)?,
        mass: seed_mass_model_with_capacity(payload_kg).map_err(ConfigError::Mass)?,
        payload_body: PAYLOAD_BODY,
        rotary_inertia: RotaryInertia::Include,
        engine_nodes: ENGINE_NODES,
        section: SectionProperties {
            mass_per_length_kg_m: T::cast_f64(MASS_PER_LENGTH_KG_M),
            inertia_per_length_b_kg_m: Vector3::new(
                T::cast_f64(i11),
                T::cast_f64(i22),
                T::cast_f64(i33),
            ),
            chord_m: T::cast_f64(CHORD_M),
            reference_axis_chord_fraction: T::cast_f64(0.25),
            aero: AeroCoefficients::seed(),
        },
        air_density_kg_m3: T::cast_f64(AIR_DENSITY_KG_M3),
        gravity_m_s2: T::cast_f64(GRAVITY_M_S2),
        ndi: NdiConfig::seed(),
        rate_filter_time_constant_s: T::cast_f64(0.2),
        mass_estimator: crate::mass::MassEstimatorConfig::seed(),
        supervisor: SupervisorConfig::seed(),
        guidance: GuidanceConfig::seed(),
        gnss_origin_i_m: [0.0; 3],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_puts_kinks_engines_and_centre_on_nodes() {
        let s = node_arc_lengths::<f64>();
        assert!((ELEMENT_LENGTH_M - 3.048).abs() < 1e-12);
        for target in [-KINK_ABS_ARC_LENGTH_M, 0.0, KINK_ABS_ARC_LENGTH_M]
            .iter()
            .chain(ENGINE_ARC_LENGTH_M.iter())
        {
            assert!(
                s.iter().any(|x| (x - target).abs() < 1e-9),
                "no node at {target}"
            );
        }
        assert!(s[CENTRE_NODE].abs() < 1e-12);
        assert!(
            (s[0] + HALF_SPAN_M).abs() < 1e-12 && (s[NODE_COUNT - 1] - HALF_SPAN_M).abs() < 1e-12
        );
    }

    #[test]
    fn mass_model_totals_wing_plus_payload() {
        let m = seed_mass_model::<f64>(PAYLOAD_HEAVY_KG).unwrap();
        // Wing 8.929 kg/m × 73.152 m = 653.17 kg (reference: 653.2 kg).
        let wing = MASS_PER_LENGTH_KG_M * 2.0 * HALF_SPAN_M;
        assert!((wing - 653.2).abs() < 0.05);
        assert!((m.total_mass_kg() - (wing + PAYLOAD_HEAVY_KG)).abs() < 1e-9);
        assert_eq!(m.active()[PAYLOAD_BODY].node, CENTRE_NODE);
    }

    #[test]
    fn engine_nodes_sit_at_the_engine_stations() {
        let s = node_arc_lengths::<f64>();
        for (k, n) in ENGINE_NODES.iter().enumerate() {
            assert!((s[*n] - ENGINE_ARC_LENGTH_M[k]).abs() < 1e-9);
        }
    }

    #[test]
    fn the_f32_flight_controller_leaves_room_in_64_kib_of_ram() {
        // Static storage on the flight part (docs/porting.md); 39 408 B on a 64-bit host.
        let bytes = core::mem::size_of::<FlightController<f32>>();
        assert!(bytes <= 40 * 1024, "{bytes} B");
    }

    #[test]
    fn geometry_is_accepted_in_both_precisions() {
        assert!(seed_geometry::<f64>().is_ok());
        assert!(seed_geometry::<f32>().is_ok());
    }
}
