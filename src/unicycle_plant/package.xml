<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>unicycle_plant</name>
  <version>0.1.0</version>
  <description>Plant and sensor emulator of the autonomous unicycle robot: rigid-body dynamics, tire and turntable stick-slip friction, actuators, sensors (Python core, compiled by mypyc; no ROS dependency).</description>
  <maintainer email="dev@unicycle-robot.org">Unicycle developers</maintainer>
  <license>Apache-2.0</license>
  <build_depend>python3-mypy</build_depend>
  <exec_depend>unicycle_model</exec_depend>
  <exec_depend>unicycle_scenario</exec_depend>
  <exec_depend>unicycle_lockstep</exec_depend>
  <exec_depend>unicycle_ros</exec_depend>
  <exec_depend>unicycle_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
