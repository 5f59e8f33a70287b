"""ROS 2 shared control over the intent_disambiguation package.

:mod:`.core` holds the logic on plain values (tested without ROS 2);
:mod:`.node` is the rclpy node.
"""
