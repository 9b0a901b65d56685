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

# Work-around for ROS 2 installed from PyPI wheels (as in unicycle_msgs): the message
# wheels' exported *__rosidl_generator_py targets carry include paths of the machine that
# built them, which CMake refuses.  Point them at this machine's Python and NumPy headers.
# Guarded by if(TARGET ...), so a regular ROS 2 install is left untouched.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development NumPy)
foreach(dep builtin_interfaces geometry_msgs std_msgs action_msgs unique_identifier_msgs
        service_msgs)
  if(NOT TARGET ${dep}::${dep}__rosidl_generator_py)
    find_package(${dep} QUIET)
  endif()
  if(TARGET ${dep}::${dep}__rosidl_generator_py)
    get_target_property(_inc ${dep}::${dep}__rosidl_generator_py INTERFACE_INCLUDE_DIRECTORIES)
    set(_broken FALSE)
    foreach(_d IN LISTS _inc)
      if(NOT EXISTS "${_d}")
        set(_broken TRUE)
      endif()
    endforeach()
    if(_broken)
      set_target_properties(${dep}::${dep}__rosidl_generator_py PROPERTIES
        INTERFACE_INCLUDE_DIRECTORIES "${Python3_INCLUDE_DIRS};${Python3_NumPy_INCLUDE_DIRS}")
    endif()
  endif()
endforeach()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TF2Error.msg"
  "msg/TFMessage.msg"
  "srv/FrameGraph.srv"
  "action/LookupTransform.action"
  DEPENDENCIES builtin_interfaces geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
