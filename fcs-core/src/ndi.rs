//! Multistep nonlinear dynamic inversion (paper Fig. 4, Eqs. 18-24).
