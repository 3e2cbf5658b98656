<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>mocap_bridge</name>
  <version>0.1.0</version>
  <description>Motion-capture files (BVH, ASF/AMC, C3D) and recorded bags in, human skeleton URDF and JointState out.</description>
  <maintainer email="maintainers@puppeteer.invalid">Puppeteer maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>puppet_graph</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- Not in rosdep's base keys: installed from PyPI at the versions in requirements.txt. -->
  <exec_depend>python3-ezc3d-pip</exec_depend>
  <exec_depend>python3-mcap-pip</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pinocchio</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>domain_coordinator</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
