<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>db_sim_robot</name>
  <version>0.1.0</version>
  <description>MuJoCo simulation of the Sarcos DB humanoid upper body: PD servo plus feedforward torque.</description>
  <maintainer email="maintainers@puppeteer.invalid">Puppeteer maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pinocchio</exec_depend>
  <!-- Not in rosdep's base keys: installed from PyPI (mujoco-core) at the version in
       requirements.txt. -->
  <exec_depend>python3-mujoco-pip</exec_depend>
  <exec_depend>humanoid_description</exec_depend>
  <exec_depend>puppet_graph</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
