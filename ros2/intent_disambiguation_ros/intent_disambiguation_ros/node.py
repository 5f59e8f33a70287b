"""The ``shared_control`` node: a thin rclpy shell over
:class:`intent_disambiguation_ros.core.SharedControlCore`.

Subscribes ``user/cmd_vel`` (``geometry_msgs/Twist``) or, with
``user_input: joy``, ``user/joy`` (``sensor_msgs/Joy``); and
``robot/pose`` (``geometry_msgs/PoseStamped``) or, for the MICO,
``robot/joint_states`` (``sensor_msgs/JointState``). At ``rate_hz`` it
ticks the controller on the latest of each and publishes
``shared_control/cmd_vel`` (``geometry_msgs/Twist``, the blended command),
``shared_control/mode`` (``std_msgs/Int32``), ``shared_control/goal_distribution``
(``std_msgs/Float64MultiArray``) and ``shared_control/alpha``
(``std_msgs/Float64``). Parameters: see ``config/shared_control.yaml``.
"""

from __future__ import annotations

import json
from typing import Any, List, Optional

import rclpy
from geometry_msgs.msg import PoseStamped, Twist
from rclpy.node import Node
from sensor_msgs.msg import JointState, Joy
from std_msgs.msg import Float64, Float64MultiArray, Int32

from .core import SharedControlCore


class SharedControlNode(Node):
    """The node; all logic is the core's."""

    def __init__(self) -> None:
        super().__init__("shared_control")
        p = self.declare_parameter
        p("robot", "point")
        p("space", "r2")
        p("goals", [0.5, 0.3, 0.5, -0.3])
        p("modes", [0, -1, 1])
        p("scheme", "KL")
        p("inference", "dnf")
        p("user_input", "twist")
        p("joy_axes", [0])
        p("joy_scale", 0.2)
        p("mode_button", -1)
        p("joint_names", [""])
        p("rate_hz", 10.0)
        p("config_json", "")
        g = lambda name: self.get_parameter(name).value  # noqa: E731
        config_text = g("config_json")
        joy_axes: Optional[List[int]] = [int(a) for a in g("joy_axes")]
        joint_names: Optional[List[str]] = [n for n in g("joint_names") if n]
        self.core = SharedControlCore(
            robot=g("robot"),
            space=g("space"),
            goals=g("goals"),
            modes=g("modes"),
            scheme=g("scheme"),
            inference=g("inference"),
            user_input=g("user_input"),
            joy_axes=joy_axes if g("user_input") == "joy" else None,
            joy_scale=g("joy_scale"),
            mode_button=g("mode_button"),
            joint_names=joint_names or None,
            config=json.loads(config_text) if config_text else None,
        )
        if self.core.user_input == "joy":
            self.create_subscription(Joy, "user/joy", self._on_joy, 10)
        else:
            self.create_subscription(Twist, "user/cmd_vel", self._on_twist, 10)
        if self.core.robot == "mico":
            self.create_subscription(JointState, "robot/joint_states", self._on_joints, 10)
        else:
            self.create_subscription(PoseStamped, "robot/pose", self._on_pose, 10)
        self.pub_cmd = self.create_publisher(Twist, "shared_control/cmd_vel", 10)
        self.pub_mode = self.create_publisher(Int32, "shared_control/mode", 10)
        self.pub_dist = self.create_publisher(
            Float64MultiArray, "shared_control/goal_distribution", 10
        )
        self.pub_alpha = self.create_publisher(Float64, "shared_control/alpha", 10)
        rate = float(g("rate_hz"))
        if not rate > 0.0:
            raise ValueError("rate_hz must be positive")
        self.create_timer(1.0 / rate, self._tick)

    def _on_twist(self, m: Twist) -> None:
        self.core.on_twist(
            (m.linear.x, m.linear.y, m.linear.z), (m.angular.x, m.angular.y, m.angular.z)
        )

    def _on_joy(self, m: Joy) -> None:
        self.core.on_joy(list(m.axes), list(m.buttons))

    def _on_pose(self, m: PoseStamped) -> None:
        q = m.pose.orientation
        p = m.pose.position
        self.core.on_pose((p.x, p.y, p.z), (q.x, q.y, q.z, q.w))

    def _on_joints(self, m: JointState) -> None:
        try:
            self.core.on_joint_state(list(m.name), list(m.position))
        except ValueError as e:
            self.get_logger().warning(str(e))

    def _tick(self) -> None:
        try:
            out = self.core.step()
        except ValueError as e:
            # A refused tick changes nothing; say why and send nothing.
            self.get_logger().warning(f"tick refused: {e}")
            return
        if out is None:
            return
        t = Twist()
        t.linear.x, t.linear.y, t.linear.z = out.command.linear
        t.angular.x, t.angular.y, t.angular.z = out.command.angular
        self.pub_cmd.publish(t)
        self.pub_mode.publish(Int32(data=out.mode))
        self.pub_dist.publish(Float64MultiArray(data=out.distribution))
        self.pub_alpha.publish(Float64(data=out.alpha))


def main(args: Any = None) -> None:
    """Entry point of ``ros2 run intent_disambiguation_ros shared_control``."""
    rclpy.init(args=args)
    node = SharedControlNode()
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()


if __name__ == "__main__":
    main()
