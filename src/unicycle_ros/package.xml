<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>unicycle_ros</name>
  <version>0.1.0</version>
  <description>ROS 2 glue shared by the unicycle node wrappers: the graph node (diagnostics, readiness, signals), the sensor step node, the time master's rclpy side, parameter declaration from the model's parameter sets, QoS, message conversion. The lockstep logic itself is unicycle_lockstep.</description>
  <maintainer email="dev@unicycle-robot.org">Unicycle developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>unicycle_model</exec_depend>
  <exec_depend>unicycle_scenario</exec_depend>
  <exec_depend>unicycle_lockstep</exec_depend>
  <exec_depend>unicycle_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
