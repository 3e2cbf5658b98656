<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>puppet_bringup</name>
  <version>0.1.0</version>
  <description>The puppeteering graph brought up and assessed: the graph as data, a launch file for it and for each node, run_trials (every trial played, recorded and learned from), the offline chain (learn) and the report of a recorded run (the paper's assessment and figures).</description>
  <maintainer email="maintainers@puppeteer.invalid">Puppeteer maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pinocchio</exec_depend>
  <exec_depend>humanoid_description</exec_depend>
  <exec_depend>db_sim_robot</exec_depend>
  <exec_depend>limit_filters</exec_depend>
  <exec_depend>mocap_bridge</exec_depend>
  <exec_depend>puppet_graph</exec_depend>
  <exec_depend>retarget_core</exec_depend>
  <exec_depend>tracking_learner</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-mujoco-pip</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-opengl</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
