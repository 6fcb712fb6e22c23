#pragma once
/// \file distance_node.h
/// \brief distance_node: configuration + obstacles -> ClearanceArray (every body-piece / obstacle-part pair) and
/// witness-line markers coloured by distance; the ComputeDistance service.
///
/// Subscribes `configuration` (Configuration) and `obstacles` (ObstacleArray). For each configuration (at most
/// `max_rate` Hz) with obstacles no older than `obstacle_timeout`, publishes `clearances` (ClearanceArray, stamped
/// with the configuration's stamp, obstacles advanced to it) and `clearance_markers` (MarkerArray). An invalid
/// obstacle array is rejected as a whole and counted (the previous one ages out).

#include <ros/ros.h>

#include <memory>
#include <string>
#include <vector>

#include <continuum_avoidance/ClearanceArray.h>
#include <continuum_avoidance/ComputeDistance.h>
#include <continuum_avoidance/Configuration.h>
#include <continuum_avoidance/ObstacleArray.h>

#include "continuum_avoidance/core/distance.h"
#include "continuum_avoidance/ros/params.h"
#include "continuum_avoidance/ros/time_jump.h"

namespace continuum_avoidance {

struct DistanceNodeOptions {
  std::string robot_file;         ///< required without scenario_file
  std::string scenario_file;      ///< optional: the robot (with the scenario's robot_base) from this scenario
  std::string world_frame;        ///< required
  double safety_margin = 0.005;   ///< [m] for the colours of the witness lines only; required
  double obstacle_timeout = 0.5;  ///< [s] obstacles older than this are not used; required
  double max_rate = 100.0;        ///< [Hz] at most this many clearance arrays per second
  DistanceOptions distance;       ///< pieces_per_segment, broad_phase_cutoff [m], warm_start (node default: false)

  static DistanceNodeOptions load(ParamReader& reader);
};

class DistanceNode {
 public:
  DistanceNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  bool init();

 private:
  void onConfiguration(const Configuration::ConstPtr& msg);
  void onObstacles(const ObstacleArray::ConstPtr& msg);
  bool onComputeDistance(ComputeDistance::Request& req, ComputeDistance::Response& res);
  /// Computes every pair for q with obstacles at time t [s] of their motion; fills `out`.
  void compute(const Eigen::VectorXd& q, const std::vector<Obstacle>& obstacles, double t, ClearanceArray& out);

  ros::NodeHandle nh_, pnh_;
  DistanceNodeOptions opt_;
  std::shared_ptr<const RobotModel> model_;
  std::unique_ptr<KinematicsData> data_;
  std::unique_ptr<DistanceEvaluator> evaluator_;
  DistanceResult result_;
  std::vector<Obstacle> obstacles_;
  ros::Time obstacles_stamp_, obstacles_received_;
  bool have_obstacles_ = false;
  ros::Time last_published_;
  TimeJumpDetector jump_;
  ros::Subscriber config_sub_, obstacles_sub_;
  ros::Publisher clearances_pub_, markers_pub_;
  ros::ServiceServer srv_;
  uint64_t rejected_obstacles_ = 0, rejected_configurations_ = 0;
};

}  // namespace continuum_avoidance
