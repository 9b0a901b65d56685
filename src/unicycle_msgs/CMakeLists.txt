cmake_minimum_required(VERSION 3.16)
project(unicycle_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

# the PyPI wheels' include-path work-around (cmake/ros_wheels_include_dirs.cmake: it
# changes only include paths that do not exist, so a regular ROS 2 install is untouched)
include(${CMAKE_CURRENT_SOURCE_DIR}/../../cmake/ros_wheels_include_dirs.cmake OPTIONAL
        RESULT_VARIABLE _ros_wheels)
if(_ros_wheels)
  ros_wheels_fix_include_dirs(std_msgs builtin_interfaces)
endif()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Setpoint.msg"
  "msg/TorqueCommand.msg"
  "msg/FrictionState.msg"
  "msg/PlantTruth.msg"
  "msg/CommanderStatus.msg"
  DEPENDENCIES std_msgs builtin_interfaces
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
