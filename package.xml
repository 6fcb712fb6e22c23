<?xml version="1.0"?>
<package format="3">
  <name>continuum_avoidance</name>
  <version>0.1.0</version>
  <description>
    Whole-body obstacle avoidance for cable-driven continuum robots: PCC kinematics with analytic Jacobians,
    GJK signed distance between the bent body and convex obstacles, an NLopt SLSQP tip tracker with clearance,
    limit, step and speed constraints, an IMU attitude controller and a tendon-motor link, with ROS 1 nodes,
    launch files, rviz visualisation and rostest suites. The core library is ROS-free.
  </description>
  <maintainer email="dev@continuum-avoidance.invalid">continuum_avoidance developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <!-- ROS-free core -->
  <depend>eigen</depend>
  <depend>libccd-dev</depend>
  <depend>nlopt</depend>
  <depend>yaml-cpp</depend>

  <!-- ROS layer and nodes -->
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>interactive_markers</depend>
  <depend>urdf</depend>
  <depend>urdfdom</depend>
  <depend>rosbag</depend>
  <depend>std_srvs</depend>
  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <!-- tests and benchmarks -->
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>libfcl-dev</test_depend>
  <test_depend>benchmark</test_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>imagemagick</test_depend>
</package>
