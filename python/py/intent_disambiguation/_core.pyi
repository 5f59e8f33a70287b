"""Type stubs of the native module intent_disambiguation._core."""

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
Config = Optional[Mapping[str, Any]]

class Tick:
    """What one tick returned."""

    @property
    def command(self) -> FloatArray:
        """The blended command u_f, shape (n_dims,)."""
    @property
    def mode(self) -> int:
        """Index of the mode for the next tick."""
    @property
    def mode_changed(self) -> bool:
        """Whether this tick changed the mode."""
    @property
    def goal(self) -> int:
        """g*, the most probable goal."""
    @property
    def alpha(self) -> float:
        """The blending weight."""
    @property
    def distribution(self) -> FloatArray:
        """The goal distribution, shape (n_goals,)."""

class Controller:
    """The point-robot shared-control controller."""

    def __init__(
        self,
        space: str,
        goals: Sequence[Sequence[float]],
        modes: Sequence[Sequence[int]],
        scheme: str = "KL",
        inference: str = "dnf",
        config: Config = None,
        start: Optional[Sequence[float]] = None,
        initial_mode: int = 0,
        sampling_seed: int = 0,
        precision: str = "f64",
    ) -> None: ...
    def tick(self, u_h: Sequence[float], state: Sequence[float]) -> Tick: ...
    def reset(self) -> None: ...
    def set_mode(self, mode: int) -> None: ...
    def request_switch(self) -> int: ...
    @property
    def mode(self) -> int: ...
    @property
    def distribution(self) -> FloatArray: ...
    @property
    def space(self) -> str: ...
    @property
    def n_dims(self) -> int: ...
    @property
    def n_goals(self) -> int: ...
    @property
    def modes(self) -> List[List[int]]: ...
    @property
    def goals(self) -> FloatArray: ...
    @property
    def dt(self) -> float: ...
    @property
    def precision(self) -> str: ...
    @property
    def scheme(self) -> str: ...

class MicoController:
    """The Kinova MICO shared-control controller."""

    def __init__(
        self,
        goals: Sequence[Sequence[float]],
        modes: Optional[Sequence[Sequence[int]]] = None,
        scheme: str = "KL",
        config: Config = None,
        start: Optional[Sequence[float]] = None,
        initial_mode: int = 0,
        sampling_seed: int = 0,
        precision: str = "f64",
    ) -> None: ...
    def tick(self, u_h: Sequence[float], q: Sequence[float]) -> Tick: ...
    def reset(self) -> None: ...
    def set_mode(self, mode: int) -> None: ...
    def request_switch(self) -> int: ...
    @property
    def mode(self) -> int: ...
    @property
    def distribution(self) -> FloatArray: ...
    @property
    def n_dims(self) -> int: ...
    @property
    def n_goals(self) -> int: ...
    @property
    def modes(self) -> List[List[int]]: ...
    @property
    def goals(self) -> FloatArray: ...
    @property
    def dt(self) -> float: ...
    @property
    def precision(self) -> str: ...

class PointTrial:
    """One point-robot study trial stepped from outside."""

    def __init__(
        self,
        space: str,
        seed: Optional[int] = None,
        index: int = 0,
        condition: str = "KL",
        config: Config = None,
    ) -> None: ...
    space: str
    seed: int
    index: int
    n_dims: int
    pose_len: int
    n_goals: int
    max_goals: int
    max_modes: int
    max_steps: int
    user_limit: float
    dt: float
    condition: str
    intended: int
    modes: List[List[int]]
    pose: FloatArray
    goals: FloatArray
    mode: int
    distribution: FloatArray
    alpha: float
    command: FloatArray
    to_goal: FloatArray
    distance: float
    reached: bool
    done: bool
    steps: int
    def user_command(self) -> FloatArray: ...
    def step(self, u: Sequence[float]) -> Tick: ...
    def metrics(self) -> Dict[str, Any]: ...

def mico_forward(q: Sequence[float]) -> Tuple[FloatArray, FloatArray]: ...
def mico_jacobian(q: Sequence[float]) -> FloatArray: ...
def mico_joint_rates(q: Sequence[float], twist: Sequence[float]) -> FloatArray: ...
def mico_step(q: Sequence[float], twist: Sequence[float], dt: float) -> FloatArray: ...
def point_step(space: str, pose: Sequence[float], u: Sequence[float], dt: float) -> FloatArray: ...
def default_config_toml(arm: bool = False) -> str: ...
def arm_tasks() -> List[str]: ...
def _run_study(
    config: Config = None,
    trials: Optional[int] = None,
    seed: Optional[int] = None,
    spaces: Optional[List[str]] = None,
    threads: Optional[int] = None,
) -> Tuple[str, str]: ...
def _run_arm_study(
    config: Config = None,
    trials: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
) -> Tuple[str, str]: ...
def _study_trial_outcome(
    space: str, seed: int, index: int, condition: str, config: Config = None
) -> Dict[str, Any]: ...
def _golden_runs(path: str, precision: str) -> List[Dict[str, Any]]: ...
