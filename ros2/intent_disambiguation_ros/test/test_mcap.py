"""A whole trial driven by a fake user and world through the node's core,
recorded to MCAP as ROS 2 messages, read back, and checked against a
direct run of the Python controller on the recorded inputs."""

import collections

import pytest

import intent_disambiguation as idis
from intent_disambiguation_ros.core import SharedControlCore
from intent_disambiguation_ros.recording import McapRecorder, pose_dict, twist_dict

mcap_ros2_reader = pytest.importorskip("mcap_ros2.reader")

GOALS = [[0.5, 0.3, 0.1], [0.5, -0.3, 0.2], [-0.4, 0.2, -0.3]]
MODES = [[0], [1], [2]]
INTENDED = 1
PERIOD_NS = 100_000_000


def fake_trial(path, steps=120):
    """The paper's vertex user toward goal 1 in the mode the controller
    asks for, and a world that integrates the published command."""
    core = SharedControlCore(
        space="r3", goals=[v for g in GOALS for v in g], modes=[0, -1, 1, -1, 2],
        scheme="KL", inference="dnf",
    )
    x = [0.0, 0.0, 0.0]
    mode = 0
    n = 0
    with McapRecorder(str(path)) as rec:
        for t in range(steps):
            u = [0.0, 0.0, 0.0]
            for k in MODES[mode]:
                u[k] = 0.2 if GOALS[INTENDED][k] - x[k] >= 0 else -0.2
            user, pose = twist_dict(u, (0, 0, 0)), pose_dict(t * PERIOD_NS, x, (0, 0, 0, 1))
            core.on_twist(u, (0.0, 0.0, 0.0))
            core.on_pose(x, (0.0, 0.0, 0.0, 1.0))
            out = core.step()
            rec.write_tick(t * PERIOD_NS, user, pose, out)
            mode = out.mode
            x = idis.point_step("r3", x, out.command.linear, 0.1).tolist()
            n += 1
            if all(abs(GOALS[INTENDED][k] - x[k]) <= 0.02 for k in range(3)):
                break
    return n


def test_recorded_trial_equals_a_direct_run_of_the_binding(tmp_path):
    path = tmp_path / "trial.mcap"
    n = fake_trial(path)
    by_time = collections.defaultdict(dict)
    for m in mcap_ros2_reader.read_ros2_messages(str(path)):
        by_time[m.log_time_ns][m.channel.topic] = m.ros_msg
    assert len(by_time) == n and n > 10
    direct = idis.Controller("r3", GOALS, MODES, scheme="KL", inference="dnf")
    reached = False
    for t in sorted(by_time):
        msgs = by_time[t]
        u = msgs["user/cmd_vel"].linear
        p = msgs["robot/pose"].pose.position
        got = direct.tick([u.x, u.y, u.z], [p.x, p.y, p.z])
        cmd = msgs["shared_control/cmd_vel"]
        # Published command, mode, distribution and alpha: the same bits.
        assert [cmd.linear.x, cmd.linear.y, cmd.linear.z] == got.command.tolist()
        assert [cmd.angular.x, cmd.angular.y, cmd.angular.z] == [0.0, 0.0, 0.0]
        assert msgs["shared_control/mode"].data == got.mode
        assert list(msgs["shared_control/goal_distribution"].data) == got.distribution.tolist()
        assert msgs["shared_control/alpha"].data == got.alpha
        reached = got.goal == INTENDED
    assert reached, "by the end the controller predicts the user's goal"
