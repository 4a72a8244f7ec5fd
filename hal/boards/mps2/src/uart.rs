//! The MPS2 boards' UART0: an Arm CMSDK APB UART at 0x4000_4000. Bytes are polled; the
//! receive interrupt is used only to wake the core from `wfi` (never taken: PRIMASK stays set).

use core::convert::Infallible;
use core::sync::atomic::{AtomicBool, Ordering};
use hal::serial::ByteStream;

const UART0_BASE: usize = 0x4000_4000;
const DATA: usize = 0x00;
const STATE: usize = 0x04;
const CTRL: usize = 0x08;
const INTCLEAR: usize = 0x0C;
const BAUDDIV: usize = 0x10;
const CTRL_RX_INT_EN: u32 = 1 << 3;
const INT_RX: u32 = 1 << 1;
const STATE_TX_FULL: u32 = 1 << 0;
const STATE_RX_FULL: u32 = 1 << 1;
const CTRL_TX_EN: u32 = 1 << 0;
const CTRL_RX_EN: u32 = 1 << 1;
/// The smallest divider the CMSDK UART accepts; the emulator does not pace by baud rate.
const MIN_BAUD_DIVIDER: u32 = 16;

static UART0_TAKEN: AtomicBool = AtomicBool::new(false);

/// Exclusive handle on UART0.
pub struct CmsdkUart {
    base: usize,
}

impl CmsdkUart {
    /// Take UART0 (once), enable receiver and transmitter.
    pub fn take_uart0() -> Option<Self> {
        if UART0_TAKEN.swap(true, Ordering::AcqRel) {
            return None;
        }
        let uart = Self { base: UART0_BASE };
        uart.write(BAUDDIV, MIN_BAUD_DIVIDER);
        uart.write(CTRL, CTRL_TX_EN | CTRL_RX_EN | CTRL_RX_INT_EN);
        // Bytes sent before the receiver was enabled wait in the emulator's character device,
        // which looks for room again only when the data register is read: read it once (it is
        // empty), or they could wait until some unrelated event.
        let _ = uart.read(DATA);
        Some(uart)
    }

    /// Sleep until a byte is waiting. Interrupts are masked (PRIMASK), so the receive interrupt
    /// only ends the `wfi`; it is cleared here, in the UART and in the NVIC, before looking at
    /// the receive flag, so a byte arriving after the look leaves it pending and `wfi` returns.
    /// On an emulator this hands the host the time the core would spend spinning on the status
    /// register, which is what delivers the bytes.
    pub fn wait_for_byte(&self) {
        self.write(INTCLEAR, INT_RX);
        cortex_m::peripheral::NVIC::unpend(Uart0Rx);
        if self.read(STATE) & STATE_RX_FULL == 0 {
            cortex_m::asm::wfi();
        }
    }

    fn read(&self, offset: usize) -> u32 {
        // SAFETY: `base + offset` is one of the CMSDK UART's 32-bit registers on every MPS2
        // image (aligned, always mapped); the handle is unique (UART0_TAKEN), and a volatile
        // read of a status or data register has no effect beyond the device's own (popping
        // the receive buffer, which is the point).
        unsafe { core::ptr::read_volatile((self.base + offset) as *const u32) }
    }

    fn write(&self, offset: usize, value: u32) {
        // SAFETY: as in `read`: a mapped, aligned device register of the unique handle.
        unsafe { core::ptr::write_volatile((self.base + offset) as *mut u32, value) }
    }
}

impl ByteStream for CmsdkUart {
    type Error = Infallible;

    fn read_byte(&mut self) -> Result<Option<u8>, Infallible> {
        if self.read(STATE) & STATE_RX_FULL == 0 {
            return Ok(None);
        }
        Ok(Some((self.read(DATA) & 0xFF) as u8))
    }

    fn write_bytes(&mut self, bytes: &[u8]) -> Result<(), Infallible> {
        for &b in bytes {
            while self.read(STATE) & STATE_TX_FULL != 0 {}
            self.write(DATA, u32::from(b));
        }
        Ok(())
    }
}

/// UART0's receive interrupt line on the MPS2 AN385/AN386/AN500 images.
#[derive(Clone, Copy)]
pub struct Uart0Rx;

// SAFETY: 0 is UART0 RX's line on these images (the TX line is 1), a valid NVIC number.
unsafe impl cortex_m::interrupt::InterruptNumber for Uart0Rx {
    fn number(self) -> u16 {
        0
    }
}
