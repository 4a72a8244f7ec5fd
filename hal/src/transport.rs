//! iceoryx2 host transport (feature `host`). See `docs/transport.md`.
