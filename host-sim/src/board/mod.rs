//! The firmware's side of the harness: the golden traces a board must
//! reproduce ([`golden`]), hardware-in-the-loop runs with the controller on
//! an emulated board ([`hil`], its QEMU processes reaped by [`reaper`]),
//! and the instruction counts of the control loop ([`instructions`]).

pub mod golden;
pub mod hil;
pub mod instructions;
pub mod reaper;
