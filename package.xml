<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>wheel_rail_adhesion</name>
  <version>0.1.0</version>
  <description>
    Online estimation of the wheel-rail adhesion coefficient from wheel speed, vehicle speed
    and brake torque: a ROS-free core (friction laws, creep-force models, estimator) with thin
    adapters (ROS 2 node, rosbag2 replay, command line).
  </description>
  <maintainer email="wheel-rail-adhesion@example.com">wheel_rail_adhesion maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- What the package imports: ROS 2 Python and message packages (ros/, launch/), the
       interface package of this repository (interfaces/wheel_rail_adhesion_msgs) and the
       Python libraries with rosdep keys. filterpy, rosbags, tqdm and dask/distributed are
       not rosdep keys on every platform: they come from pip (requirements.txt). -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>wheel_rail_adhesion_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numba</exec_depend>

  <!-- The tests publish rosgraph_msgs/Clock (use_sim_time) and run under pytest. -->
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
