"""End to end through ROS 2: the shared_control node and a fake user and
world node in a network namespace of their own (``unshare -n``, loopback
only, ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``). Skipped where rclpy
cannot be imported (it is not on the Python package index, so not in the
test virtualenv; a ROS 2 Humble or Jazzy installation has it)."""

import json
import os
import shutil
import subprocess
import sys
import textwrap

import pytest

pytest.importorskip(
    "rclpy",
    reason="rclpy is not importable here: it comes with a ROS 2 installation "
    "(Humble, Jazzy), not from the Python package index",
)

GOALS = [0.5, 0.3, 0.5, -0.3]
TICKS = 5

SCRIPT = textwrap.dedent(
    """
    import json, sys, time
    import rclpy
    from rclpy.executors import MultiThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from geometry_msgs.msg import PoseStamped, Twist
    from std_msgs.msg import Float64
    from intent_disambiguation_ros.node import SharedControlNode

    rclpy.init(parameter_overrides=[
        Parameter("goals", value=%(goals)r),
        Parameter("modes", value=[0, -1, 1]),
        Parameter("rate_hz", value=2.0),
    ])

    class Fake(Node):
        # The user pushes +x, the robot stays at the origin; every output
        # is recorded.
        def __init__(self):
            super().__init__("fake_user_and_world")
            self.cmd = self.create_publisher(Twist, "user/cmd_vel", 10)
            self.pose = self.create_publisher(PoseStamped, "robot/pose", 10)
            self.out = []
            self.alpha = []
            self.create_subscription(Twist, "shared_control/cmd_vel", self.on_cmd, 10)
            self.create_subscription(Float64, "shared_control/alpha", lambda m: self.alpha.append(m.data), 10)
            self.create_timer(0.02, self.publish)
        def publish(self):
            t = Twist(); t.linear.x = 0.2
            self.cmd.publish(t)
            p = PoseStamped(); p.pose.orientation.w = 1.0
            self.pose.publish(p)
        def on_cmd(self, m):
            self.out.append([m.linear.x, m.linear.y])

    fake = Fake()
    node = SharedControlNode()
    ex = MultiThreadedExecutor()
    ex.add_node(fake); ex.add_node(node)
    deadline = time.time() + 30
    while len(fake.out) < %(ticks)d and time.time() < deadline:
        ex.spin_once(timeout_sec=0.1)
    print(json.dumps({"out": fake.out[:%(ticks)d], "alpha": fake.alpha[:%(ticks)d]}))
    rclpy.shutdown()
    """
) % {"goals": GOALS, "ticks": TICKS}


def test_node_publishes_the_controllers_ticks():
    if shutil.which("unshare") is None:
        pytest.skip("unshare is not installed")
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    cmd = ["unshare", "-n", "sh", "-c", 'ip link set lo up 2>/dev/null; exec "$0" -c "$1"',
           sys.executable, SCRIPT]
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout.strip().splitlines()[-1])
    assert len(got["out"]) == TICKS, "the node ticked at its rate"
    import intent_disambiguation as idis

    direct = idis.Controller("r2", [GOALS[:2], GOALS[2:]], [[0], [1]])
    for k in range(TICKS):
        t = direct.tick([0.2, 0.0], [0.0, 0.0])
        assert got["out"][k] == t.command.tolist(), k
        assert got["alpha"][k] == t.alpha, k
