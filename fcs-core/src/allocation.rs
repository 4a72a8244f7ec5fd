//! Control allocation: common and differential thrust, symmetric and differential flap, saturation.
