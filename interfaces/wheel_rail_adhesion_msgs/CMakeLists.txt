# wheel_rail_adhesion_msgs: the typed output messages of wheel_rail_adhesion.
#
# Builds the same way in a ROS 2 Jazzy workspace (colcon) and from the ros-jazzy-* wheels of
# PyPI inside a venv (the Makefile's `msgs` stamp: cmake with AMENT_PREFIX_PATH and
# CMAKE_INSTALL_PREFIX set to the venv, so the messages import with no environment set-up).
# What the wheels need beyond their own dependency lists is pinned in requirements.txt; the
# one fix the wheels need in CMake itself is marked below.
cmake_minimum_required(VERSION 3.16)
project(wheel_rail_adhesion_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/AdhesionEstimate.msg"
  DEPENDENCIES std_msgs
)

# Fix for the PyPI wheels (does nothing on an apt/rosdep install): the imported
# <pkg>::<pkg>__rosidl_generator_py targets of the message packages we depend on (std_msgs,
# builtin_interfaces) list the Python and NumPy include directories of the machine the wheels
# were built on (/opt/python/cp311-cp311/...), which do not exist here, and CMake refuses to
# generate with a missing include directory of an imported target. Drop the missing ones and
# use this Python's (found by rosidl_generator_py's find_package(Python3 ... NumPy)).
get_property(_imported_targets DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(_target IN LISTS _imported_targets)
  if(NOT _target MATCHES "__rosidl_generator_py$")
    continue()
  endif()
  get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
  if(NOT _dirs)
    continue()
  endif()
  set(_existing "")
  set(_missing FALSE)
  foreach(_dir IN LISTS _dirs)
    if(EXISTS "${_dir}")
      list(APPEND _existing "${_dir}")
    else()
      set(_missing TRUE)
    endif()
  endforeach()
  if(_missing)
    list(APPEND _existing ${Python3_INCLUDE_DIRS} ${Python3_NumPy_INCLUDE_DIRS})
    list(REMOVE_DUPLICATES _existing)
    set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_existing}")
    message(STATUS "${_target}: missing include directories replaced by ${_existing}")
  endif()
endforeach()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
