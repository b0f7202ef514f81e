<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>orbit_gnc_core</name>
  <version>0.1.0</version>
  <description>ROS-free GNC core of orbit_gnc: orbital and attitude dynamics, Hill/LVLH frames, CW model, MPC (OSQP), LQR, PD, PSO tuning and metrics.</description>
  <maintainer email="dev@orbit-gnc.invalid">orbit_gnc developers</maintainer>
  <license>Apache-2.0</license>

  <!-- every third-party module of setup.py's install_requires (checked by test/test_dependencies.py) -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <!-- pip-only: osqp, highspy, dask, distributed, llvmlite (numba's compiler, used directly by control/mpc_fused.py) (no rosdep key; pip install -r requirements.txt) -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
