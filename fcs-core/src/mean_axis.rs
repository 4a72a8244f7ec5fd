//! Mean-axis quantities from the reconstructed shape and the onboard mass model (paper Eqs. 6, 9, 12, 13).
