//! The aeroelastic flying wing in free flight: the vehicle compiled into a beam plus
//! strip aerodynamics, engines and payload ([`model`]); the aerodynamic, thrust and flap loads on
//! the deformed beam with Peters inflow ([`loads`]); the time-marching plant ([`aircraft`]); trim
//! ([`trim`]) and the paper's "deformed" frozen-shape rigid configuration ([`deformed`]).

pub mod aircraft;
pub mod deformed;
pub mod loads;
pub mod model;
pub mod trim;
