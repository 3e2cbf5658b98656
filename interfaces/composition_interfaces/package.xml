<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>composition_interfaces</name>
  <version>2.0.2</version>
  <description>
    The three services of ROS 2's composition_interfaces (ListNodes, LoadNode, UnloadNode), for a
    venv whose ROS 2 Jazzy comes from PyPI wheels: launch_ros imports them. Built by the
    Makefile where launch_ros is installed; a full ROS 2 install has the real package.
  </description>
  <maintainer email="puppet@example.org">puppet graph maintainers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>rcl_interfaces</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
