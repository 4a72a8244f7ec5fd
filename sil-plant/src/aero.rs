//! Unsteady strip aerodynamics (Peters finite-state inflow). See `docs/theory/aero.md`.
