//! SysTick on the core clock: the executive's tick counter and the serial link's monotonic
//! clock. MPS2 clocks the core at 25 MHz; QEMU derives SysTick from its virtual clock, which
//! under `-icount shift=0` advances 1 ns per instruction, so one tick is 40 instructions there.

use core::cell::Cell;
use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use fcs_core::executive::TickCounter;
use hal::traits::MonotonicClock;

/// Core clock of the MPS2 FPGA images (Hz).
pub const CORE_CLOCK_HZ: u32 = 25_000_000;
/// SysTick is a 24-bit down-counter.
const SYSTICK_MASK: u32 = 0x00FF_FFFF;

/// SysTick free-running over its full 24-bit range on the core clock.
pub struct SysTickCounter;

impl SysTickCounter {
    /// Configure and start SysTick (no interrupt).
    pub fn start(mut syst: SYST) -> Self {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(SYSTICK_MASK);
        syst.clear_current();
        syst.disable_interrupt();
        syst.enable_counter();
        Self
    }
}

impl TickCounter for SysTickCounter {
    type Mark = u32;

    fn mark(&self) -> u32 {
        SYST::get_current()
    }

    /// Down-counter: elapsed = earlier − later, modulo 2²⁴ (intervals under 0.67 s).
    fn ticks_since(&self, since: u32) -> u32 {
        since.wrapping_sub(SYST::get_current()) & SYSTICK_MASK
    }

    fn hz(&self) -> u32 {
        CORE_CLOCK_HZ
    }
}

/// A 64-bit nanosecond clock extended from SysTick; correct as long as it is read at least
/// once per SysTick wrap (0.67 s of core time), which the polling main loop does.
pub struct SysTickClock {
    last: Cell<u32>,
    ticks: Cell<u64>,
}

impl SysTickClock {
    /// Start counting from the current SysTick value.
    pub fn new() -> Self {
        Self {
            last: Cell::new(SYST::get_current()),
            ticks: Cell::new(0),
        }
    }
}

impl MonotonicClock for SysTickClock {
    fn now_ns(&self) -> u64 {
        let now = SYST::get_current();
        let elapsed = self.last.get().wrapping_sub(now) & SYSTICK_MASK;
        self.last.set(now);
        let ticks = self.ticks.get().wrapping_add(u64::from(elapsed));
        self.ticks.set(ticks);
        ticks.saturating_mul(1_000_000_000 / u64::from(CORE_CLOCK_HZ))
    }
}
