//! The native half of the `intent_disambiguation` Python package
//! (`intent_disambiguation._core`): the core's controller for the point
//! robots and the MICO arm, the MICO's kinematics, host-sim's studies and
//! one study trial stepped from outside (the Gymnasium environment's
//! engine). Nothing of the algorithm, the user model, the trial drawing or
//! the results file is written here: each call goes to intent-core or
//! host-sim. Every error of theirs becomes a `ValueError` with their
//! message; nothing panics across the boundary.

use host_sim::analysis::analyse;
use host_sim::engine::catalog::{Condition, Group, Task};
use host_sim::engine::config::Precision;
use host_sim::engine::episode::{InProcess, Stepper, narrow};
use host_sim::engine::outcome::Outcome;
use host_sim::engine::user::SimulatedUser;
use host_sim::engine::{Study, run_study};
use host_sim::render::report::summary_json;
use host_sim::studies::arm::ArmStudy;
use host_sim::studies::arm::config::ArmConfig;
use host_sim::studies::point::PointStudy;
use host_sim::studies::point::config::{Preset, SpaceName, StudyConfig};
use intent_core::arm::{Joints, mico};
use intent_core::frame::decode_frame;
use intent_core::trace::{Running, TraceFrame, TraceHeader, TraceRobot, TraceState};
use intent_core::{
    Command, ControlMode, ControllerConfig, GoalSet, Inference, Kinematics, MAX_DIMS, ModeSet,
    PointRobot, Pose, Real, SelectionScheme, Space, TickOutput,
};
use nalgebra::{Matrix3, Vector2, Vector3};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::fmt::Display;

/// A `ValueError` carrying `e`'s message.
fn value_error(e: impl Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A `ValueError` carrying an `anyhow` error's whole chain.
fn chain_error(e: anyhow::Error) -> PyErr {
    PyValueError::new_err(format!("{e:#}"))
}

/// A configuration dict (the TOML files' keys) as TOML text.
fn config_text(py: Python<'_>, config: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
    let Some(obj) = config else {
        return Ok(String::new());
    };
    if obj.is_none() {
        return Ok(String::new());
    }
    let json: String = py
        .import("json")?
        .call_method1("dumps", (obj,))
        .map_err(|e| PyValueError::new_err(format!("config: not a plain dict: {e}")))?
        .extract()?;
    let table: toml::Table =
        serde_json::from_str(&json).map_err(|e| value_error(format!("config: {e}")))?;
    toml::to_string(&table).map_err(|e| value_error(format!("config: {e}")))
}

/// The point-robot study's configuration: the paper preset with `config`'s
/// keys over it, exactly as `host-sim study --config FILE` reads a file.
fn study_config(py: Python<'_>, config: Option<&Bound<'_, PyAny>>) -> PyResult<StudyConfig> {
    let text = config_text(py, config)?;
    StudyConfig::from_toml_over(Preset::Paper, &text).map_err(chain_error)
}

/// The arm study's configuration: the defaults with `config`'s keys over
/// them, as `host-sim arm --config FILE` reads a file.
fn arm_config(py: Python<'_>, config: Option<&Bound<'_, PyAny>>) -> PyResult<ArmConfig> {
    let text = config_text(py, config)?;
    ArmConfig::from_toml_over_default(&text).map_err(chain_error)
}

fn parse_space(name: &str) -> PyResult<Space> {
    Space::ALL
        .into_iter()
        .find(|s| s.name().eq_ignore_ascii_case(name))
        .ok_or_else(|| {
            value_error(format!(
                "unknown space {name:?} (expected r2, r3, se2 or se3)"
            ))
        })
}

fn parse_scheme(name: &str) -> PyResult<SelectionScheme> {
    SelectionScheme::ALL
        .into_iter()
        .find(|s| s.abbreviation().eq_ignore_ascii_case(name))
        .ok_or_else(|| {
            value_error(format!(
                "unknown scheme {name:?} (expected GRD, ENT, ENT-MAX, KL, HEU or ADA)"
            ))
        })
}

/// A study condition: a scheme's name, or USER for the user alone.
fn parse_condition(name: &str) -> PyResult<Condition> {
    if name.eq_ignore_ascii_case(Condition::Unassisted.name()) {
        return Ok(Condition::Unassisted);
    }
    parse_scheme(name).map(Condition::Scheme)
}

/// One of the configuration's three inference schemes by name: `confidence`
/// (or its own name, `directedness` or `proximity`), `bayes`, `dnf`.
fn parse_inference(config: &StudyConfig, name: &str) -> PyResult<Inference<f64>> {
    let name = name.to_ascii_lowercase();
    config
        .inference_schemes()
        .into_iter()
        .enumerate()
        .find(|(i, inf)| inf.name() == name || (*i == 0 && name == "confidence"))
        .map(|(_, inf)| inf)
        .ok_or_else(|| {
            value_error(format!(
                "unknown inference {name:?} (expected confidence, bayes or dnf)"
            ))
        })
}

fn parse_precision(name: &str) -> PyResult<Precision> {
    match name.to_ascii_lowercase().as_str() {
        "f64" => Ok(Precision::F64),
        "f32" => Ok(Precision::F32),
        _ => Err(value_error(format!(
            "unknown precision {name:?} (expected f64 or f32)"
        ))),
    }
}

/// How many numbers a pose of `space` is written as: R2 `x y`, R3 `x y z`,
/// SE(2) `x y heading`, SE(3) `x y z` then the rotation matrix row by row.
pub fn pose_len(space: Space) -> usize {
    match space {
        Space::R2 => 2,
        Space::R3 | Space::Se2 => 3,
        Space::Se3 => 12,
    }
}

fn pose_from<R: Real>(space: Space, v: &[f64]) -> PyResult<Pose<R>> {
    if v.len() != pose_len(space) {
        return Err(value_error(format!(
            "a {space} pose has {} numbers, got {}",
            pose_len(space),
            v.len()
        )));
    }
    let r = |k: usize| R::lit(v[k]);
    Ok(match space {
        Space::R2 => Pose::R2(Vector2::new(r(0), r(1))),
        Space::R3 => Pose::R3(Vector3::new(r(0), r(1), r(2))),
        Space::Se2 => Pose::Se2 {
            position: Vector2::new(r(0), r(1)),
            heading: r(2),
        },
        Space::Se3 => Pose::Se3 {
            position: Vector3::new(r(0), r(1), r(2)),
            rotation: Matrix3::from_iterator((3..12).map(r)).transpose(),
        },
    })
}

/// A pose as its numbers (see [`pose_len`]).
pub fn pose_to_vec<R: Real>(p: &Pose<R>) -> Vec<f64> {
    match p {
        Pose::R2(x) => x.iter().map(|a| a.to_f64()).collect(),
        Pose::R3(x) => x.iter().map(|a| a.to_f64()).collect(),
        Pose::Se2 { position, heading } => {
            vec![position[0].to_f64(), position[1].to_f64(), heading.to_f64()]
        }
        Pose::Se3 { position, rotation } => {
            let mut v: Vec<f64> = position.iter().map(|a| a.to_f64()).collect();
            for i in 0..3 {
                for j in 0..3 {
                    v.push(rotation[(i, j)].to_f64());
                }
            }
            v
        }
    }
}

fn joints_from<R: Real>(v: &[f64]) -> PyResult<Joints<R, 6>> {
    if v.len() != 6 {
        return Err(value_error(format!(
            "the MICO has 6 joints, got {} angles",
            v.len()
        )));
    }
    Ok(Joints::<R, 6>::from_iterator(v.iter().map(|&x| R::lit(x))))
}

fn command_from<R: Real>(v: &[f64], n_dims: usize) -> PyResult<Command<R>> {
    if v.len() != n_dims {
        return Err(value_error(format!(
            "the command has {} components, the task space {n_dims} dimensions",
            v.len()
        )));
    }
    let mut u = Command::<R>::zeros();
    for (k, &x) in v.iter().enumerate() {
        u[k] = R::lit(x);
    }
    Ok(u)
}

/// An index from Python: a negative one is a `ValueError` (not the
/// `OverflowError` an unsigned conversion would raise).
fn index(what: &str, i: i64) -> PyResult<usize> {
    usize::try_from(i).map_err(|_| value_error(format!("{what} must not be negative (got {i})")))
}

fn modes_from(n_dims: usize, modes: &[Vec<i64>]) -> PyResult<ModeSet> {
    let modes = modes
        .iter()
        .map(|m| {
            let dims = m
                .iter()
                .map(|&k| index("a mode's dimension", k))
                .collect::<PyResult<Vec<usize>>>()?;
            ControlMode::from_dims(&dims).map_err(value_error)
        })
        .collect::<PyResult<Vec<_>>>()?;
    ModeSet::new(n_dims, &modes).map_err(value_error)
}

fn modes_to_vec(modes: &ModeSet) -> Vec<Vec<usize>> {
    modes.modes().iter().map(|m| m.dims().collect()).collect()
}

fn goals_from(space: Space, goals: &[Vec<f64>]) -> PyResult<GoalSet<f64>> {
    let poses = goals
        .iter()
        .map(|g| pose_from::<f64>(space, g))
        .collect::<PyResult<Vec<_>>>()?;
    GoalSet::new(&poses).map_err(value_error)
}

/// The core's controller in one precision (boxed: the two differ in size).
#[derive(Debug, Clone)]
enum Core {
    F64(Box<Running<f64>>),
    F32(Box<Running<f32>>),
}

impl Core {
    fn build(header: &TraceHeader<f64>, precision: Precision) -> PyResult<Self> {
        Ok(match precision {
            Precision::F64 => {
                Core::F64(Box::new(Running::new(header.clone()).map_err(value_error)?))
            }
            Precision::F32 => {
                let h: TraceHeader<f32> = narrow(header).map_err(chain_error)?;
                Core::F32(Box::new(Running::new(h).map_err(value_error)?))
            }
        })
    }
}

fn state_from<R: Real>(robot: TraceRobot, v: &[f64]) -> PyResult<TraceState<R>> {
    match robot {
        TraceRobot::Point(space) => pose_from(space, v).map(TraceState::Pose),
        TraceRobot::Mico => {
            joints_from::<R>(v).map(|q| TraceState::Joints(core::array::from_fn(|i| q[i])))
        }
    }
}

fn state_to_vec<R: Real>(s: &TraceState<R>) -> Vec<f64> {
    match s {
        TraceState::Pose(p) => pose_to_vec(p),
        TraceState::Joints(q) => q.iter().map(|x| x.to_f64()).collect(),
    }
}

/// What one tick returned: the blended command `u_f`, the mode for the next
/// tick, whether this tick changed it, `g*`, `alpha`, and the goal
/// distribution.
#[pyclass(module = "intent_disambiguation._core", frozen)]
#[derive(Debug, Clone)]
pub struct Tick {
    command: Vec<f64>,
    /// Index of the control mode the user should be in for the next tick.
    #[pyo3(get)]
    mode: usize,
    /// Whether this tick changed the mode.
    #[pyo3(get)]
    mode_changed: bool,
    /// `g*`, the index of the most probable goal.
    #[pyo3(get)]
    goal: usize,
    /// The blending weight `alpha` in [0, 1].
    #[pyo3(get)]
    alpha: f64,
    distribution: Vec<f64>,
}

impl Tick {
    fn from_output<R: Real>(o: &TickOutput<R>, n_dims: usize) -> Self {
        Self {
            command: o.command.iter().take(n_dims).map(|x| x.to_f64()).collect(),
            mode: usize::from(o.mode),
            mode_changed: o.mode_changed,
            goal: usize::from(o.goal),
            alpha: o.alpha.to_f64(),
            distribution: o
                .distribution
                .probabilities()
                .iter()
                .map(|x| x.to_f64())
                .collect(),
        }
    }
}

#[pymethods]
impl Tick {
    /// The blended command `u_f` (float64, one per task-space dimension).
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.command)
    }

    /// The goal distribution after this tick (float64, one per goal).
    #[getter]
    fn distribution<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.distribution)
    }

    fn __repr__(&self) -> String {
        format!(
            "Tick(command={:?}, mode={}, mode_changed={}, goal={}, alpha={:?}, distribution={:?})",
            self.command, self.mode, self.mode_changed, self.goal, self.alpha, self.distribution
        )
    }
}

/// The shared part of `Controller` and `MicoController`: the header it was
/// built from (for `reset`), its precision, and the running controller.
#[derive(Debug, Clone)]
struct Wrapped {
    header: TraceHeader<f64>,
    precision: Precision,
    core: Core,
}

impl Wrapped {
    fn new(header: TraceHeader<f64>, precision: Precision) -> PyResult<Self> {
        let core = Core::build(&header, precision)?;
        Ok(Self {
            header,
            precision,
            core,
        })
    }

    fn n_dims(&self) -> usize {
        self.header.modes.n_dims()
    }

    /// The one tick of both Python controllers: numbers in, the core's tick,
    /// a [`Tick`] out. A refused tick changes nothing.
    fn tick(&mut self, u_h: &[f64], state: &[f64]) -> PyResult<Tick> {
        let n = self.n_dims();
        let robot = self.header.robot;
        match &mut self.core {
            Core::F64(c) => {
                let out = c
                    .tick(&command_from(u_h, n)?, &state_from(robot, state)?)
                    .map_err(value_error)?;
                Ok(Tick::from_output(&out, n))
            }
            Core::F32(c) => {
                let out = c
                    .tick(&command_from(u_h, n)?, &state_from(robot, state)?)
                    .map_err(value_error)?;
                Ok(Tick::from_output(&out, n))
            }
        }
    }

    fn reset(&mut self) -> PyResult<()> {
        self.core = Core::build(&self.header, self.precision)?;
        Ok(())
    }

    fn mode(&self) -> usize {
        match &self.core {
            Core::F64(c) => c.mode(),
            Core::F32(c) => c.mode(),
        }
    }

    fn set_mode(&mut self, mode: usize) -> PyResult<()> {
        match &mut self.core {
            Core::F64(c) => c.set_mode(mode),
            Core::F32(c) => c.set_mode(mode),
        }
        .map_err(value_error)
    }

    fn request_switch(&mut self) -> usize {
        match &mut self.core {
            Core::F64(c) => c.request_switch(),
            Core::F32(c) => c.request_switch(),
        }
    }

    fn distribution(&self) -> Vec<f64> {
        match &self.core {
            Core::F64(c) => c.distribution().probabilities().to_vec(),
            Core::F32(c) => c
                .distribution()
                .probabilities()
                .iter()
                .map(|x| x.to_f64())
                .collect(),
        }
    }

    fn goals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let poses = self.header.goals.poses();
        let width = poses.first().map_or(0, |p| pose_len(p.space()));
        let flat: Vec<f64> = poses.iter().flat_map(pose_to_vec).collect();
        Ok(Array2::from_shape_vec((poses.len(), width), flat)
            .map_err(value_error)?
            .into_pyarray(py))
    }
}

fn precision_name(p: Precision) -> &'static str {
    match p {
        Precision::F64 => "f64",
        Precision::F32 => "f32",
    }
}

/// The shared-control controller for a point robot in R2, R3, SE(2) or
/// SE(3): intent inference, blending and mode selection, one `tick` per
/// control period.
#[pyclass(module = "intent_disambiguation._core")]
#[derive(Debug, Clone)]
pub struct Controller {
    inner: Wrapped,
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (space, goals, modes, scheme = "KL", inference = "dnf", config = None, start = None, initial_mode = 0, sampling_seed = 0, precision = "f64"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        space: &str,
        goals: Vec<Vec<f64>>,
        modes: Vec<Vec<i64>>,
        scheme: &str,
        inference: &str,
        config: Option<&Bound<'_, PyAny>>,
        start: Option<Vec<f64>>,
        initial_mode: i64,
        sampling_seed: u64,
        precision: &str,
    ) -> PyResult<Self> {
        let space = parse_space(space)?;
        let study = study_config(py, config)?;
        let inference = parse_inference(&study, inference)?;
        let mut cc: ControllerConfig<f64> =
            study.controller_config(inference, Condition::Scheme(parse_scheme(scheme)?));
        cc.sampling_seed = sampling_seed;
        let start = match start {
            Some(v) => pose_from::<f64>(space, &v)?,
            None => Pose::<f64>::origin(space),
        };
        let header = TraceHeader {
            id: 0,
            robot: TraceRobot::Point(space),
            config: cc,
            goals: goals_from(space, &goals)?,
            modes: modes_from(space.n_dims(), &modes)?,
            initial_mode: u8::try_from(index("initial_mode", initial_mode)?)
                .map_err(|_| value_error("initial_mode is out of range"))?,
            start: TraceState::Pose(start),
            ticks: 0,
        };
        Ok(Self {
            inner: Wrapped::new(header, parse_precision(precision)?)?,
        })
    }

    /// One control period: the user's command `u_h` (one number per
    /// dimension) at robot pose `state`; returns a `Tick`.
    fn tick(&mut self, u_h: Vec<f64>, state: Vec<f64>) -> PyResult<Tick> {
        self.inner.tick(&u_h, &state)
    }

    /// Back to the state at construction: uniform distribution, initial
    /// mode, tick count zero.
    fn reset(&mut self) -> PyResult<()> {
        self.inner.reset()
    }

    /// Sets the current mode by hand (the user pressed the mode button).
    fn set_mode(&mut self, mode: i64) -> PyResult<()> {
        self.inner.set_mode(index("mode", mode)?)
    }

    /// The user pressed the mode button: the next mode, cyclically; the
    /// dimensions of the mode left count as settled for stall-aware
    /// selection, and a selection under way is dropped. Returns the new mode.
    fn request_switch(&mut self) -> usize {
        self.inner.request_switch()
    }

    /// The current mode's index.
    #[getter]
    fn mode(&self) -> usize {
        self.inner.mode()
    }

    /// The current goal distribution.
    #[getter]
    fn distribution<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.distribution())
    }

    /// The space's name.
    #[getter]
    fn space(&self) -> &'static str {
        match self.inner.header.robot {
            TraceRobot::Point(s) => s.name(),
            TraceRobot::Mico => "se3",
        }
    }

    /// Controllable dimensions.
    #[getter]
    fn n_dims(&self) -> usize {
        self.inner.n_dims()
    }

    /// Number of goals.
    #[getter]
    fn n_goals(&self) -> usize {
        self.inner.header.goals.len()
    }

    /// The mode set, each mode its zero-based dimensions.
    #[getter]
    fn modes(&self) -> Vec<Vec<usize>> {
        modes_to_vec(&self.inner.header.modes)
    }

    /// The goals, one pose per row.
    #[getter]
    fn goals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.inner.goals(py)
    }

    /// The control period (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.header.config.dt
    }

    /// "f64" or "f32".
    #[getter]
    fn precision(&self) -> &'static str {
        precision_name(self.inner.precision)
    }

    /// The selection scheme's abbreviation.
    #[getter]
    fn scheme(&self) -> &'static str {
        self.inner.header.config.scheme.abbreviation()
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller(space={:?}, goals={}, scheme={:?}, inference={:?}, precision={:?})",
            self.space(),
            self.n_goals(),
            self.scheme(),
            self.inner.header.config.inference.name(),
            self.precision()
        )
    }
}

/// The shared-control controller for the Kinova MICO arm: goals are
/// end-effector poses (SE(3), 12 numbers each), the state is the six joint
/// angles (rad), the command an end-effector twist `[v; w]`.
#[pyclass(module = "intent_disambiguation._core")]
#[derive(Debug, Clone)]
pub struct MicoController {
    inner: Wrapped,
}

#[pymethods]
impl MicoController {
    #[new]
    #[pyo3(signature = (goals, modes = None, scheme = "KL", config = None, start = None, initial_mode = 0, sampling_seed = 0, precision = "f64"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        goals: Vec<Vec<f64>>,
        modes: Option<Vec<Vec<i64>>>,
        scheme: &str,
        config: Option<&Bound<'_, PyAny>>,
        start: Option<Vec<f64>>,
        initial_mode: i64,
        sampling_seed: u64,
        precision: &str,
    ) -> PyResult<Self> {
        let arm = arm_config(py, config)?;
        let mut cc = arm.controller(Condition::Scheme(parse_scheme(scheme)?));
        cc.sampling_seed = sampling_seed;
        let start = match start {
            Some(v) => joints_from::<f64>(&v)?,
            None => Joints::<f64, 6>::from_iterator(arm.home_deg.iter().map(|d| d.to_radians())),
        };
        let modes = match modes {
            Some(m) => modes_from(6, &m)?,
            None => ModeSet::singles(6).map_err(value_error)?,
        };
        let header = TraceHeader {
            id: 0,
            robot: TraceRobot::Mico,
            config: cc,
            goals: goals_from(Space::Se3, &goals)?,
            modes,
            initial_mode: u8::try_from(index("initial_mode", initial_mode)?)
                .map_err(|_| value_error("initial_mode is out of range"))?,
            start: TraceState::Joints(core::array::from_fn(|i| start[i])),
            ticks: 0,
        };
        Ok(Self {
            inner: Wrapped::new(header, parse_precision(precision)?)?,
        })
    }

    /// One control period: the user's twist `u_h` (6 numbers) at joint
    /// angles `q`; returns a `Tick` whose command is the blended twist.
    fn tick(&mut self, u_h: Vec<f64>, q: Vec<f64>) -> PyResult<Tick> {
        self.inner.tick(&u_h, &q)
    }

    /// Back to the state at construction.
    fn reset(&mut self) -> PyResult<()> {
        self.inner.reset()
    }

    /// Sets the current mode by hand.
    fn set_mode(&mut self, mode: i64) -> PyResult<()> {
        self.inner.set_mode(index("mode", mode)?)
    }

    /// The user pressed the mode button: the next mode, cyclically; the
    /// dimensions of the mode left count as settled for stall-aware
    /// selection, and a selection under way is dropped. Returns the new mode.
    fn request_switch(&mut self) -> usize {
        self.inner.request_switch()
    }

    /// The current mode's index.
    #[getter]
    fn mode(&self) -> usize {
        self.inner.mode()
    }

    /// The current goal distribution.
    #[getter]
    fn distribution<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.distribution())
    }

    /// Controllable dimensions (6).
    #[getter]
    fn n_dims(&self) -> usize {
        self.inner.n_dims()
    }

    /// Number of goals.
    #[getter]
    fn n_goals(&self) -> usize {
        self.inner.header.goals.len()
    }

    /// The mode set, each mode its zero-based dimensions.
    #[getter]
    fn modes(&self) -> Vec<Vec<usize>> {
        modes_to_vec(&self.inner.header.modes)
    }

    /// The goals, one pose per row.
    #[getter]
    fn goals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.inner.goals(py)
    }

    /// The control period (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.header.config.dt
    }

    /// "f64" or "f32".
    #[getter]
    fn precision(&self) -> &'static str {
        precision_name(self.inner.precision)
    }

    fn __repr__(&self) -> String {
        format!(
            "MicoController(goals={}, scheme={:?}, precision={:?})",
            self.n_goals(),
            self.inner.header.config.scheme.abbreviation(),
            self.precision()
        )
    }
}

/// A position (3,) and a rotation matrix (3, 3).
type PoseArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// The MICO's forward kinematics: end-effector position (3,) and rotation
/// matrix (3, 3) at joint angles `q` (rad).
#[pyfunction]
fn mico_forward<'py>(py: Python<'py>, q: Vec<f64>) -> PyResult<PoseArrays<'py>> {
    let arm = mico::<f64>();
    let q = joints_from::<f64>(&q)?;
    arm.validate(&q).map_err(value_error)?;
    let (p, r) = arm.forward(&q);
    let rows: Vec<f64> = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| r[(i, j)])
        .collect();
    Ok((
        PyArray1::from_slice(py, p.as_slice()),
        Array2::from_shape_vec((3, 3), rows)
            .map_err(value_error)?
            .into_pyarray(py),
    ))
}

/// The MICO's geometric Jacobian (6, 6): `[v; w] = J qdot`.
#[pyfunction]
fn mico_jacobian<'py>(py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let arm = mico::<f64>();
    let q = joints_from::<f64>(&q)?;
    arm.validate(&q).map_err(value_error)?;
    let j = arm.jacobian(&q);
    let rows: Vec<f64> = (0..6)
        .flat_map(|i| (0..6).map(move |k| (i, k)))
        .map(|(i, k)| j[(i, k)])
        .collect();
    Ok(Array2::from_shape_vec((6, 6), rows)
        .map_err(value_error)?
        .into_pyarray(py))
}

/// Damped-least-squares inverse kinematics: the joint rates (6,) for the
/// end-effector twist `twist` (6,) at `q`, joint position and speed limits
/// applied.
#[pyfunction]
fn mico_joint_rates<'py>(
    py: Python<'py>,
    q: Vec<f64>,
    twist: Vec<f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let arm = mico::<f64>();
    let q = joints_from::<f64>(&q)?;
    arm.validate(&q).map_err(value_error)?;
    let u = command_from::<f64>(&twist, MAX_DIMS)?;
    Ok(PyArray1::from_slice(py, arm.joint_rates(&q, &u).as_slice()))
}

/// One control period of the arm as the studies' world moves it: the
/// joints after applying twist `twist` for `dt` seconds from `q`.
#[pyfunction]
fn mico_step<'py>(
    py: Python<'py>,
    q: Vec<f64>,
    twist: Vec<f64>,
    dt: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let arm = mico::<f64>();
    let q = joints_from::<f64>(&q)?;
    arm.validate(&q).map_err(value_error)?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(value_error("dt must be a positive finite number"));
    }
    let u = command_from::<f64>(&twist, MAX_DIMS)?;
    Ok(PyArray1::from_slice(py, arm.step(&q, &u, dt).as_slice()))
}

/// One control period of a point robot: the pose after command `u` for
/// `dt` seconds (the studies' world).
#[pyfunction]
fn point_step<'py>(
    py: Python<'py>,
    space: &str,
    pose: Vec<f64>,
    u: Vec<f64>,
    dt: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let space = parse_space(space)?;
    let p = pose_from::<f64>(space, &pose)?;
    p.validate().map_err(value_error)?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(value_error("dt must be a positive finite number"));
    }
    let u = command_from::<f64>(&u, space.n_dims())?;
    Ok(PyArray1::from_vec(py, pose_to_vec(&p.step(&u, dt))))
}

/// The default configuration of the point-robot study (`paper` preset) and
/// of the arm study, as TOML text: the keys a config dict may set.
#[pyfunction]
#[pyo3(signature = (arm = false))]
fn default_config_toml(arm: bool) -> String {
    if arm {
        toml::to_string_pretty(&ArmConfig::default()).unwrap_or_default()
    } else {
        StudyConfig::preset(Preset::Paper).to_toml()
    }
}

/// Runs a study in host-sim's engine and returns its `trials.csv` text
/// (host-sim's own writer) and its `summary.json` text.
fn run_and_render<S: Study + Send>(
    py: Python<'_>,
    study: S,
    threads: Option<usize>,
) -> PyResult<(String, String)> {
    let pool = host_sim::commands::pool(threads).map_err(chain_error)?;
    let result = py.detach(move || -> anyhow::Result<(String, String)> {
        let records = pool.install(|| run_study(&study, true))?;
        let groups = study.groups();
        let conditions = study.conditions();
        let mut sorted: Vec<&host_sim::engine::Record> = records.iter().collect();
        sorted.sort_by_key(|r| r.key(&groups, &conditions));
        let rows: Vec<(Vec<String>, &host_sim::engine::Record)> =
            sorted.into_iter().map(|r| (Vec::new(), r)).collect();
        let csv = host_sim::render::table::records_csv_with(study.layout(), &[], &rows)?;
        let stats = analyse(&records, &groups, &conditions)?;
        let summary = serde_json::to_string(&summary_json(&study, &stats))?;
        Ok((String::from_utf8(csv)?, summary))
    });
    result.map_err(chain_error)
}

/// The point-robot study: the paper preset with `config` over it, then
/// `trials`, `seed` and `spaces` when given, as `host-sim study` sets them.
/// Returns (`trials.csv` text, `summary.json` text).
#[pyfunction]
#[pyo3(signature = (config = None, trials = None, seed = None, spaces = None, threads = None))]
fn _run_study(
    py: Python<'_>,
    config: Option<&Bound<'_, PyAny>>,
    trials: Option<u32>,
    seed: Option<u64>,
    spaces: Option<Vec<String>>,
    threads: Option<usize>,
) -> PyResult<(String, String)> {
    let mut c = study_config(py, config)?;
    if let Some(s) = spaces {
        c.spaces = s
            .iter()
            .map(|n| {
                let space = parse_space(n)?;
                Ok(SpaceName::ALL
                    .into_iter()
                    .find(|x| x.space() == space)
                    .unwrap_or(SpaceName::R2))
            })
            .collect::<PyResult<_>>()?;
    }
    c.trials = trials.unwrap_or(c.trials);
    c.seed = seed.unwrap_or(c.seed);
    c.validate().map_err(chain_error)?;
    run_and_render(py, PointStudy::new(c), threads)
}

/// The arm study: the defaults with `config` over them, then `trials` and
/// `seed`, as `host-sim arm` sets them. Returns (`trials.csv` text,
/// `summary.json` text).
#[pyfunction]
#[pyo3(signature = (config = None, trials = None, seed = None, threads = None))]
fn _run_arm_study(
    py: Python<'_>,
    config: Option<&Bound<'_, PyAny>>,
    trials: Option<u32>,
    seed: Option<u64>,
    threads: Option<usize>,
) -> PyResult<(String, String)> {
    let mut c = arm_config(py, config)?;
    c.trials = trials.unwrap_or(c.trials);
    c.seed = seed.unwrap_or(c.seed);
    c.validate().map_err(chain_error)?;
    run_and_render(py, ArmStudy::mico(c), threads)
}

fn outcome_dict<'py>(py: Python<'py>, o: &Outcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("steps", o.steps)?;
    d.set_item("reached", o.reached)?;
    d.set_item("onset_step", o.onset_step)?;
    d.set_item("assisted_steps", o.assisted_steps)?;
    d.set_item("correct_steps", o.correct_steps)?;
    d.set_item("mode_switches", o.mode_switches)?;
    d.set_item("onset", o.onset())?;
    d.set_item("total_assistance", o.total_assistance())?;
    d.set_item("accuracy", o.accuracy())?;
    d.set_item("onset_s", o.onset_seconds())?;
    d.set_item("time_to_goal_s", o.time_to_goal())?;
    Ok(d)
}

/// The point-robot study of `config` with `seed`, checked for the
/// environment: in-process f64, the precision the environment steps in.
fn env_study(
    py: Python<'_>,
    config: Option<&Bound<'_, PyAny>>,
    seed: Option<u64>,
) -> PyResult<PointStudy> {
    let mut c = study_config(py, config)?;
    c.seed = seed.unwrap_or(c.seed);
    if c.precision != Precision::F64 {
        return Err(value_error(
            "the environment runs the controller in f64; set precision = \"f64\"",
        ));
    }
    Ok(PointStudy::new(c))
}

/// Host-sim's own run of one trial: trial `index` of `space` drawn with
/// `seed`, under `condition`, as the study runs it. Returns the outcome.
#[pyfunction]
#[pyo3(signature = (space, seed, index, condition, config = None))]
fn _study_trial_outcome<'py>(
    py: Python<'py>,
    space: &str,
    seed: u64,
    index: u32,
    condition: &str,
    config: Option<&Bound<'_, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let study = env_study(py, config, Some(seed))?;
    let space = parse_space(space)?;
    let condition = parse_condition(condition)?;
    let trial = study
        .draw(Group::Space(space), index)
        .map_err(chain_error)?;
    let o = study.run(&trial, condition, false).map_err(chain_error)?;
    let d = outcome_dict(py, &o)?;
    d.set_item("stalled", o.stalled)?;
    Ok(d)
}

/// One trial of the point-robot study, stepped one control period at a
/// time on commands from outside: host-sim's trial drawing (Table I), its
/// episode (controller, world, stop rule, metrics) and its simulated user,
/// the engine of `SharedControlEnv`.
#[pyclass(module = "intent_disambiguation._core")]
#[derive(Debug)]
pub struct PointTrial {
    seed: u64,
    index: u32,
    link: InProcess<f64, PointRobot>,
    stepper: Stepper<f64, PointRobot>,
    user: SimulatedUser,
    last: Option<TickOutput<f64>>,
    space: Space,
    max_goals: usize,
    max_modes: usize,
    condition: Condition,
}

#[pymethods]
impl PointTrial {
    /// Trial `index` of `space` with study seed `seed` (the configuration's
    /// when `None`) under `condition` (a scheme's abbreviation, or USER for
    /// the user alone).
    #[new]
    #[pyo3(signature = (space, seed = None, index = 0, condition = "KL", config = None))]
    fn new(
        py: Python<'_>,
        space: &str,
        seed: Option<u64>,
        index: u32,
        condition: &str,
        config: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let study = env_study(py, config, seed)?;
        let space = parse_space(space)?;
        let condition = parse_condition(condition)?;
        let trial = study
            .draw(Group::Space(space), index)
            .map_err(chain_error)?;
        let ep = study.episode(&trial, condition);
        let mut link = InProcess::default();
        let stepper = Stepper::start(&mut link, ep, false).map_err(chain_error)?;
        let max_modes = study
            .config
            .world
            .mode_sets
            .mode_sets(space)
            .map_err(chain_error)?
            .iter()
            .map(ModeSet::len)
            .max()
            .unwrap_or(1);
        Ok(Self {
            seed: study.config.seed,
            index,
            link,
            stepper,
            user: SimulatedUser::new(study.config.world.user, trial.idle, trial.user_seed),
            last: None,
            space,
            max_goals: study.config.world.max_goals,
            max_modes,
            condition,
        })
    }

    /// The space's name.
    #[getter]
    fn space(&self) -> &'static str {
        self.space.name()
    }

    /// The study seed the trial was drawn with.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// The trial's index under that seed.
    #[getter]
    fn index(&self) -> u32 {
        self.index
    }

    /// Controllable dimensions.
    #[getter]
    fn n_dims(&self) -> usize {
        self.space.n_dims()
    }

    /// Numbers per pose.
    #[getter]
    fn pose_len(&self) -> usize {
        pose_len(self.space)
    }

    /// Goals in this trial.
    #[getter]
    fn n_goals(&self) -> usize {
        self.stepper.episode().goals.len()
    }

    /// Most goals any trial of the configuration has.
    #[getter]
    fn max_goals(&self) -> usize {
        self.max_goals
    }

    /// Most modes any of the space's mode sets has.
    #[getter]
    fn max_modes(&self) -> usize {
        self.max_modes
    }

    /// The step limit.
    #[getter]
    fn max_steps(&self) -> u32 {
        self.stepper.episode().max_steps
    }

    /// The interface's per-dimension limit.
    #[getter]
    fn user_limit(&self) -> f64 {
        self.stepper.episode().config.user_limit
    }

    /// The control period (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.stepper.episode().config.dt
    }

    /// The condition's name.
    #[getter]
    fn condition(&self) -> &'static str {
        self.condition.name()
    }

    /// The user's intended goal (hidden from the controller).
    #[getter]
    fn intended(&self) -> usize {
        self.stepper.episode().intended
    }

    /// The mode set, each mode its zero-based dimensions.
    #[getter]
    fn modes(&self) -> Vec<Vec<usize>> {
        modes_to_vec(&self.stepper.episode().modes)
    }

    /// The robot's pose.
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, pose_to_vec(self.stepper.state()))
    }

    /// The goals, one pose per row.
    #[getter]
    fn goals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let poses = self.stepper.episode().goals.poses();
        let flat: Vec<f64> = poses.iter().flat_map(pose_to_vec).collect();
        Ok(
            Array2::from_shape_vec((poses.len(), pose_len(self.space)), flat)
                .map_err(value_error)?
                .into_pyarray(py),
        )
    }

    /// The current mode's index.
    #[getter]
    fn mode(&self) -> usize {
        self.stepper.mode_index()
    }

    /// The goal distribution after the last tick (uniform before the first).
    #[getter]
    fn distribution<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let p = match &self.last {
            Some(t) => t.distribution.probabilities().to_vec(),
            None => {
                let n = self.n_goals();
                vec![1.0 / n as f64; n]
            }
        };
        PyArray1::from_vec(py, p)
    }

    /// `alpha` of the last tick (0 before the first).
    #[getter]
    fn alpha(&self) -> f64 {
        self.last.map_or(0.0, |t| t.alpha)
    }

    /// The blended command of the last tick (zero before the first).
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let n = self.space.n_dims();
        let u: Vec<f64> = match &self.last {
            Some(t) => t.command.iter().take(n).copied().collect(),
            None => vec![0.0; n],
        };
        PyArray1::from_vec(py, u)
    }

    /// The task-space difference from the robot to the intended goal.
    #[getter]
    fn to_goal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let n = self.space.n_dims();
        PyArray1::from_slice(py, &self.stepper.to_goal().as_slice()[..n])
    }

    /// The task-space distance to the intended goal: the norm over all
    /// dimensions of `to_goal` (radians counted as metres).
    #[getter]
    fn distance(&self) -> f64 {
        intent_core::pose::norm_n(self.stepper.to_goal(), self.space.n_dims())
    }

    /// Whether the stop rule held.
    #[getter]
    fn reached(&self) -> bool {
        self.stepper.outcome().reached
    }

    /// Whether the trial is over (reached, or the step limit run).
    #[getter]
    fn done(&self) -> bool {
        self.stepper.done()
    }

    /// Steps run.
    #[getter]
    fn steps(&self) -> u32 {
        self.stepper.outcome().steps
    }

    /// The study's simulated user's command now (advances its noise stream).
    fn user_command<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let u = self
            .user
            .command(self.stepper.mode(), self.stepper.to_goal());
        PyArray1::from_slice(py, &u.as_slice()[..self.space.n_dims()])
    }

    /// One control period on the user's command `u` (one number per
    /// dimension): tick, metrics, world step, stop rule. Returns the tick.
    fn step(&mut self, u: Vec<f64>) -> PyResult<Tick> {
        let u = command_from::<f64>(&u, self.space.n_dims())?;
        let tick = self
            .stepper
            .step(&mut self.link, &u, |_| {})
            .map_err(chain_error)?;
        self.last = Some(tick);
        Ok(Tick::from_output(&tick, self.space.n_dims()))
    }

    /// The metrics so far (the study's outcome if the trial ended now;
    /// `stalled` is judged when it is over).
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let o = self.stepper.outcome();
        let d = outcome_dict(py, o)?;
        let stalled = self.stepper.done() && self.stepper.stalled(self.user.step(o.dt));
        d.set_item("stalled", stalled)?;
        Ok(d)
    }
}

/// The runs of a golden trace file (`host-sim golden`): for each, a
/// controller built by this module from the run's header and the ticks'
/// recorded inputs and outputs, so that a test ticks the Python-facing
/// controller on the recorded inputs and compares.
#[pyfunction]
fn _golden_runs<'py>(py: Python<'py>, path: &str, precision: &str) -> PyResult<Vec<Py<PyAny>>> {
    let precision = parse_precision(precision)?;
    let bytes = std::fs::read(path).map_err(|e| value_error(format!("{path}: {e}")))?;
    match precision {
        Precision::F64 => golden_runs::<f64>(py, bytes, precision),
        Precision::F32 => golden_runs::<f32>(py, bytes, precision),
    }
}

type GoldenRun<'py> = (Bound<'py, PyDict>, Vec<Py<PyAny>>, usize);

fn flush_run(runs: &mut Vec<Py<PyAny>>, cur: Option<GoldenRun<'_>>) -> PyResult<()> {
    if let Some((d, ticks, _)) = cur {
        d.set_item("ticks", ticks)?;
        runs.push(d.into_any().unbind());
    }
    Ok(())
}

fn golden_runs<R: Real>(
    py: Python<'_>,
    mut bytes: Vec<u8>,
    precision: Precision,
) -> PyResult<Vec<Py<PyAny>>> {
    let mut runs: Vec<Py<PyAny>> = Vec::new();
    let mut current: Option<GoldenRun<'_>> = None;
    let mut ended = false;
    for frame in bytes.split_inclusive_mut(|b| *b == 0) {
        match decode_frame::<TraceFrame<R>>(frame).map_err(value_error)? {
            TraceFrame::Header(h) => {
                flush_run(&mut runs, current.take())?;
                // The header as f64 (every f32 widens exactly), rebuilt in
                // the trace's precision by the binding's own constructor.
                let h64: TraceHeader<f64> = narrow(&h).map_err(chain_error)?;
                let n_dims = h64.modes.n_dims();
                let wrapped = Wrapped::new(h64, precision)?;
                let d = PyDict::new(py);
                d.set_item("id", h.id)?;
                match h.robot {
                    TraceRobot::Point(_) => {
                        d.set_item("controller", Py::new(py, Controller { inner: wrapped })?)?
                    }
                    TraceRobot::Mico => d.set_item(
                        "controller",
                        Py::new(py, MicoController { inner: wrapped })?,
                    )?,
                }
                current = Some((d, Vec::new(), n_dims));
            }
            TraceFrame::Tick(t) => {
                let Some((_, ticks, n)) = current.as_mut() else {
                    return Err(value_error("a tick before any header"));
                };
                let n = *n;
                let td = PyDict::new(py);
                let user: Vec<f64> = t.user.iter().take(n).map(|x| x.to_f64()).collect();
                td.set_item("user", PyArray1::from_vec(py, user))?;
                td.set_item("state", PyArray1::from_vec(py, state_to_vec(&t.state)))?;
                let o = Tick::from_output(&t.output, n);
                td.set_item("output", Py::new(py, o)?)?;
                ticks.push(td.into_any().unbind());
            }
            TraceFrame::Switch(sw) => {
                let Some((_, ticks, _)) = current.as_mut() else {
                    return Err(value_error("a mode-button press before any header"));
                };
                // In the tick list where it happened, as {"switch": mode}.
                let sd = PyDict::new(py);
                sd.set_item("switch", sw.mode)?;
                ticks.push(sd.into_any().unbind());
            }
            TraceFrame::End(_) => {
                ended = true;
            }
        }
    }
    flush_run(&mut runs, current.take())?;
    if !ended {
        return Err(value_error("the trace has no end frame"));
    }
    Ok(runs)
}

/// The arm study's task names, in report order.
#[pyfunction]
fn arm_tasks() -> Vec<&'static str> {
    Task::ALL.iter().map(|&t| Group::Task(t).name()).collect()
}

/// The native module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Controller>()?;
    m.add_class::<MicoController>()?;
    m.add_class::<Tick>()?;
    m.add_class::<PointTrial>()?;
    m.add_function(wrap_pyfunction!(mico_forward, m)?)?;
    m.add_function(wrap_pyfunction!(mico_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(mico_joint_rates, m)?)?;
    m.add_function(wrap_pyfunction!(mico_step, m)?)?;
    m.add_function(wrap_pyfunction!(point_step, m)?)?;
    m.add_function(wrap_pyfunction!(default_config_toml, m)?)?;
    m.add_function(wrap_pyfunction!(_run_study, m)?)?;
    m.add_function(wrap_pyfunction!(_run_arm_study, m)?)?;
    m.add_function(wrap_pyfunction!(_study_trial_outcome, m)?)?;
    m.add_function(wrap_pyfunction!(_golden_runs, m)?)?;
    m.add_function(wrap_pyfunction!(arm_tasks, m)?)?;
    Ok(())
}
