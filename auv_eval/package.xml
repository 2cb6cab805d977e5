<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_eval</name>
  <version>0.1.0</version>
  <description>Experiment runner, rosbag2 recorder and offline evaluation (RMS tables, figures) for the auv-mrafc suite.</description>
  <maintainer email="maintainers@auv-mrafc.invalid">auv-mrafc maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>auv_msgs_py</exec_depend>
  <exec_depend>auv_sim</exec_depend>
  <exec_depend>auv_guidance</exec_depend>
  <exec_depend>auv_control</exec_depend>
  <depend>rclpy</depend>
  <exec_depend>std_msgs</exec_depend>  <!-- the controller's record bundle (std_msgs/UInt8MultiArray) -->
  <!-- launch/*.launch.py (ros2 launch) -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ros2launch</exec_depend>

  <!-- Python requirements of setup.py (install_requires) as rosdep keys of ros/rosdistro
       rosdep/python.yaml (checked at commit 8468e88, 2026-08-22); tests/packaging/test_dependencies.py
       keeps the two lists in step. Pinned versions: requirements.txt. -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <!-- mcap: no rosdep key exists (none in rosdep/python.yaml or base.yaml; mcap-ros2-support is
       another package). Install it with pip (requirements.txt pins it): it only salvages bags whose
       writer was killed. -->
  <!-- foxglove-sdk (optional extra auv_eval[live], the live view of auv-experiment run - -live): no
       rosdep key; pip install 'foxglove-sdk==0.30.3'. -->
  <!-- dask: no rosdep key exists (none for dask or distributed in rosdep/python.yaml or base.yaml at
       commit 8468e88). Install it with pip (requirements.txt pins dask and distributed): only
       a sweep on a dask scheduler (local or an address) imports it. -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
