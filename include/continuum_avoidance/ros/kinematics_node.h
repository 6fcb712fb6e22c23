#pragma once
/// \file kinematics_node.h
/// \brief kinematics_node: configuration -> tf frames of the base, every disk and the tip; body markers and the
/// tip trail; the ForwardKinematics service.
///
/// Subscribes `configuration` (Configuration). Publishes tf (world -> base, base -> every disk, base -> tip, all
/// stamped with the configuration's stamp) and `robot_markers` (MarkerArray). Service `forward_kinematics`.
/// Parameters (config/kinematics_node.yaml): robot_file, world_frame, frame_prefix, marker_rate [Hz],
/// trail_length [points], backbone_samples.

#include <ros/ros.h>
#include <tf2_ros/transform_broadcaster.h>

#include <deque>
#include <memory>
#include <string>

#include <continuum_avoidance/Configuration.h>
#include <continuum_avoidance/ForwardKinematics.h>

#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/ros/frames.h"
#include "continuum_avoidance/ros/params.h"
#include "continuum_avoidance/ros/time_jump.h"

namespace continuum_avoidance {

/// \brief Options of kinematics_node.
struct KinematicsNodeOptions {
  std::string robot_file;         ///< robot description file (config/robot.yaml format); required without scenario_file
  std::string scenario_file;      ///< optional: the robot (with the scenario's robot_base) from this scenario
  std::string world_frame;        ///< frame of the robot base pose; required
  std::string frame_prefix = "cr_";  ///< prefix of the robot's tf frames (must match the URDF's)
  double marker_rate = 30.0;      ///< [Hz] maximum rate of the body markers (tf is published for every message)
  int trail_length = 500;         ///< [points] tip trail length (0: no trail)
  int backbone_samples = 60;      ///< points of the backbone line

  /// \brief Reads and validates the options; every problem is recorded in `reader`.
  static KinematicsNodeOptions load(ParamReader& reader);
};

class KinematicsNode {
 public:
  KinematicsNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  /// \brief Loads the parameters and the robot, and starts; false (with the reason logged) on any problem.
  bool init();

 private:
  void onConfiguration(const Configuration::ConstPtr& msg);
  bool onForwardKinematics(ForwardKinematics::Request& req, ForwardKinematics::Response& res);

  ros::NodeHandle nh_, pnh_;
  KinematicsNodeOptions opt_;
  std::shared_ptr<const RobotModel> model_;
  std::unique_ptr<KinematicsData> data_;
  RobotFrameNames names_;
  std::vector<Frame> disks_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_;
  ros::Subscriber sub_;
  ros::Publisher markers_pub_;
  ros::ServiceServer fk_srv_;
  std::deque<Eigen::Vector3d> trail_;
  ros::Time last_markers_;
  ros::Time last_stamp_;
  TimeJumpDetector jump_;
  uint64_t rejected_ = 0;
};

}  // namespace continuum_avoidance
