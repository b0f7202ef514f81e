<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>orbit_gnc</name>
  <version>0.1.0</version>
  <description>ROS 2 node graph of orbit_gnc: orbit_sim_node (plant), orbit_mpc_node (MPC/LQR/PD), attitude_pd_node, mcap_recorder_node, and the orbit-gnc command line (launch, topic/node/param inspection, bag tools, experiments).</description>
  <maintainer email="dev@orbit-gnc.invalid">orbit_gnc developers</maintainer>
  <license>Apache-2.0</license>

  <!-- every third-party module of setup.py's install_requires (checked by orbit_gnc_core's
       test/test_dependencies.py) -->
  <exec_depend>orbit_gnc_core</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <!-- pip-only: mcap, foxglove-sdk (no rosdep key; pip install -r requirements.txt) -->
  <!-- pip-only: plotly (orbit-gnc report inlines the plotly.js of the pinned wheel) -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
