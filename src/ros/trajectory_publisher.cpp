#include "continuum_avoidance/ros/trajectory_publisher.h"

#include <cmath>

#include <geometry_msgs/PointStamped.h>
#include <std_msgs/Bool.h>
#include <visualization_msgs/MarkerArray.h>

#include <continuum_avoidance/TargetRegion.h>

#include "continuum_avoidance/ros/conversions.h"
#include "continuum_avoidance/ros/markers.h"

namespace continuum_avoidance {

TrajectoryPublisherOptions TrajectoryPublisherOptions::load(ParamReader& r) {
  TrajectoryPublisherOptions o;
  r.string("scenario_file", o.scenario_file);
  r.string("world_frame", o.world_frame);
  r.optionalNumber("rate", o.rate, 0.0, 10000.0);
  r.optionalBoolean("loop", o.loop);
  r.optionalNumber("start_delay", o.start_delay, 0.0, 3600.0);
  r.optionalInteger("laps", o.laps, 1, 1000000);
  r.checkKnownKeys({"scenario_file", "world_frame", "rate", "loop", "start_delay", "laps"});
  return o;
}

TrajectoryPublisher::TrajectoryPublisher(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

bool TrajectoryPublisher::init() {
  ParamReader reader(ParamReader::fetch(pnh_), pnh_.getNamespace());
  opt_ = TrajectoryPublisherOptions::load(reader);
  if (!parametersValid(reader, "trajectory_publisher")) return false;
  try {
    scenario_ = loadScenarioFile(resolveScenarioPath(opt_.scenario_file));
  } catch (const std::exception& e) {
    ROS_FATAL("trajectory_publisher: %s/scenario_file: %s", pnh_.getNamespace().c_str(), e.what());
    return false;
  }
  if (scenario_.steps() == 0) {
    ROS_FATAL("trajectory_publisher: scenario %s has no targets", scenario_.source.c_str());
    return false;
  }
  region_ = scenario_.trajectory_type == "region";
  const double rate = opt_.rate > 0.0 ? opt_.rate : 1.0 / scenario_.tracker.dt;
  if (region_)
    target_pub_ = nh_.advertise<TargetRegion>("target_region", 10);
  else
    target_pub_ = nh_.advertise<geometry_msgs::PointStamped>("target", 10);
  markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("trajectory_markers", 1, true);
  done_pub_ = pnh_.advertise<std_msgs::Bool>("done", 1, true);
  std_msgs::Bool done;
  done.data = false;
  done_pub_.publish(done);
  publishPath();
  // Advance of the (fractional) target index per tick: the path keeps the scenario's timing (one target per dt)
  // whatever the publishing rate; between two targets the published point is interpolated linearly.
  advance_ = 1.0 / (rate * scenario_.tracker.dt);
  timer_ = nh_.createTimer(ros::Duration(1.0 / rate), &TrajectoryPublisher::onTimer, this);
  ROS_INFO("trajectory_publisher: scenario %s, %zu %s targets (one per %.4f s) published at %.1f Hz",
           scenario_.name.c_str(), scenario_.steps(), scenario_.trajectory_type.c_str(), scenario_.tracker.dt, rate);
  return true;
}

void TrajectoryPublisher::publishPath() {
  visualization_msgs::MarkerArray arr;
  std::vector<Eigen::Vector3d> pts;
  if (region_) {
    for (const auto& r : scenario_.regions) pts.push_back(r.center);
    if (!scenario_.regions.empty()) {
      // The first region as a translucent box.
      visualization_msgs::Marker box;
      box.header.frame_id = opt_.world_frame;
      box.ns = "region";
      box.type = visualization_msgs::Marker::CUBE;
      box.action = visualization_msgs::Marker::ADD;
      box.pose.position = toPoint(scenario_.regions.front().center);
      box.pose.orientation.w = 1.0;
      box.scale = toVector3(scenario_.regions.front().size);
      box.color = MarkerColors::path();
      box.color.a = 0.25f;
      arr.markers.push_back(box);
    }
  } else {
    pts = scenario_.targets;
  }
  arr.markers.push_back(lineStrip(pts, "target_path", MarkerColors::path(), 0.002, opt_.world_frame, ros::Time()));
  markers_pub_.publish(arr);
}

void TrajectoryPublisher::restart() {
  index_ = 0.0;
  lap_ = 0;
  done_ = false;
  first_subscriber_ = ros::Time();
  std_msgs::Bool done;
  done.data = false;
  done_pub_.publish(done);
}

void TrajectoryPublisher::onTimer(const ros::TimerEvent&) {
  const ros::Time now = ros::Time::now();
  if (now.isZero()) return;
  if (jump_.jumpedBack(now)) {
    ROS_WARN("trajectory_publisher: time jumped backward: trajectory restarted");
    restart();
  }
  if (first_subscriber_.isZero()) {
    if (target_pub_.getNumSubscribers() == 0) return;
    first_subscriber_ = now;
  }
  if ((now - first_subscriber_).toSec() < opt_.start_delay) return;

  const size_t n = scenario_.steps();
  const size_t i = std::min(static_cast<size_t>(index_), n - 1);
  if (region_) {
    TargetRegion m;
    m.header.stamp = now;
    m.header.frame_id = opt_.world_frame;
    m.center = toPoint(scenario_.regions[i].center);
    m.size = toVector3(scenario_.regions[i].size);
    target_pub_.publish(m);
  } else {
    geometry_msgs::PointStamped m;
    m.header.stamp = now;
    m.header.frame_id = opt_.world_frame;
    // Between target i and the next one (the first again when looping, so that a closed path stays closed).
    const double frac = done_ ? 0.0 : index_ - static_cast<double>(i);
    const size_t j = i + 1 < n ? i + 1 : (opt_.loop ? 0 : i);
    m.point = toPoint((1.0 - frac) * scenario_.targets[i] + frac * scenario_.targets[j]);
    target_pub_.publish(m);
  }
  if (done_) return;
  index_ += advance_;
  if (std::abs(index_ - std::round(index_)) < 1e-9) index_ = std::round(index_);  // no drift at rate = 1 / dt
  // Looping, the lap goes on through the segment from the last target back to the first; otherwise it ends once the
  // last target has been published.
  if (opt_.loop ? index_ >= static_cast<double>(n) : i == n - 1) {
    if (opt_.loop) {
      index_ = std::fmod(index_, static_cast<double>(n));
    } else if (++lap_ < opt_.laps) {
      index_ = 0.0;
    } else {
      done_ = true;
      index_ = static_cast<double>(n - 1);
      std_msgs::Bool done;
      done.data = true;
      done_pub_.publish(done);
      ROS_INFO("trajectory_publisher: trajectory done (%d lap(s) of %zu targets)", opt_.laps, scenario_.steps());
    }
  }
}

}  // namespace continuum_avoidance
