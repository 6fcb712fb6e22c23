#include "continuum_avoidance/ros/robot_sim_node.h"

#include <cmath>

#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/ros/conversions.h"

namespace continuum_avoidance {

RobotSimNodeOptions RobotSimNodeOptions::load(ParamReader& r) {
  RobotSimNodeOptions o;
  readRobotSource(r, o.scenario_file, o.robot_file, &o.initial_configuration);
  r.string("world_frame", o.world_frame);
  r.number("rate", o.rate, 0.0, 10000.0, true);
  r.number("lag_time_constant", o.lag_time_constant, 0.0, 100.0);
  r.checkKnownKeys({"robot_file", "scenario_file", "world_frame", "rate", "lag_time_constant",
                    "initial_configuration"});
  return o;
}

RobotSimNode::RobotSimNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

bool RobotSimNode::init() {
  ParamReader reader(ParamReader::fetch(pnh_), pnh_.getNamespace());
  opt_ = RobotSimNodeOptions::load(reader);
  if (!parametersValid(reader, "robot_sim_node")) return false;
  if (!loadSimulatorRobot("robot_sim_node", pnh_.getNamespace(), opt_.scenario_file, opt_.robot_file,
                          opt_.initial_configuration, model_, q_))
    return false;
  uv_.resize(q_.size());
  thetaPhiToUV(q_, uv_);
  uv_setpoint_ = uv_;
  msg_.header.frame_id = opt_.world_frame;
  pub_ = nh_.advertise<Configuration>("measured_configuration", 10);
  sub_ = nh_.subscribe("setpoint", 10, &RobotSimNode::onSetpoint, this, ros::TransportHints().tcpNoDelay());
  timer_ = nh_.createTimer(ros::Duration(1.0 / opt_.rate), &RobotSimNode::onTimer, this);
  ROS_INFO("robot_sim_node: %d segments, %.0f Hz, lag %.3f s", model_->numSegments(), opt_.rate,
           opt_.lag_time_constant);
  return true;
}

void RobotSimNode::onSetpoint(const Configuration::ConstPtr& msg) {
  Eigen::VectorXd q;
  std::string why;
  if (!configurationFromMsg(*model_, *msg, q, why)) {
    ++rejected_;
    ROS_WARN_THROTTLE(1.0, "robot_sim_node: setpoint rejected (%lu so far): %s", static_cast<unsigned long>(rejected_),
                      why.c_str());
    return;
  }
  thetaPhiToUV(q, uv_setpoint_);
  have_setpoint_ = true;
  if (opt_.lag_time_constant <= 0.0) uv_ = uv_setpoint_;
}

void RobotSimNode::onTimer(const ros::TimerEvent&) {
  const ros::Time now = ros::Time::now();
  if (now.isZero()) return;  // use_sim_time without a clock yet
  if (jump_.jumpedBack(now)) {
    ROS_WARN("robot_sim_node: time jumped backward: lag integrator restarted");
    last_time_ = ros::Time();
  }
  if (have_setpoint_ && opt_.lag_time_constant > 0.0 && !last_time_.isZero()) {
    const double dt = (now - last_time_).toSec();
    if (dt > 0.0) {
      const double a = 1.0 - std::exp(-std::min(dt, 1.0) / opt_.lag_time_constant);
      uv_ += a * (uv_setpoint_ - uv_);
    }
  }
  last_time_ = now;
  uvToThetaPhi(uv_, q_);
  // Round-off of the (u, v) round trip can leave theta a hair above theta_max: keep the published value valid.
  for (int k = 0; k < model_->numSegments(); ++k) q_[2 * k] = std::min(q_[2 * k], model_->segment(k).theta_max);
  msg_.header.stamp = now;
  configurationToMsg(q_, msg_);
  pub_.publish(msg_);
}

}  // namespace continuum_avoidance
