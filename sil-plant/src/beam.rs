//! Geometrically exact nonlinear beam. See `docs/theory/beam.md`.
