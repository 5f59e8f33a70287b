"""Recording the node's traffic to MCAP without ROS 2.

:class:`McapRecorder` writes what the shared_control node receives and
publishes, tick by tick, as ROS 2 CDR messages in an MCAP file (the format
``ros2 bag`` records), from the message definitions below, with
``mcap-ros2-support``: a run driven through
:class:`~intent_disambiguation_ros.core.SharedControlCore` off ROS 2 can
be replayed or inspected with the ROS 2 tools.
"""

from __future__ import annotations

from typing import Any, Dict, Sequence

VECTOR3 = "float64 x\nfloat64 y\nfloat64 z\n"
SEP = "=" * 80 + "\n"

TWIST = "Vector3 linear\nVector3 angular\n" + SEP + "MSG: geometry_msgs/Vector3\n" + VECTOR3

POSE_STAMPED = (
    "std_msgs/Header header\nPose pose\n"
    + SEP + "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n"
    + SEP + "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
    + SEP + "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n"
    + SEP + "MSG: geometry_msgs/Point\n" + VECTOR3
    + SEP + "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"
)

INT32 = "int32 data\n"
FLOAT64 = "float64 data\n"
FLOAT64_MULTI_ARRAY = (
    "MultiArrayLayout layout\nfloat64[] data\n"
    + SEP + "MSG: std_msgs/MultiArrayLayout\nMultiArrayDimension[] dim\nuint32 data_offset\n"
    + SEP + "MSG: std_msgs/MultiArrayDimension\nstring label\nuint32 size\nuint32 stride\n"
)

# The node's topics and their types.
TOPICS = {
    "user/cmd_vel": ("geometry_msgs/msg/Twist", TWIST),
    "robot/pose": ("geometry_msgs/msg/PoseStamped", POSE_STAMPED),
    "shared_control/cmd_vel": ("geometry_msgs/msg/Twist", TWIST),
    "shared_control/mode": ("std_msgs/msg/Int32", INT32),
    "shared_control/goal_distribution": ("std_msgs/msg/Float64MultiArray", FLOAT64_MULTI_ARRAY),
    "shared_control/alpha": ("std_msgs/msg/Float64", FLOAT64),
}


def twist_dict(linear: Sequence[float], angular: Sequence[float]) -> Dict[str, Any]:
    """A Twist message as the MCAP writer takes it."""
    return {
        "linear": dict(zip("xyz", map(float, linear))),
        "angular": dict(zip("xyz", map(float, angular))),
    }


def pose_dict(
    stamp_ns: int, position: Sequence[float], orientation: Sequence[float]
) -> Dict[str, Any]:
    """A PoseStamped message as the MCAP writer takes it."""
    return {
        "header": {
            "stamp": {"sec": stamp_ns // 1_000_000_000, "nanosec": stamp_ns % 1_000_000_000},
            "frame_id": "world",
        },
        "pose": {
            "position": dict(zip("xyz", map(float, position))),
            "orientation": dict(zip("xyzw", map(float, orientation))),
        },
    }


class McapRecorder:
    """Writes the node's inputs and outputs to an MCAP file."""

    def __init__(self, path: str) -> None:
        from mcap_ros2.writer import Writer  # noqa: PLC0415

        self._file = open(path, "wb")
        self._writer = Writer(self._file)
        self._schemas = {
            topic: self._writer.register_msgdef(name, text)
            for topic, (name, text) in TOPICS.items()
        }

    def write(self, topic: str, message: Dict[str, Any], time_ns: int) -> None:
        """One message on one of :data:`TOPICS` at ``time_ns``."""
        self._writer.write_message(topic, self._schemas[topic], message, time_ns, time_ns)

    def write_tick(self, time_ns: int, user: Any, pose: Any, out: Any) -> None:
        """One tick: the user's Twist and the robot's PoseStamped (as
        dicts) that went in, and the core's :class:`Output` that came out."""
        self.write("user/cmd_vel", user, time_ns)
        self.write("robot/pose", pose, time_ns)
        self.write("shared_control/cmd_vel", twist_dict(out.command.linear, out.command.angular), time_ns)
        self.write("shared_control/mode", {"data": out.mode}, time_ns)
        self.write(
            "shared_control/goal_distribution",
            {"layout": {"dim": [], "data_offset": 0}, "data": list(out.distribution)},
            time_ns,
        )
        self.write("shared_control/alpha", {"data": out.alpha}, time_ns)

    def close(self) -> None:
        """Finishes the file."""
        self._writer.finish()
        self._file.close()

    def __enter__(self) -> "McapRecorder":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
