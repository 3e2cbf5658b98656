<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>limit_filters</name>
  <version>0.1.0</version>
  <description>Joint-limit scaling and the forward/backward velocity limiter, offline and streaming with a lookahead buffer.</description>
  <maintainer email="maintainers@puppeteer.invalid">Puppeteer maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- The core: numpy; robot limits, k_s and chains from the DB description package. -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>humanoid_description</exec_depend>
  <exec_depend>mocap_bridge</exec_depend>
  <exec_depend>puppet_graph</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <!-- Test input until the retargeter lands: HDM05 human joint angles (sample_input.py). -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
