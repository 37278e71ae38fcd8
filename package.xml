<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>fc_monitor</name>
  <version>0.1.0</version>
  <description>Onboard resonance monitor for floating cranes: natural frequencies and modes of the
    barge + wire + load system (OMAE2011-49303) against the wave spectrum, with alerts,
    diagnostics and an MCAP decision log.</description>
  <maintainer email="maintainers@fc-monitor.invalid">fc_monitor maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every package fc_monitor imports at run time, by its rosdep key (the ROS packages of
       ros/rosdistro jazzy/distribution.yaml, the Python ones of rosdep/python.yaml);
       test/test_package.py compares this list with the code's imports. The optional extras
       of setup.py (capytaine and xarray for hydro, mujoco for verify, dask and distributed
       for the replay on a Dask cluster, foxglove-sdk for view, wavespectra and netCDF4 for
       spectra) are not here: only those commands import them. -->
  <depend>rclpy</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- PIL: Pillow, the PNG metadata of the pictures (matplotlib needs it too) -->
  <exec_depend>python3-pil</exec_depend>
  <!-- mcap_ros2: the decision log's ROS 2 MCAP reader and writer (rosdep installs it with
       pip). It brings the Python packages that have no rosdep key of their own: mcap (the
       MCAP format), and the chunk compressions zstandard and lz4, which mcap requires. -->
  <exec_depend>mcap-ros2-support</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
