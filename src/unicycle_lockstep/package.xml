<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>unicycle_lockstep</name>
  <version>0.1.0</version>
  <description>The lockstep protocol of the node graph without ROS: stamps read from serialized messages, the stamp gate and command slots, the deadline loop, start-up readiness, the time master's state machine and the graph-wide node parameters; the ROS glue of unicycle_ros drives them.</description>
  <maintainer email="dev@unicycle-robot.org">Unicycle developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>unicycle_model</exec_depend>
  <exec_depend>unicycle_scenario</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
