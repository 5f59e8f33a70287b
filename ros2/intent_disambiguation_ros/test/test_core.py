"""The node's logic on plain values (no rclpy): message conversions, the
Joy mode button, the JointState order, and ticks equal to the Python
controller's on the same inputs."""

import math

import numpy as np
import pytest

import intent_disambiguation as idis
from intent_disambiguation_ros.core import (
    SharedControlCore,
    command_from_twist,
    pose_vector,
    quaternion_to_matrix,
    split_modes,
    twist_from_command,
    yaw_of,
)

GOALS_R2 = [0.5, 0.3, 0.5, -0.3]


def test_twist_fields_map_to_task_space_dimensions_and_back():
    lin, ang = (1.0, 2.0, 3.0), (4.0, 5.0, 6.0)
    assert command_from_twist("r2", lin, ang) == [1.0, 2.0]
    assert command_from_twist("r3", lin, ang) == [1.0, 2.0, 3.0]
    assert command_from_twist("se2", lin, ang) == [1.0, 2.0, 6.0]
    assert command_from_twist("se3", lin, ang) == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    t = twist_from_command("se2", [1.0, 2.0, 6.0])
    assert t.linear == [1.0, 2.0, 0.0] and t.angular == [0.0, 0.0, 6.0]


def test_quaternions_become_headings_and_rotation_matrices():
    # A rotation of 90 degrees about z: yaw pi/2, x axis onto y.
    s = math.sqrt(0.5)
    assert yaw_of(0.0, 0.0, s, s) == pytest.approx(math.pi / 2)
    r = np.array(quaternion_to_matrix(0.0, 0.0, s, s))
    assert np.allclose(r @ [1, 0, 0], [0, 1, 0])
    assert pose_vector("se2", (1, 2, 3), (0, 0, s, s)) == pytest.approx([1, 2, math.pi / 2])
    v = pose_vector("se3", (1, 2, 3), (0, 0, 0, 1))
    assert v == [1, 2, 3, 1, 0, 0, 0, 1, 0, 0, 0, 1]
    with pytest.raises(ValueError, match="quaternion"):
        quaternion_to_matrix(0, 0, 0, 0)


def test_modes_parameter_splits_on_minus_one():
    assert split_modes([0, -1, 1]) == [[0], [1]]
    assert split_modes([0, 1, -1, 2]) == [[0, 1], [2]]
    assert split_modes([]) == []


def test_step_ticks_the_python_controller_on_the_latest_inputs():
    # The core's tick on (latest command, latest pose) is exactly the
    # Python controller's tick on the same numbers.
    core = SharedControlCore(space="r2", goals=GOALS_R2, modes=[0, -1, 1])
    direct = idis.Controller("r2", [[0.5, 0.3], [0.5, -0.3]], [[0], [1]])
    assert core.step() is None, "no tick before a robot state"
    x = [0.0, 0.0]
    for i in range(30):
        core.on_twist((0.2, 0.2 if i % 3 else -0.2, 0.0), (0.0, 0.0, 0.0))
        core.on_pose((x[0], x[1], 0.0), (0.0, 0.0, 0.0, 1.0))
        out = core.step()
        t = direct.tick(core.user_command, x)
        assert out.command.linear[:2] == t.command.tolist()
        assert out.mode == t.mode and out.alpha == t.alpha
        assert out.distribution == t.distribution.tolist()
        x = idis.point_step("r2", x, t.command, 0.1).tolist()


def test_joy_axes_scale_and_the_mode_button_steps_once_per_press():
    core = SharedControlCore(
        space="r2", goals=GOALS_R2, modes=[0, -1, 1], user_input="joy",
        joy_axes=[1, 0], joy_scale=0.2, mode_button=2,
    )
    core.on_joy([0.5, -1.0], [0, 0, 0])
    assert core.user_command == [-0.2, 0.1]
    assert core.controller.mode == 0
    core.on_joy([0.0, 0.0], [0, 0, 1])
    assert core.controller.mode == 1
    core.on_joy([0.0, 0.0], [0, 0, 1])  # held: no second step
    assert core.controller.mode == 1
    core.on_joy([0.0, 0.0], [0, 0, 0])
    core.on_joy([0.0, 0.0], [0, 0, 1])
    assert core.controller.mode == 0, "wraps to the first mode"


def test_mico_joint_state_is_read_by_name():
    home = np.radians([275.0, 167.0, 57.0, 241.0, 83.0, 75.0])
    p, r = idis.mico_forward(home)
    goals = list(p + [0.1, 0, 0]) + list(r.reshape(-1)) + list(p - [0.1, 0, 0]) + list(r.reshape(-1))
    core = SharedControlCore(robot="mico", goals=goals)
    names = [f"joint_{i}" for i in range(6, 0, -1)]
    core.on_joint_state(names, list(home[::-1]))
    assert core.state == list(home)
    core.on_twist((0.1, 0, 0), (0, 0, 0))
    out = core.step()
    assert len(out.distribution) == 2
    with pytest.raises(ValueError, match="lacks"):
        core.on_joint_state(names[:5], list(home[:5]))
    with pytest.raises(ValueError, match="JointState"):
        core.on_pose((0, 0, 0), (0, 0, 0, 1))


def test_bad_parameters_and_inputs_raise_value_error():
    with pytest.raises(ValueError, match="robot"):
        SharedControlCore(robot="drone", goals=GOALS_R2, modes=[0, -1, 1])
    with pytest.raises(ValueError, match="goals"):
        SharedControlCore(space="r2", goals=[0.5, 0.3, 0.5], modes=[0, -1, 1])
    with pytest.raises(ValueError, match="joy_axes"):
        SharedControlCore(space="r2", goals=GOALS_R2, modes=[0, -1, 1], user_input="joy", joy_axes=[0])
    core = SharedControlCore(space="r2", goals=GOALS_R2, modes=[0, -1, 1])
    core.on_pose((math.nan, 0, 0), (0, 0, 0, 1))
    with pytest.raises(ValueError, match="NaN"):
        core.step()
