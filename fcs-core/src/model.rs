//! Onboard reduced-order model: the statically deformed wing as a rigid body (paper Eqs. 14, 15, 19, 20).
