<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.36.0</version>
  <description>
    tf2_msgs/msg/TFMessage alone, for a venv whose ROS 2 Jazzy comes from PyPI wheels (which
    have no tf2_msgs): the wire type /tf and /tf_static carry, the same definition (and so the
    same type hash) as ROS 2's tf2_msgs 0.36. Built by the Makefile; a full ROS 2 install has
    the real package, and ros_ws does not build this one.
  </description>
  <maintainer email="puppet@example.org">puppet graph maintainers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>geometry_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
