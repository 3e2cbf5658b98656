cmake_minimum_required(VERSION 3.20)
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)

# The PyPI wheels' generated-Python targets list the include folders of the machine they were
# built on (/opt/python/cp311-cp311/..., ENVIRONMENT.md "Interface packages"), and CMake stops
# on a missing path: point them at this venv's Python and numpy headers.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
foreach(_pkg geometry_msgs std_msgs builtin_interfaces)
  set(_target ${_pkg}::${_pkg}__rosidl_generator_py)
  if(TARGET ${_target})
    set_target_properties(${_target} PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${Python3_INCLUDE_DIRS};${Python3_NumPy_INCLUDE_DIRS}")
  endif()
endforeach()

rosidl_generate_interfaces(${PROJECT_NAME} "msg/TFMessage.msg" DEPENDENCIES geometry_msgs)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
