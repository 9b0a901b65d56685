cmake_minimum_required(VERSION 3.16)
project(unicycle_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

# Work-around for ROS 2 installed from PyPI wheels (see ENVIRONMENT.md): the message
# wheels' exported *__rosidl_generator_py targets carry include paths of the machine that
# built them, which CMake refuses.  Point them at this machine's Python and NumPy headers.
# Guarded by if(TARGET ...), so a regular ROS 2 install is left untouched.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development NumPy)
foreach(dep std_msgs builtin_interfaces)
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
  "msg/Setpoint.msg"
  "msg/TorqueCommand.msg"
  "msg/FrictionState.msg"
  "msg/PlantTruth.msg"
  "msg/CommanderStatus.msg"
  DEPENDENCIES std_msgs builtin_interfaces
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
