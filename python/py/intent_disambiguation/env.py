"""A Gymnasium environment over one trial of the point-robot study.

Each episode is one study trial: ``reset`` draws it exactly as host-sim's
study does (Table I: goals, start, intended goal, mode set, inference
scheme, initial mode, seeds), and ``step`` runs one control period of
host-sim's episode loop on the agent's command: the core's controller
infers, blends and selects the mode, the world moves the robot by the
blended command, the stop rule decides whether the intended goal is
reached, and the study's metrics accumulate. The agent plays the user: it
sees the robot, the goals, the controller's goal distribution, the mode
it is in and ``alpha``, and it knows which goal it wants (``info``).

:class:`PaperUser` is the study's own simulated user as a policy, so a
loop of ``PaperUser`` actions reproduces the study's run of that trial.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._core import PointTrial


class SharedControlEnv(gym.Env):
    """One point-robot study trial per episode, the agent as the user.

    Parameters
    ----------
    space:
        ``"r2"``, ``"r3"``, ``"se2"`` or ``"se3"``.
    condition:
        The controller's mode-selection scheme (``"GRD"``, ``"ENT"``,
        ``"ENT-MAX"``, ``"KL"``, ``"HEU"``, ``"ADA"``), or ``"USER"`` for the
        user alone (GRD's mode switching, no blending).
    config:
        A host-sim configuration dict (the TOML files' keys) over the paper
        preset; its ``seed`` is the study seed until ``reset(seed=...)``.

    Episodes: ``reset(seed=s)`` starts at trial 0 of study seed ``s``; each
    later ``reset()`` without a seed takes the next trial of the same seed
    (trial 1, 2, ...), so a loop of resets walks the study's trials in
    order. ``options={"trial": i}`` picks trial ``i``.

    Observation (a ``Dict``): ``pose`` (the robot's pose, flat as in the
    package docs), ``goals`` (one pose per row, zero rows past the trial's
    goal count), ``distribution`` (the goal distribution after the last
    tick, uniform before the first, zero past the goal count), ``mode``
    (index of the mode the user is in) and ``alpha`` (the last tick's
    blending weight, shape ``(1,)``).

    Action: the user's command, one number per dimension, in
    ``[-user_limit, user_limit]`` (the controller clamps to that box).

    Reward: progress toward the intended goal, the decrease of the
    task-space distance to it over the step, ``d_t - d_{t+1}`` with
    ``d = ||x_goal - x_robot||`` over all dimensions (radians counted as
    metres, as in the stop rule's absolute form). Summed over an episode it
    is the start distance less the final one.

    ``terminated``: the study's stop rule holds (the goal is reached).
    ``truncated``: the step limit (``world.steps``) is run without it.

    ``info``: ``intended_goal``, ``n_goals``, ``trial``, ``seed``,
    ``condition``, ``command`` (the blended command sent to the robot) and
    ``metrics`` (the study's metrics so far: steps, reached, onset_step,
    assisted_steps, correct_steps, mode_switches, onset, total_assistance,
    accuracy, onset_s, time_to_goal_s, stalled).
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        space: str = "r2",
        condition: str = "KL",
        config: Optional[Dict[str, Any]] = None,
    ) -> None:
        super().__init__()
        self._space = space
        self._condition = condition
        self._config = config
        # The configuration's own seed until reset(seed=...) says otherwise.
        probe = PointTrial(space, None, 0, condition, config)
        self._study_seed = probe.seed
        self._next_trial = 0
        self._trial_index = 0
        self.trial: PointTrial = probe
        n, w = probe.max_goals, probe.pose_len
        lim = probe.user_limit
        self.observation_space = spaces.Dict(
            {
                "pose": spaces.Box(-np.inf, np.inf, (w,), np.float64),
                "goals": spaces.Box(-np.inf, np.inf, (n, w), np.float64),
                "distribution": spaces.Box(0.0, 1.0, (n,), np.float64),
                "mode": spaces.Discrete(probe.max_modes),
                "alpha": spaces.Box(0.0, 1.0, (1,), np.float64),
            }
        )
        self.action_space = spaces.Box(-lim, lim, (probe.n_dims,), np.float64)

    def _observation(self) -> Dict[str, Any]:
        t = self.trial
        n, w = self.observation_space["goals"].shape
        goals = np.zeros((n, w), dtype=np.float64)
        goals[: t.n_goals] = t.goals
        dist = np.zeros(n, dtype=np.float64)
        dist[: t.n_goals] = t.distribution
        return {
            "pose": t.pose,
            "goals": goals,
            "distribution": dist,
            "mode": int(t.mode),
            "alpha": np.array([t.alpha], dtype=np.float64),
        }

    def _info(self) -> Dict[str, Any]:
        t = self.trial
        return {
            "intended_goal": t.intended,
            "n_goals": t.n_goals,
            "trial": self._trial_index,
            "seed": self._study_seed,
            "condition": t.condition,
            "command": t.command,
            "metrics": t.metrics(),
        }

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[Dict[str, Any], Dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self._study_seed = int(seed)
            self._next_trial = 0
        index = self._next_trial
        if options and "trial" in options:
            index = int(options["trial"])
        self._trial_index = index
        self._next_trial = index + 1
        self.trial = PointTrial(
            self._space, self._study_seed, index, self._condition, self._config
        )
        return self._observation(), self._info()

    def step(
        self, action: Any
    ) -> Tuple[Dict[str, Any], float, bool, bool, Dict[str, Any]]:
        t = self.trial
        u = np.asarray(action, dtype=np.float64).reshape(-1)
        before = t.distance
        t.step(u.tolist())
        reward = float(before - t.distance)
        terminated = bool(t.reached)
        truncated = bool(t.done and not t.reached)
        return self._observation(), reward, terminated, truncated, self._info()


class PaperUser:
    """The study's simulated user as a policy for :class:`SharedControlEnv`.

    It is host-sim's user of the configuration (the paper's vertex user by
    default: ``+-speed`` on every dimension of the current mode toward the
    intended goal), with the trial's own noise stream, so a loop of its
    actions from ``reset(seed=s)`` reproduces the study's run of that trial
    under the environment's condition. It reads the environment's current
    trial, which knows the intended goal; the observation is not needed.
    """

    def __init__(self, env: gym.Env) -> None:
        self.env = env

    def __call__(self, observation: Any = None) -> np.ndarray:
        return self.env.unwrapped.trial.user_command()
