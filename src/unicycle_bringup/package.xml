<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>unicycle_bringup</name>
  <version>0.1.0</version>
  <description>Bring-up of the unicycle robot graph: the launch file, the installed config, the graph runner and its commands (run, teleop), and the start-up parameter check. The node packages are exec dependencies: the launch file and the runner start their executables.</description>
  <maintainer email="dev@unicycle-robot.org">Unicycle developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>unicycle_model</exec_depend>
  <exec_depend>unicycle_scenario</exec_depend>
  <exec_depend>unicycle_lockstep</exec_depend>
  <exec_depend>unicycle_bag</exec_depend>
  <exec_depend>unicycle_viz</exec_depend>
  <exec_depend>unicycle_analysis</exec_depend>
  <exec_depend>unicycle_msgs</exec_depend>
  <exec_depend>unicycle_plant</exec_depend>
  <exec_depend>unicycle_control</exec_depend>
  <exec_depend>unicycle_friction</exec_depend>
  <exec_depend>unicycle_teleop</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
