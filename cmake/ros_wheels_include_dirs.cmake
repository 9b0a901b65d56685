# Work-around for ROS 2 installed from PyPI wheels (interface packages of this workspace):
# the message wheels' exported <dep>::<dep>__rosidl_generator_py targets carry include
# paths of the machine that built them, which CMake refuses.  Point them at this machine's
# Python and NumPy headers.  Guarded by if(TARGET ...) and by the paths' absence, so a
# regular ROS 2 install is left untouched.
#
#   include(${CMAKE_CURRENT_SOURCE_DIR}/../../cmake/ros_wheels_include_dirs.cmake)
#   ros_wheels_fix_include_dirs(std_msgs builtin_interfaces ...)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development NumPy)

function(ros_wheels_fix_include_dirs)
  foreach(dep IN LISTS ARGN)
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
endfunction()
