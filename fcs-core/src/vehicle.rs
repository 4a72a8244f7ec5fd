//! The flight build's capacities and the controller type it flies.
//!
//! The controller's sizes are capacities ([`MAX_STATIONS`], [`MAX_NODES`], [`MAX_MASS_BODIES`],
//! [`MAX_STRIPS`]; [`FlightController`]); the vehicle's counts and numbers come at run time
//! from its parameter set ([`flight_config`], `hal::VehicleParams`), which host code builds
//! from the vehicle file. Nothing about a particular vehicle is compiled in.

use crate::Real;
use crate::controller::{ConfigError, ControllerConfig};
use hal::VehicleParams;

/// Strain-station capacity of the flight controller: a station per element of a 48-element
/// wing (a [`hal::SensorFrame`] carries [`hal::MAX_STRAIN_STATIONS`] of them, and the
/// controller refuses a layout wider than that).
pub const MAX_STATIONS: usize = hal::params::MAX_PARAM_STATIONS;
/// Node capacity of the flight controller: 48 elements over the span.
pub const MAX_NODES: usize = hal::params::MAX_PARAM_NODES;
/// Mass-body capacity of the flight controller: one per node plus payload, pods and engines.
pub const MAX_MASS_BODIES: usize = 64;
/// Strip capacity of the flight controller (one strip per element).
pub const MAX_STRIPS: usize = MAX_NODES - 1;

// Every parameter set the hal message can carry fits the controller.
const _: () = assert!(MAX_MASS_BODIES >= MAX_NODES + 1 + hal::params::MAX_PARAM_POINT_MASSES);

/// The flight controller: capacities fixed at compile time, the vehicle's counts from its
/// configuration.
pub type FlightController<T> =
    crate::controller::Controller<T, MAX_STATIONS, MAX_NODES, MAX_MASS_BODIES, MAX_STRIPS>;

/// The configuration of a [`FlightController`].
pub type FlightConfig<T> = ControllerConfig<T, MAX_STATIONS, MAX_NODES, MAX_MASS_BODIES>;

/// The [`FlightConfig`] of the vehicle `params` with the payload estimate `payload_kg`
/// ([`crate::params::config_from_params`]).
pub fn flight_config<T: Real>(
    params: &VehicleParams,
    payload_kg: T,
) -> Result<FlightConfig<T>, ConfigError> {
    crate::params::config_from_params(params, payload_kg)
}

/// The flight build's entry point: one step of the f32 flight controller. Non-generic, so a
/// library build for the flight computer contains the whole monomorphised step (this is what
/// the `.text` size figure in the README measures).
pub fn step_f32(
    controller: &mut FlightController<f32>,
    frame: &hal::SensorFrame,
) -> crate::controller::StepOutput {
    controller.step(frame)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_f32_flight_controller_leaves_room_in_64_kib_of_ram() {
        // Static storage on the flight part (docs/porting.md).
        let bytes = core::mem::size_of::<FlightController<f32>>();
        assert!(bytes <= 40 * 1024, "{bytes} B");
    }
}
