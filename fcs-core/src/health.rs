//! Input-channel health monitoring and the hold-last / safe-mode logic.
