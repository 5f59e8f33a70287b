"""Launches the shared_control node with the package's parameter file (or
``params_file:=...``)."""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    default = os.path.join(
        get_package_share_directory("intent_disambiguation_ros"),
        "config",
        "shared_control.yaml",
    )
    params = LaunchConfiguration("params_file")
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                "params_file",
                default_value=default,
                description="YAML file of the shared_control node's parameters",
            ),
            Node(
                package="intent_disambiguation_ros",
                executable="shared_control",
                name="shared_control",
                parameters=[params],
                output="screen",
            ),
        ]
    )
