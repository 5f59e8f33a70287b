//! # intent-core: intent disambiguation for assistive shared control
//!
//! A `#![no_std]`, allocation-free implementation of "An Information
//! Theoretic Formalism for Intent Disambiguation": the part of an assistive
//! robot's controller that infers which goal the user is reaching for,
//! blends the autonomy's command with the user's when confident, and chooses
//! the *control mode* in which the user's next motion will reveal the most
//! about their goal.
//!
//! ## Architecture
//!
//! A user drives a robot through an interface that reaches only a few of the
//! robot's `n_k` controllable dimensions at a time: a [`ControlMode`], one of
//! a [`ModeSet`]. Each control tick, the [`Controller`]
//!
//! 1. restricts the user's command `u_h` to the current mode's command set
//!    `U^m` ([`mode`]);
//! 2. measures the task-space difference from the robot to every goal
//!    ([`pose`]), which is all the rest of the core knows of the space;
//! 3. updates the [`GoalDistribution`] with one of four [`Inference`]
//!    schemes ([`inference`]);
//! 4. blends the potential-field [`Autonomy`] toward the most probable goal
//!    with the user's command by the [`AlphaRamp`] ([`blend`]);
//! 5. every few ticks, forward-projects the distribution under each mode's
//!    extreme commands and picks the most disambiguating mode by entropy, KL
//!    divergence, a heuristic, or the greedy baseline, or adaptively: the
//!    information metric while the goal is uncertain, the greedy mode once it
//!    is clear ([`selection`]). Each scheme is a [`selection::Plan`] (its
//!    rollouts and a score function) that one [`selection::SelectionJob`]
//!    runs; on an MCU the work can be spread over several ticks
//!    ([`ControllerConfig::selection_budget`]) without changing the choice.
//!
//! The robot's motion model is a [`Kinematics`] implementation: a
//! [`PointRobot`] in R2, R3, SE(2) or SE(3), or an [`arm::Arm`] such as the
//! Kinova MICO ([`arm::mico`]). Forward projection
//! integrates the same model the world does.
//!
//! ## Where each equation lives
//!
//! "SPEC §n" in this crate's documentation is section n of the
//! repository's specification, `docs/spec.md`.
//!
//! | SPEC | equation | item |
//! |---|---|---|
//! | §2 | `Vert(U^m)` | [`ControlMode::vertex`] |
//! | §3.1-3.4 | confidence, Bayes, DNF | [`Inference::update`] |
//! | §3 rotations | `exp`, `log` on SO(3) | [`rotation`] |
//! | §4 ENT, KL | `D_m` | [`select_mode`], [`GoalDistribution::entropy_bits`], [`GoalDistribution::kl_bits`] |
//! | §4 HEU | `D = w Gamma Omega Lambda + (1-w) Upsilon` | [`selection::heuristic_metric`] |
//! | §4 GRD | maximum potential | [`select_mode`] |
//! | §4 ties | relative tolerance | [`selection::choose`] |
//! | §11 | ADA: information while uncertain, GRD once confident | [`SelectionScheme::Adaptive`] |
//! | §12 | settled dimensions, candidate modes | [`settle::SettleFilter`] |
//! | §5 | potential field, `alpha`, `u_f` | [`Autonomy::command`], [`AlphaRamp::alpha`], [`blend::blend`] |
//! | §7 | DH FK, Jacobian, DLS IK | [`arm::Arm::forward`], [`arm::Arm::jacobian`], [`arm::Arm::joint_rates`] |
//! | §8 | golden-trace frames | [`trace`], on the wire as [`frame`]s |
//! | — | the control-loop link | [`link`] |
//!
//! ## Design rules
//!
//! * **Capacities are fixed at build time**: [`MAX_GOALS`] goals,
//!   [`MAX_DIMS`] dimensions, [`MAX_MODES`] modes. Everything is on the stack;
//!   distributions and poses are `Copy`.
//! * **Illegal states are unrepresentable**: a [`GoalDistribution`] is always
//!   a distribution, a [`ModeSet`] always covers its dimensions, a [`Pose`]'s
//!   variant is its space. Deserialisation goes through the same checks.
//! * **Nothing panics**: bad input gets a small per-operation error enum
//!   ([`ConfigError`], [`TickError`], ...) and a rejected tick changes
//!   nothing. Numerical edge cases have documented safe results.
//! * **Same bits on every target**: one generic code path for `f32` and
//!   `f64` ([`Real`]); every transcendental is `libm`; no fused multiply-add;
//!   sums run in a fixed order.
//!
//! ## Example
//!
//! ```
//! use intent_core::*;
//! use nalgebra::Vector2;
//!
//! // Two goals ahead of the robot, one up and one down: only y separates them.
//! let goals = GoalSet::new(&[
//!     Pose::R2(Vector2::new(0.5, 0.3)),
//!     Pose::R2(Vector2::new(0.5, -0.3)),
//! ]).unwrap();
//! let config = ControllerConfig::paper(Inference::paper_bayes(), SelectionScheme::Kl);
//! let mut robot = Pose::R2(Vector2::new(0.0, 0.0));
//! let mut c = Controller::new(PointRobot { space: Space::R2 }, config, goals,
//!                             ModeSet::singles(2).unwrap(), 0, &robot).unwrap();
//!
//! // A simulated user who wants goal 0 pushes toward it in whatever mode
//! // the controller selects.
//! for _ in 0..30 {
//!     let mode = c.modes().get(c.mode()).unwrap();
//!     let mut u = Command::zeros();
//!     for k in mode.dims() {
//!         let d = robot.delta_to(&c.goals().poses()[0]).unwrap()[k];
//!         u[k] = if d >= 0.0 { 0.2 } else { -0.2 };
//!     }
//!     let out = c.tick(&u, &robot).unwrap();
//!     robot = robot.step(&out.command, 0.1);
//! }
//! assert_eq!(c.distribution().argmax().0, 0);
//! assert!(c.distribution().argmax().1 > 0.9);
//! ```
//!
//! ## What it does not do
//!
//! * No dynamics: kinematics only, as in the paper.
//! * No learning of the user model; likelihoods are hand-designed.
//! * No rotational-agreement term in the DNF's `xi` (the autonomy's rotation
//!   toward a goal): directedness and proximity only.
//! * Arms are kinematic only (DH chains, no dynamics, no collision model).
//! * No heap, no threads, no I/O: a firmware owns the loop and the wire
//!   ([`link`] defines the messages, not the transport).

#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

#[cfg(test)]
extern crate std;

pub mod arm;
pub mod blend;
pub mod controller;
pub mod distribution;
pub mod frame;
pub mod inference;
#[cfg(feature = "lanes")]
pub mod lanes;
pub mod link;
pub mod mode;
pub mod pose;
pub mod real;
pub mod rotation;
pub mod sampling;
pub mod selection;
pub mod settle;
pub mod trace;

pub use blend::{AlphaRamp, Autonomy, BlendError};
pub use controller::{
    ConfigError, Controller, ControllerConfig, SchemeError, TickError, TickOutput,
};
pub use distribution::{DistributionError, GoalDistribution};
pub use inference::{BayesParams, DnfParams, Inference, InferenceError, Likelihood};
pub use mode::{ControlMode, ModeError, ModeSet};
pub use pose::{GoalSet, HeldCommand, Kinematics, PointRobot, Pose, PoseError, Space};
pub use real::Real;
pub use sampling::ProjectionCommands;
pub use selection::{
    InformationMetric, ModeChoice, SelectionError, SelectionParams, SelectionScheme, select_mode,
    select_mode_seeded,
};

/// The most goals the core holds (the studies use up to 6).
pub const MAX_GOALS: usize = 8;
/// The most controllable dimensions (SE(3) and a 6-D arm task space).
pub const MAX_DIMS: usize = 6;
/// The most control modes in a mode set.
pub const MAX_MODES: usize = 16;

/// A velocity command or task-space difference: one component per
/// controllable dimension, zero beyond `n_k`.
pub type Command<R> = nalgebra::SVector<R, MAX_DIMS>;
