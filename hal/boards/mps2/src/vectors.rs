//! The device part of the vector table: the MPS2 AN385/AN386/AN500 images have 32 external
//! interrupt lines (QEMU models `num-irq` 32). Without a device crate cortex-m-rt would reserve
//! the architectural maximum of 240 entries, 832 bytes of flash more. No handler ever runs
//! (PRIMASK stays set, `main`), so every line points at cortex-m-rt's default handler.

unsafe extern "C" {
    /// cortex-m-rt's handler for exceptions and interrupts without one of their own.
    fn DefaultHandler();
}

/// Interrupt lines of the board's NVIC.
const LINES: usize = 32;

// SAFETY: cortex-m-rt's linker script places `.vector_table.interrupts` right after the 16
// exception vectors and requires exactly this unmangled name; the array holds function
// pointers only, as the Cortex-M vector table does.
#[unsafe(link_section = ".vector_table.interrupts")]
#[unsafe(no_mangle)]
static __INTERRUPTS: [unsafe extern "C" fn(); LINES] = [DefaultHandler; LINES];
