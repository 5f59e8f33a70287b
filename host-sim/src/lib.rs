//! The host harness of intent-core: the paper's two simulation studies
//! (point robots and the Kinova MICO arm) on the same core an MCU links,
//! with the simulated user, trial randomisation, metrics, statistics,
//! figures, reports and golden traces. Every piece of the algorithm is the
//! core's; this crate owns the world around it.
//!
//! One engine serves everything: a study ([`engine::Study`]: [`point`],
//! [`arm`]) says how a trial is drawn and run; [`episode::run_episode`] is
//! the one loop in which a [`user::SimulatedUser`] drives a controller;
//! [`engine::run_study`] runs trials in parallel with per-trial seeds;
//! [`analysis`] and [`report`] turn the records into statistics, files and
//! figures ([`plot`]); [`golden`] records the same loop for the firmware,
//! and [`hil`] runs it with the controller on an emulated board.
//! Names, colours, markers and dash patterns come from [`catalog`].

pub mod analysis;
pub mod arm;
pub mod catalog;
pub mod commands;
pub mod config;
pub mod engine;
pub mod episode;
pub mod golden;
pub mod hil;
pub mod instructions;
pub mod lock;
pub mod manifest;
pub mod output;
pub mod plot;
pub mod point;
pub mod provenance;
pub mod reaper;
pub mod report;
pub mod shard;
pub mod stats;
pub mod sweep;
pub mod sweep_report;
pub mod table;
pub mod ticks;
pub mod user;
