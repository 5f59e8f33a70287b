"""The shared-control node's logic on plain values, without rclpy.

:class:`SharedControlCore` holds one controller of the ``intent_disambiguation``
package and turns what the node receives (a ``geometry_msgs/Twist`` or a
``sensor_msgs/Joy`` from the user, a ``geometry_msgs/PoseStamped`` or a
``sensor_msgs/JointState`` from the robot) into controller ticks, and each
tick into what the node publishes (the blended ``geometry_msgs/Twist``, the
mode, the goal distribution and alpha). Messages enter and leave as plain
numbers, so the node (:mod:`intent_disambiguation_ros.node`) is a thin shell
that copies fields, and everything here is tested without ROS 2.

Task-space dimensions and Twist fields: R2 ``(linear.x, linear.y)``, R3
``(linear.x, linear.y, linear.z)``, SE(2) ``(linear.x, linear.y,
angular.z)``, SE(3) and the MICO ``(linear.x, linear.y, linear.z,
angular.x, angular.y, angular.z)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence

import math

import intent_disambiguation as idis

# For each space, which (field, axis) of a Twist each task-space dimension is.
TWIST_FIELDS = {
    "r2": [("linear", 0), ("linear", 1)],
    "r3": [("linear", 0), ("linear", 1), ("linear", 2)],
    "se2": [("linear", 0), ("linear", 1), ("angular", 2)],
    "se3": [("linear", 0), ("linear", 1), ("linear", 2)]
    + [("angular", 0), ("angular", 1), ("angular", 2)],
}

MICO_JOINTS = [f"joint_{i}" for i in range(1, 7)]


def quaternion_to_matrix(x: float, y: float, z: float, w: float) -> List[List[float]]:
    """The rotation matrix of a quaternion (normalised first)."""
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not math.isfinite(n) or n == 0.0:
        raise ValueError("the orientation quaternion is zero or not finite")
    x, y, z, w = x / n, y / n, z / n, w / n
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]


def yaw_of(x: float, y: float, z: float, w: float) -> float:
    """The heading (rotation about z) of a quaternion."""
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def pose_vector(
    space: str, position: Sequence[float], orientation: Sequence[float]
) -> List[float]:
    """A PoseStamped's ``position (x, y, z)`` and ``orientation (x, y, z,
    w)`` as the package's flat pose of ``space``."""
    px, py, pz = (float(v) for v in position)
    if space == "r2":
        return [px, py]
    if space == "r3":
        return [px, py, pz]
    if space == "se2":
        return [px, py, yaw_of(*orientation)]
    if space == "se3":
        rot = quaternion_to_matrix(*orientation)
        return [px, py, pz] + [v for row in rot for v in row]
    raise ValueError(f"unknown space {space!r}")


@dataclass
class TwistValues:
    """A Twist as numbers: ``linear`` and ``angular`` (x, y, z)."""

    linear: List[float]
    angular: List[float]


def command_from_twist(space: str, linear: Sequence[float], angular: Sequence[float]) -> List[float]:
    """The task-space command a Twist carries in ``space``."""
    fields = {"linear": [float(v) for v in linear], "angular": [float(v) for v in angular]}
    return [fields[f][k] for f, k in TWIST_FIELDS[space]]


def twist_from_command(space: str, u: Sequence[float]) -> TwistValues:
    """The Twist of a task-space command in ``space`` (unused fields zero)."""
    t = TwistValues([0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    for (f, k), v in zip(TWIST_FIELDS[space], u):
        getattr(t, f)[k] = float(v)
    return t


@dataclass
class Output:
    """What the node publishes after one tick."""

    command: TwistValues
    mode: int
    mode_changed: bool
    goal: int
    distribution: List[float]
    alpha: float


class SharedControlCore:
    """The node's state machine on plain values.

    Parameters (the node's ROS parameters, same names):

    ``robot``: ``"point"`` or ``"mico"``; ``space``: the point robot's
    space; ``goals``: flat list of goal poses (``len(goals)`` a multiple of
    the pose length: 2, 3, 3, 12); ``modes``: the mode set as a flat list
    of zero-based dimensions with ``-1`` separating modes (ROS parameters
    hold no nested lists), e.g. ``[0, -1, 1]`` for ``{[x], [y]}``;
    ``scheme``, ``inference``: as the Python controller; ``user_input``:
    ``"twist"`` or ``"joy"``; ``joy_axes``: the Joy axis of each dimension
    (default 0, 1, ...); ``joy_scale``: the command of a full axis
    deflection (default the interface limit 0.2); ``mode_button``: the Joy
    button that steps to the next mode (``-1``: none); ``joint_names``: the
    MICO's joints in the JointState (default ``joint_1`` .. ``joint_6``).
    """

    def __init__(
        self,
        robot: str = "point",
        space: str = "r2",
        goals: Sequence[float] = (),
        modes: Sequence[int] = (),
        scheme: str = "KL",
        inference: str = "dnf",
        user_input: str = "twist",
        joy_axes: Optional[Sequence[int]] = None,
        joy_scale: float = 0.2,
        mode_button: int = -1,
        joint_names: Optional[Sequence[str]] = None,
        config: Optional[Dict[str, Any]] = None,
    ) -> None:
        if robot not in ("point", "mico"):
            raise ValueError(f"robot must be point or mico, not {robot!r}")
        if user_input not in ("twist", "joy"):
            raise ValueError(f"user_input must be twist or joy, not {user_input!r}")
        self.robot = robot
        self.space = "se3" if robot == "mico" else space
        width = {"r2": 2, "r3": 3, "se2": 3, "se3": 12}.get(self.space)
        if width is None:
            raise ValueError(f"unknown space {space!r}")
        goals = [float(v) for v in goals]
        if not goals or len(goals) % width:
            raise ValueError(
                f"goals must be a non-empty flat list of {width}-number poses"
            )
        goal_rows = [goals[i : i + width] for i in range(0, len(goals), width)]
        mode_lists = split_modes(modes)
        if robot == "mico":
            self.controller = idis.MicoController(
                goal_rows, mode_lists or None, scheme=scheme, config=config
            )
        else:
            self.controller = idis.Controller(
                space, goal_rows, mode_lists, scheme=scheme, inference=inference, config=config
            )
        self.n_dims = self.controller.n_dims
        self.user_input = user_input
        self.joy_axes = list(joy_axes) if joy_axes else list(range(self.n_dims))
        if len(self.joy_axes) != self.n_dims:
            raise ValueError(f"joy_axes must name {self.n_dims} axes")
        self.joy_scale = float(joy_scale)
        self.mode_button = int(mode_button)
        self.joint_names = list(joint_names) if joint_names else list(MICO_JOINTS)
        self._u: List[float] = [0.0] * self.n_dims
        self._state: Optional[List[float]] = None
        self._button_was = False

    # -- inputs ---------------------------------------------------------

    def on_twist(self, linear: Sequence[float], angular: Sequence[float]) -> None:
        """The user's command as a Twist."""
        self._u = command_from_twist(self.space, linear, angular)

    def on_joy(self, axes: Sequence[float], buttons: Sequence[int]) -> None:
        """The user's command as a Joy: each dimension's axis times
        ``joy_scale`` (a missing axis is zero); a press of ``mode_button``
        (its rising edge) is the controller's mode button
        (``request_switch``): the next mode, and the dimensions of the mode
        left count as settled for stall-aware selection."""
        self._u = [
            float(axes[a]) * self.joy_scale if 0 <= a < len(axes) else 0.0
            for a in self.joy_axes
        ]
        if 0 <= self.mode_button < len(buttons):
            pressed = bool(buttons[self.mode_button])
            if pressed and not self._button_was:
                self.controller.request_switch()
            self._button_was = pressed

    def on_pose(self, position: Sequence[float], orientation: Sequence[float]) -> None:
        """The robot's pose (a PoseStamped's position and orientation)."""
        if self.robot != "point":
            raise ValueError("the MICO's state is a JointState, not a pose")
        self._state = pose_vector(self.space, position, orientation)

    def on_joint_state(self, names: Sequence[str], positions: Sequence[float]) -> None:
        """The MICO's joints (a JointState), taken by ``joint_names``."""
        if self.robot != "mico":
            raise ValueError("a point robot's state is a pose, not a JointState")
        index = {n: i for i, n in enumerate(names)}
        missing = [n for n in self.joint_names if n not in index]
        if missing:
            raise ValueError(f"the joint state lacks {missing}")
        self._state = [float(positions[index[n]]) for n in self.joint_names]

    # -- the periodic tick ----------------------------------------------

    @property
    def ready(self) -> bool:
        """Whether a robot state has arrived (no tick before one)."""
        return self._state is not None

    @property
    def user_command(self) -> List[float]:
        """The latest user command, one number per dimension."""
        return list(self._u)

    @property
    def state(self) -> Optional[List[float]]:
        """The latest robot state."""
        return None if self._state is None else list(self._state)

    def step(self) -> Optional[Output]:
        """One tick on the latest command and state; ``None`` until a state
        has arrived. A refused input raises ``ValueError`` and changes
        nothing."""
        if self._state is None:
            return None
        t = self.controller.tick(self._u, self._state)
        return Output(
            command=twist_from_command(self.space, t.command.tolist()),
            mode=int(t.mode),
            mode_changed=bool(t.mode_changed),
            goal=int(t.goal),
            distribution=[float(p) for p in t.distribution],
            alpha=float(t.alpha),
        )


def split_modes(flat: Sequence[int]) -> List[List[int]]:
    """A flat ROS parameter list of dimensions with ``-1`` between modes as
    a list of modes."""
    modes: List[List[int]] = [[]]
    for v in flat:
        v = int(v)
        if v == -1:
            modes.append([])
        else:
            modes[-1].append(v)
    return [m for m in modes if m] if any(modes) else []
