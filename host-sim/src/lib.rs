//! The host harness of intent-core: the point-robot study of the paper
//! (simulated user, trial randomisation, metrics, statistics, figures and
//! reports). Every piece of the algorithm is the core's; this crate owns the
//! world around it.

pub mod arm_study;
pub mod config;
pub mod golden;
pub mod output;
pub mod plot;
pub mod report;
pub mod stats;
pub mod study;
pub mod world;
