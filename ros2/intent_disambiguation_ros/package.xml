<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>intent_disambiguation_ros</name>
  <version>0.1.0</version>
  <description>Shared control with information-theoretic intent disambiguation: a node that blends the user's command with the autonomy's and chooses the control mode, over the intent_disambiguation Python package.</description>
  <maintainer email="maintainers@example.invalid">Intent disambiguation contributors</maintainer>
  <license>MIT OR Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <!-- The intent_disambiguation wheel (python/ in this repository) has no
       rosdep key; install it with pip into the environment ROS 2 uses. -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
