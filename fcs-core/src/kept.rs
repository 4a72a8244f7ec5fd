//! [`Kept`]: a value kept from an earlier step, or none.
//!
//! `Option<T>` marks its `None` with a niche (an invalid value of some field of `T`, such as
//! 2 in a `bool`), so a controller whose options start empty is not all zero bytes and a
//! flight computer would have to keep its 39 KB in `.data`, copied from flash at reset.
//! `Kept` marks emptiness with a flag of its own and holds a zero placeholder, so storage
//! built at compile time ([`crate::controller::Controller::unconfigured`]) stays in `.bss`.

/// A value or none, with an all-zero empty state (given an all-zero placeholder).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kept<T> {
    held: bool,
    value: T,
}

impl<T: Copy> Kept<T> {
    /// Nothing kept; `placeholder` fills the storage and is never returned.
    pub const fn empty(placeholder: T) -> Self {
        Self {
            held: false,
            value: placeholder,
        }
    }

    /// The kept value, if any.
    pub fn get(&self) -> Option<&T> {
        self.held.then_some(&self.value)
    }

    /// A copy of the kept value, if any.
    pub fn copied(&self) -> Option<T> {
        self.held.then_some(self.value)
    }

    /// Keep `value`.
    pub fn set(&mut self, value: T) {
        self.value = value;
        self.held = true;
    }

    /// Keep nothing (the storage keeps its last value, which is never returned).
    pub fn clear(&mut self) {
        self.held = false;
    }
}
