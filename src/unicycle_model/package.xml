<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>unicycle_model</name>
  <version>0.1.0</version>
  <description>Physical parameters, sign conventions and linear models of the autonomous unicycle robot (no ROS dependency).</description>
  <maintainer email="dev@unicycle-robot.org">Unicycle developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-pydantic</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <!-- regenerating/checking the generated models (*_derive.py) only; not at run time -->
  <test_depend>python3-sympy</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
