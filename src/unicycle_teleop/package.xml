<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>unicycle_teleop</name>
  <version>0.1.0</version>
  <description>R/C-style setpoint commanders of the unicycle robot: the scenario player (scenario files: unicycle_scenario), operator inputs.</description>
  <maintainer email="dev@unicycle-robot.org">Unicycle developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>unicycle_model</exec_depend>
  <exec_depend>unicycle_scenario</exec_depend>
  <exec_depend>unicycle_lockstep</exec_depend>
  <exec_depend>unicycle_ros</exec_depend>
  <exec_depend>unicycle_msgs</exec_depend>
  <exec_depend>unicycle_viz</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
