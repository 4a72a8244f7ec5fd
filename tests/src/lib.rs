//! Workspace-level end-to-end tests of the flight-control stack (see `tests/tests/`).
