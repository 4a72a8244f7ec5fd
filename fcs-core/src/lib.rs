//! # fcs-core — flight controller for very flexible flying wings
//!
//! `no_std`, allocation-free, panic-free implementation of §III of Raghavan & Patil, "Flight
//! Control for Flexible, High-Aspect-Ratio Flying Wings" (JGCD 33(1), 2010): deformed-shape and
//! mean-axis reconstruction from strain sensors, Park–Deyst–How L1 guidance, multistep nonlinear
//! dynamic inversion and control allocation. Frames and names follow `docs/NOTATION.md`.
#![no_std]
#![forbid(unsafe_code)]
// Tests compare against nalgebra's own norms and libm freely (clippy.toml: disallowed-methods).
#![cfg_attr(test, allow(clippy::disallowed_methods))]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]

pub mod allocation;
pub mod controller;
pub mod executive;
pub mod filter;
pub mod guidance;
pub mod health;
mod kept;
pub mod kinematics;
pub mod mass;
pub mod mathf;
pub mod mean_axis;
pub mod model;
pub mod ndi;
pub mod params;
pub mod real;
pub mod shape;
pub mod vehicle;

pub use real::{FNorm, Real};
