//! # fpu-math — the flight processor's hardware square root
//!
//! `core` has no stable `f32::sqrt` without `std`, and `libm` has no 32-bit ARM path, so on a
//! Cortex-M4F it runs an integer software routine. This crate gives fcs-core (which forbids
//! `unsafe`) one function that issues the FPU's `vsqrt.f32` on hard-float ARM targets and calls
//! `libm::sqrtf` elsewhere. Both are IEEE 754 square roots, correctly rounded (round to
//! nearest, ties to even), so SIL on the host and PIL on the target give identical bits.
#![no_std]
#![deny(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

/// Square root of `x`, correctly rounded; NaN for `x < 0`, `-0.0` for `-0.0`.
#[inline]
#[must_use]
pub fn sqrt_f32(x: f32) -> f32 {
    imp::sqrt_f32(x)
}

// `target_abi = "eabihf"` (hard-float calling convention) implies a VFP unit, and every VFP
// version has VSQRT.F32; the ARM `target_feature` names (vfp2, …) are not visible to `cfg` on
// stable Rust, so the ABI is the dependable marker.
#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
mod imp {
    #[inline]
    pub fn sqrt_f32(x: f32) -> f32 {
        let bits: u32;
        // The operand travels in core registers and s0 is borrowed inside the block, because
        // rustc 1.95 accepts FPU register operands (`sreg`) only when its `vfp2` feature is on,
        // which single-precision FPUs such as the Cortex-M4F's (FPv4-SP) do not report.
        // SAFETY: the block touches no memory and no stack. s0 is saved in a core register
        // the compiler allocated as an output (`out`, so never shared with the input) and
        // restored before the block ends, so every register the compiler sees keeps its
        // value. VSQRT.F32 may set the FPSCR cumulative exception bits (inexact, invalid), as
        // compiler-generated float operations do, hence no `preserves_flags`. The FPU is
        // present and enabled on every hard-float target (the ABI passes floats in its
        // registers), so none of the instructions can fault.
        unsafe {
            core::arch::asm!(
                "vmov {save}, s0",
                "vmov s0, {x}",
                "vsqrt.f32 s0, s0",
                "vmov {y}, s0",
                "vmov s0, {save}",
                x = in(reg) x.to_bits(),
                y = lateout(reg) bits,
                save = out(reg) _,
                options(pure, nomem, nostack),
            );
        }
        f32::from_bits(bits)
    }
}

#[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
mod imp {
    #[inline]
    pub fn sqrt_f32(x: f32) -> f32 {
        libm::sqrtf(x)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::sqrt_f32;

    /// Correct rounding checked against the exact f64 square root: sqrt of an f32 in f64 is
    /// exact to 53 bits, and rounding that to f32 is the correctly rounded result (double
    /// rounding is harmless here since 53 ≥ 2·24 + 2).
    #[test]
    fn correctly_rounded_over_a_bit_pattern_sweep() {
        let mut bits = 0u32;
        while bits < 0x7f80_0000 {
            let x = f32::from_bits(bits);
            let want = f64::from(x).sqrt() as f32;
            assert_eq!(sqrt_f32(x).to_bits(), want.to_bits(), "x = {x:e}");
            bits += 997;
        }
    }

    #[test]
    fn special_values() {
        assert!(sqrt_f32(-1.0).is_nan());
        assert!(sqrt_f32(f32::NAN).is_nan());
        assert_eq!(sqrt_f32(f32::INFINITY), f32::INFINITY);
        assert_eq!(sqrt_f32(-0.0).to_bits(), (-0.0f32).to_bits());
        assert_eq!(sqrt_f32(0.0).to_bits(), 0);
        assert_eq!(sqrt_f32(4.0), 2.0);
    }
}
