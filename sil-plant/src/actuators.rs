//! Actuator models: flap servos and engines (limits, rate limits, first-order lag, zero-order hold). See `docs/theory/sensors.md`.
