//! The firmware's logic, shared by its two applications and tested on the
//! host:
//!
//! * [`running`]: the controller a board runs (point robot or MICO arm);
//! * [`session`]: the control loop's side of the link, one frame in and one
//!   answer out (the `control-loop` application paces it with SysTick);
//! * [`replay`]: golden-trace replay, a frame at a time (the `replay`
//!   application streams traces from host files);
//! * `board` (Cortex-M only): the UART, the clock and the handlers.

#![no_std]
#![deny(unsafe_code)]

#[cfg(target_os = "none")]
pub mod board;
pub mod replay;
pub mod running;
pub mod session;
