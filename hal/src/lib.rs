//! # hal — message contract, hardware abstraction and wire codec
#![no_std]
#![forbid(unsafe_code)]
