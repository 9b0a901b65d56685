<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>unicycle_viz</name>
  <version>0.1.0</version>
  <description>The unicycle robot seen: its URDF from the parameters, tf frames (REP 105) from the emulator's truth, dead reckoning from the sensors, markers of the floor, path, setpoint, pushes and falls.</description>
  <maintainer email="dev@unicycle-robot.org">Unicycle developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>unicycle_model</exec_depend>
  <exec_depend>unicycle_scenario</exec_depend>
  <exec_depend>unicycle_lockstep</exec_depend>
  <exec_depend>unicycle_ros</exec_depend>
  <exec_depend>unicycle_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
