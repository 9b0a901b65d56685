<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>unicycle_sim</name>
  <version>0.1.0</version>
  <description>The unicycle robot without DDS: the in-process runner of the cores (one scenario run as a command), runs from a bag, redrive, rerun and sweeps; no rclpy.</description>
  <maintainer email="dev@unicycle-robot.org">Unicycle developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>unicycle_model</exec_depend>
  <exec_depend>unicycle_scenario</exec_depend>
  <exec_depend>unicycle_lockstep</exec_depend>
  <exec_depend>unicycle_plant</exec_depend>
  <exec_depend>unicycle_control</exec_depend>
  <exec_depend>unicycle_friction</exec_depend>
  <exec_depend>unicycle_bag</exec_depend>
  <exec_depend>unicycle_teleop</exec_depend>
  <exec_depend>unicycle_viz</exec_depend>
  <exec_depend>unicycle_analysis</exec_depend>
  <exec_depend>unicycle_bringup</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
