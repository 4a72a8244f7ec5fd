//! Sensor models: strain array, root IMU, GNSS, air data from a plant snapshot. See `docs/theory/sensors.md`.
