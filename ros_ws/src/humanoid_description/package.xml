<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>humanoid_description</name>
  <version>0.1.0</version>
  <description>The robots the graph drives, as data: the Sarcos DB URDF, its YAML (gains, lag, acceleration limits) and the limits every stage uses; MuJoCo and Pinocchio models only on request.</description>
  <maintainer email="maintainers@puppeteer.invalid">Puppeteer maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>puppet_graph</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- models.py only: -->
  <exec_depend>python3-pinocchio</exec_depend>
  <!-- Not in rosdep's base keys: installed from PyPI (mujoco-core) at the version in
       requirements.txt. -->
  <exec_depend>python3-mujoco-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
