cmake_minimum_required(VERSION 3.16)
project(tf2_msgs)

# The interfaces of ROS 2 Jazzy's tf2_msgs 0.36.4 (github.com/ros2/geometry2, branch jazzy,
# tf2_msgs/), built here because the PyPI ROS wheels do not ship the package.  The .msg,
# .srv and .action files are upstream's, byte for byte, so the generated types and their
# RIHS01 type hashes are upstream's (test/test_tf2_msgs.py checks the hash).

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)

# the PyPI wheels' include-path work-around (cmake/ros_wheels_include_dirs.cmake: it
# changes only include paths that do not exist, so a regular ROS 2 install is untouched)
include(${CMAKE_CURRENT_SOURCE_DIR}/../../cmake/ros_wheels_include_dirs.cmake OPTIONAL
        RESULT_VARIABLE _ros_wheels)
if(_ros_wheels)
  ros_wheels_fix_include_dirs(builtin_interfaces geometry_msgs std_msgs action_msgs
                              unique_identifier_msgs service_msgs)
endif()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TF2Error.msg"
  "msg/TFMessage.msg"
  "srv/FrameGraph.srv"
  "action/LookupTransform.action"
  DEPENDENCIES builtin_interfaces geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
