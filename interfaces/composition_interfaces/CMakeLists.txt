cmake_minimum_required(VERSION 3.20)
project(composition_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(rcl_interfaces REQUIRED)

include(${CMAKE_CURRENT_SOURCE_DIR}/../pypi_wheel_targets.cmake)
fix_pypi_wheel_targets(rcl_interfaces builtin_interfaces service_msgs)

rosidl_generate_interfaces(${PROJECT_NAME}
  "srv/ListNodes.srv" "srv/LoadNode.srv" "srv/UnloadNode.srv"
  DEPENDENCIES rcl_interfaces)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
