//! Flight-software firmware for the Arm MPS2 boards that QEMU emulates: `mps2-an386`
//! (Cortex-M4F, single-precision FPU) and `mps2-an500` (Cortex-M7). The f32 seed controller
//! runs behind the shared executive ([`fcs_core::executive`]) on UART0, with the `hal` wire
//! codec (postcard + CRC-32 + COBS); SysTick on the core clock times the controller, and the
//! stack is painted at reset to measure its peak.
//!
//! The loop serves the link and, when nothing is waiting, sleeps in `wfi` until the UART
//! receives a byte (interrupts masked: the line only wakes the core). Only the controller's
//! own step and init are timed, so the sleeping does not enter any count.
#![no_std]
#![no_main]

mod clock;
mod stack;
mod uart;
mod vectors;

use cortex_m_rt::entry;
use fcs_core::executive::{Executive, Serviced};
use fcs_core::vehicle::FlightController;
use hal::codec::FlightComputerKinds;
use hal::serial::SerialLink;
use static_cell::ConstStaticCell;

/// The board's link: UART0, timed by SysTick, decoding what a flight computer receives.
type Link = SerialLink<uart::CmsdkUart, clock::SysTickClock, FlightComputerKinds>;

/// The controller (about 39 KB): built at compile time as all zeros, so it sits in `.bss`
/// and the executive configures it in place; no copy of it is ever made on the stack.
static CONTROLLER: ConstStaticCell<FlightController<f32>> =
    ConstStaticCell::new(FlightController::unconfigured());

#[entry]
fn main() -> ! {
    // First, before anything else uses the stack below main's frame.
    let probe = stack::PaintedStack::paint();
    let Some(core) = cortex_m::Peripherals::take() else {
        halt()
    };
    let counter = clock::SysTickCounter::start(core.SYST);
    let Some(uart) = uart::CmsdkUart::take_uart0() else {
        halt()
    };
    // Interrupts stay masked: the UART's receive line only wakes the core from `wfi`.
    cortex_m::interrupt::disable();
    // SAFETY: unmasking in the NVIC cannot break a critical section here, because PRIMASK
    // (set just above, never cleared) keeps every handler from running.
    unsafe { cortex_m::peripheral::NVIC::unmask(uart::Uart0Rx) };
    // Decodes only what a flight computer receives: no ground-side decoders in the image. The
    // link (its receive buffer and one-deep message slots, about 8 KB) lives in static
    // storage: on main's stack it would sit under the controller's initialisation.
    let Some(link) = cortex_m::singleton!(
        LINK: Link = SerialLink::accepting(uart, clock::SysTickClock::new())
    ) else {
        halt()
    };
    let Some(controller) = CONTROLLER.try_take() else {
        halt()
    };
    let mut executive = Executive::new(controller, counter, probe);
    loop {
        // A link error is a UART error, which this UART cannot report; keep serving.
        if let Ok(Serviced::Idle) = executive.service(link) {
            link.stream_mut().wait_for_byte();
        }
    }
}

/// Stop here for good (start-up found its peripherals taken: cannot happen after reset).
fn halt() -> ! {
    loop {
        cortex_m::asm::nop();
    }
}

#[cfg(feature = "panic-never")]
#[panic_handler]
fn panic(_info: &core::panic::PanicInfo) -> ! {
    unsafe extern "C" {
        /// Defined nowhere, on purpose: if the optimiser keeps any call to the panic handler,
        /// the link fails with this name, so the shipped image has no reachable panic.
        fn flexwing_firmware_has_a_reachable_panic() -> !;
    }
    // SAFETY: never executed — an image that could reach this line does not link.
    unsafe { flexwing_firmware_has_a_reachable_panic() }
}

#[cfg(not(feature = "panic-never"))]
#[panic_handler]
fn panic(_info: &core::panic::PanicInfo) -> ! {
    // The ground side sees the silence (deadlock guard) and stops the run as a lost flight
    // software; the panic-never build proves this unreachable.
    halt()
}
