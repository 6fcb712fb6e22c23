#include "continuum_avoidance/ros/kinematics_node.h"

#include <geometry_msgs/TransformStamped.h>

#include "continuum_avoidance/core/errors.h"
#include "continuum_avoidance/ros/conversions.h"
#include "continuum_avoidance/ros/markers.h"

namespace continuum_avoidance {

KinematicsNodeOptions KinematicsNodeOptions::load(ParamReader& r) {
  KinematicsNodeOptions o;
  readRobotSource(r, o.scenario_file, o.robot_file);
  r.string("world_frame", o.world_frame);
  r.optionalString("frame_prefix", o.frame_prefix, true);
  r.optionalNumber("marker_rate", o.marker_rate, 0.0, 1000.0, true);
  r.optionalInteger("trail_length", o.trail_length, 0, 100000);
  r.optionalInteger("backbone_samples", o.backbone_samples, 2, 10000);
  r.checkKnownKeys({"robot_file", "scenario_file", "world_frame", "frame_prefix", "marker_rate", "trail_length", "backbone_samples"});
  return o;
}

KinematicsNode::KinematicsNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

bool KinematicsNode::init() {
  ParamReader reader(ParamReader::fetch(pnh_), pnh_.getNamespace());
  opt_ = KinematicsNodeOptions::load(reader);
  if (!parametersValid(reader, "kinematics_node")) return false;
  try {
    model_ = loadNodeRobot(opt_.robot_file, opt_.scenario_file);
  } catch (const std::exception& e) {
    ROS_FATAL("kinematics_node: %s", e.what());
    return false;
  }
  data_ = std::make_unique<KinematicsData>(*model_);
  disks_.resize(model_->numDisks());
  names_ = robotFrameNames(*model_, opt_.frame_prefix);
  tf_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("robot_markers", 2);
  sub_ = nh_.subscribe("configuration", 10, &KinematicsNode::onConfiguration, this, ros::TransportHints().tcpNoDelay());
  fk_srv_ = nh_.advertiseService("forward_kinematics", &KinematicsNode::onForwardKinematics, this);
  ROS_INFO("kinematics_node: %d segments, %d disks, frames %s..%s in %s", model_->numSegments(), model_->numDisks(),
           names_.base.c_str(), names_.tip.c_str(), opt_.world_frame.c_str());
  return true;
}

void KinematicsNode::onConfiguration(const Configuration::ConstPtr& msg) {
  if (jump_.jumpedBack(ros::Time::now()) || (!last_stamp_.isZero() && msg->header.stamp < last_stamp_)) {
    ROS_WARN("kinematics_node: time jumped backward: trail cleared");
    trail_.clear();
    last_markers_ = ros::Time();
  }
  last_stamp_ = msg->header.stamp;
  Eigen::VectorXd q;
  std::string why;
  if (!configurationFromMsg(*model_, *msg, q, why)) {
    ++rejected_;
    ROS_WARN_THROTTLE(1.0, "kinematics_node: configuration rejected (%lu so far): %s",
                      static_cast<unsigned long>(rejected_), why.c_str());
    return;
  }
  forwardKinematics(*model_, *data_, q, false);
  diskFrames(*model_, *data_, disks_);
  const ros::Time stamp = msg->header.stamp.isZero() ? ros::Time::now() : msg->header.stamp;

  std::vector<geometry_msgs::TransformStamped> tfs;
  tfs.reserve(disks_.size() + 2);
  auto add = [&](const std::string& parent, const std::string& child, const Frame& f) {
    geometry_msgs::TransformStamped t;
    t.header.stamp = stamp;
    t.header.frame_id = parent;
    t.child_frame_id = child;
    t.transform = toTransform(f);
    tfs.push_back(t);
  };
  const Frame& base = data_->base;
  const Frame base_inv{base.R.transpose(), -base.R.transpose() * base.p};
  add(opt_.world_frame, names_.base, base);
  for (size_t i = 0; i < disks_.size(); ++i) add(names_.base, names_.disks[i], base_inv * disks_[i]);
  add(names_.base, names_.tip, base_inv * data_->tip());
  tf_->sendTransform(tfs);

  if (opt_.trail_length > 0) {
    trail_.push_back(data_->tip().p);
    while (static_cast<int>(trail_.size()) > opt_.trail_length) trail_.pop_front();
  }
  if (markers_pub_.getNumSubscribers() == 0) return;
  if (!last_markers_.isZero() && (stamp - last_markers_).toSec() < 1.0 / opt_.marker_rate) return;
  last_markers_ = stamp;
  visualization_msgs::MarkerArray arr;
  addBodyMarkers(*model_, *data_, opt_.world_frame, stamp, opt_.backbone_samples, arr);
  if (opt_.trail_length > 0 && trail_.size() >= 2)
    arr.markers.push_back(lineStrip(std::vector<Eigen::Vector3d>(trail_.begin(), trail_.end()), "tip_trail",
                                    MarkerColors::trail(), 0.002, opt_.world_frame, stamp));
  markers_pub_.publish(arr);
}

bool KinematicsNode::onForwardKinematics(ForwardKinematics::Request& req, ForwardKinematics::Response& res) {
  Eigen::VectorXd q;
  std::string why;
  if (!configurationFromMsg(*model_, req.configuration, q, why)) {
    res.success = false;
    res.message = why;
    return true;
  }
  KinematicsData data(*model_);
  forwardKinematics(*model_, data, q, false);
  std::vector<Frame> disks(model_->numDisks());
  diskFrames(*model_, data, disks);
  res.tip = toPose(data.tip());
  for (const auto& d : disks) res.disks.push_back(toPose(d));
  for (const auto& s : data.seg) res.segment_ends.push_back(toPoint(s.end.p));
  res.success = true;
  res.message = "ok";
  return true;
}

}  // namespace continuum_avoidance
