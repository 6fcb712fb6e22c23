#include "continuum_avoidance/ros/distance_node.h"

#include <visualization_msgs/MarkerArray.h>

#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/ros/conversions.h"
#include "continuum_avoidance/ros/markers.h"

namespace continuum_avoidance {

DistanceNodeOptions DistanceNodeOptions::load(ParamReader& r) {
  DistanceNodeOptions o;
  readRobotSource(r, o.scenario_file, o.robot_file);
  r.string("world_frame", o.world_frame);
  r.number("safety_margin", o.safety_margin, 0.0, 1.0, true);
  r.number("obstacle_timeout", o.obstacle_timeout, 0.0, 3600.0, true);
  r.optionalNumber("max_rate", o.max_rate, 0.0, 10000.0, true);
  r.optionalInteger("pieces_per_segment", o.distance.pieces_per_segment, 1, 1000);
  r.optionalNumber("broad_phase_cutoff", o.distance.broad_phase_cutoff, 0.0, 100.0, true);
  o.distance.warm_start = false;  // the node's default: /clearances a pure function of its inputs (replay equals record)
  r.optionalBoolean("warm_start", o.distance.warm_start);
  r.checkKnownKeys({"robot_file", "scenario_file", "world_frame", "safety_margin", "obstacle_timeout", "max_rate",
                    "pieces_per_segment", "broad_phase_cutoff", "warm_start"});
  return o;
}

DistanceNode::DistanceNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

bool DistanceNode::init() {
  ParamReader reader(ParamReader::fetch(pnh_), pnh_.getNamespace());
  opt_ = DistanceNodeOptions::load(reader);
  if (!parametersValid(reader, "distance_node")) return false;
  try {
    model_ = loadNodeRobot(opt_.robot_file, opt_.scenario_file);
    data_ = std::make_unique<KinematicsData>(*model_);
    evaluator_ = std::make_unique<DistanceEvaluator>(*model_, opt_.distance);
  } catch (const std::exception& e) {
    ROS_FATAL("distance_node: %s", e.what());
    return false;
  }
  clearances_pub_ = nh_.advertise<ClearanceArray>("clearances", 10);
  markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("clearance_markers", 2);
  obstacles_sub_ = nh_.subscribe("obstacles", 10, &DistanceNode::onObstacles, this, ros::TransportHints().tcpNoDelay());
  config_sub_ =
      nh_.subscribe("configuration", 10, &DistanceNode::onConfiguration, this, ros::TransportHints().tcpNoDelay());
  srv_ = nh_.advertiseService("compute_distance", &DistanceNode::onComputeDistance, this);
  ROS_INFO("distance_node: %d pieces, margin %.4f m", evaluator_->numPieces(), opt_.safety_margin);
  return true;
}

void DistanceNode::onObstacles(const ObstacleArray::ConstPtr& msg) {
  std::vector<Obstacle> obs;
  std::vector<std::string> problems;
  if (!obstaclesFromMsg(*msg, obs, problems)) {
    ++rejected_obstacles_;
    ROS_WARN_THROTTLE(1.0, "distance_node: obstacle array rejected (%lu so far): %s",
                      static_cast<unsigned long>(rejected_obstacles_), joinProblems(problems).c_str());
    have_obstacles_ = false;  // never use an older scene in place of a rejected one
    return;
  }
  obstacles_ = std::move(obs);
  obstacles_stamp_ = msg->header.stamp;
  obstacles_received_ = ros::Time::now();
  have_obstacles_ = true;
}

void DistanceNode::compute(const Eigen::VectorXd& q, const std::vector<Obstacle>& obstacles, double t,
                           ClearanceArray& out) {
  forwardKinematics(*model_, *data_, q, true);
  evaluator_->setConfiguration(*model_, *data_);
  evaluator_->allPairs(*model_, *data_, obstacles, t, false, Chart::UV, result_);
  clearancesToMsg(result_, obstacles, out);
}

void DistanceNode::onConfiguration(const Configuration::ConstPtr& msg) {
  const ros::Time now = ros::Time::now();
  if (jump_.jumpedBack(now)) {
    ROS_WARN("distance_node: time jumped backward: obstacles cleared");
    have_obstacles_ = false;
    last_published_ = ros::Time();
  }
  if (!have_obstacles_) return;
  if ((now - obstacles_received_).toSec() > opt_.obstacle_timeout) {
    ROS_WARN_THROTTLE(2.0, "distance_node: obstacles stale (%.2f s old > obstacle_timeout %.2f s): no clearances",
                      (now - obstacles_received_).toSec(), opt_.obstacle_timeout);
    return;
  }
  const ros::Time stamp = msg->header.stamp.isZero() ? now : msg->header.stamp;
  if (!last_published_.isZero() && (stamp - last_published_).toSec() < 1.0 / opt_.max_rate &&
      stamp >= last_published_)
    return;
  Eigen::VectorXd q;
  std::string why;
  if (!configurationFromMsg(*model_, *msg, q, why)) {
    ++rejected_configurations_;
    ROS_WARN_THROTTLE(1.0, "distance_node: configuration rejected: %s", why.c_str());
    return;
  }
  last_published_ = stamp;
  ClearanceArray out;
  out.header.stamp = stamp;
  out.header.frame_id = opt_.world_frame;
  compute(q, obstacles_, (stamp - obstacles_stamp_).toSec(), out);
  clearances_pub_.publish(out);
  if (markers_pub_.getNumSubscribers() > 0) {
    visualization_msgs::MarkerArray arr;
    addWitnessMarkers(out, opt_.safety_margin, arr);
    markers_pub_.publish(arr);
  }
}

bool DistanceNode::onComputeDistance(ComputeDistance::Request& req, ComputeDistance::Response& res) {
  Eigen::VectorXd q;
  std::string why;
  if (!configurationFromMsg(*model_, req.configuration, q, why)) {
    res.success = false;
    res.message = why;
    return true;
  }
  std::vector<Obstacle> obs;
  ros::Time obs_stamp;
  if (req.use_latest_obstacles) {
    if (!have_obstacles_) {
      res.success = false;
      res.message = "no valid obstacle array received on the obstacle topic";
      return true;
    }
    obs = obstacles_;
    obs_stamp = obstacles_stamp_;
  } else {
    std::vector<std::string> problems;
    if (!obstaclesFromMsg(req.obstacles, obs, problems)) {
      res.success = false;
      res.message = "obstacles rejected: " + joinProblems(problems);
      return true;
    }
    obs_stamp = req.obstacles.header.stamp;
  }
  const ros::Time t = req.time.isZero() ? obs_stamp : req.time;
  res.clearances.header.stamp = t;
  res.clearances.header.frame_id = opt_.world_frame;
  compute(q, obs, (t - obs_stamp).toSec(), res.clearances);
  res.success = true;
  res.message = "ok";
  return true;
}

}  // namespace continuum_avoidance
