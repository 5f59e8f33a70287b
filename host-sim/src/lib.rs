//! The host harness of intent-core: the paper's two simulation studies
//! (point robots and the Kinova MICO arm) on the same core an MCU links,
//! with the simulated user, trial randomisation, metrics, statistics,
//! figures, reports and golden traces. Every piece of the algorithm is the
//! core's; this crate owns the world around it.
//!
//! # Layers
//!
//! The crate is seven top-level modules, each a folder, in layers: a module
//! uses only the ones below it, never one above (`tests/layers.rs` checks
//! this, and that no source file is over 600 lines). From the top:
//!
//! 1. [`commands`]: the command line, one file per subcommand.
//! 2. [`board`]: the firmware's side: golden traces ([`board::golden`]),
//!    hardware-in-the-loop on an emulated board ([`board::hil`]) and the
//!    instruction-count cases ([`board::instructions`]).
//! 3. [`sweep`]: parameter grids over either study, their shards, the
//!    merge of shards and the sweep's report; a study report's sensitivity
//!    table runs as one.
//! 4. [`studies`]: the two studies, [`studies::point`] and
//!    [`studies::arm`], each a configuration and an implementation of
//!    [`engine::Study`].
//! 5. [`render`]: what a run writes: atomic files, CSV, JSON, the Markdown
//!    report and the figures.
//! 6. [`analysis`]: statistics over the records: per-group analysis and
//!    the tests and intervals it uses.
//! 7. [`engine`]: what a study is ([`engine::Study`]), the one parallel
//!    runner ([`engine::run_study`]), the episode loop
//!    ([`engine::episode::run_episode`]) in which a
//!    [`engine::user::SimulatedUser`] drives a controller through a
//!    [`engine::episode::ControlLink`] (the core in this process, or a board
//!    that [`board::hil`] provides), and the catalogue of conditions,
//!    groups and metrics ([`engine::catalog`]) with their names, colours,
//!    markers and dash patterns.

pub mod analysis;
pub mod board;
pub mod commands;
pub mod engine;
pub mod render;
pub mod studies;
pub mod sweep;
