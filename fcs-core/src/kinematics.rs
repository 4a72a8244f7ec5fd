//! Rotations, 3-1-2 Euler angles and the Euler-rate relation of paper Eq. 18.
