//! The two studies of the paper, each an [`crate::engine::Study`]: point
//! robots in R², SE(2) and SE(3) ([`point`]) and the Kinova MICO arm on
//! three tasks ([`arm`]).

pub mod arm;
pub mod point;
