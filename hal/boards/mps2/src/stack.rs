//! Stack peak by painting: at reset every word of a window below the initial stack pointer is
//! filled with a pattern; the deepest word no longer holding it marks the peak so far.

use fcs_core::executive::StackProbe;

/// Bytes painted below the initial stack pointer. Larger than any stack the firmware should
/// use (the budget is 32 KiB), so an overrun of the budget is measured, not missed; a peak
/// equal to the window means "at least this much".
const WINDOW_BYTES: usize = 128 * 1024;
const PAINT: u32 = 0x5AFE_C0DE;
/// Words left unpainted just below the painting code's own stack pointer.
const MARGIN_WORDS: usize = 16;

unsafe extern "C" {
    /// Initial main stack pointer, from cortex-m-rt's linker script (top of RAM).
    static _stack_start: u32;
}

/// The painted window and the deepest use seen.
pub struct PaintedStack {
    top: usize,
    bottom: usize,
    /// Lowest address found overwritten so far (later scans only look below it).
    lowest: usize,
}

impl PaintedStack {
    /// Paint the window up to just below the current stack pointer. Call first thing in main.
    pub fn paint() -> Self {
        let top = (&raw const _stack_start) as usize;
        let bottom = top - WINDOW_BYTES;
        let sp = cortex_m::register::msp::read() as usize;
        let end = sp.saturating_sub(MARGIN_WORDS * 4).max(bottom);
        let mut p = bottom;
        while p < end {
            // SAFETY: [bottom, end) lies in RAM below the live stack (end < sp), above the
            // statics (the linker leaves the 4-MiB RAM region's top for the stack, and the
            // image's .data/.bss are far below top − WINDOW_BYTES, checked by the ram budget),
            // is word aligned, and nothing else uses it yet: no interrupt is enabled.
            unsafe { core::ptr::write_volatile(p as *mut u32, PAINT) };
            p += 4;
        }
        Self {
            top,
            bottom,
            lowest: end,
        }
    }
}

impl StackProbe for PaintedStack {
    fn peak_bytes(&mut self) -> u32 {
        // Only words below the deepest use seen so far can change the answer.
        let mut p = self.bottom;
        while p < self.lowest {
            // SAFETY: an aligned word of the painted window (see `paint`); reading it while
            // the stack is shallower than this address has no effect.
            let word = unsafe { core::ptr::read_volatile(p as *const u32) };
            if word != PAINT {
                self.lowest = p;
                break;
            }
            p += 4;
        }
        u32::try_from(self.top - self.lowest).unwrap_or(u32::MAX)
    }

    fn size_bytes(&self) -> u32 {
        u32::try_from(WINDOW_BYTES).unwrap_or(u32::MAX)
    }
}
