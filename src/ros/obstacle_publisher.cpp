#include "continuum_avoidance/ros/obstacle_publisher.h"

#include <visualization_msgs/MarkerArray.h>

#include "continuum_avoidance/core/scenario.h"
#include "continuum_avoidance/ros/conversions.h"
#include "continuum_avoidance/ros/markers.h"

namespace continuum_avoidance {

ObstaclePublisherOptions ObstaclePublisherOptions::load(ParamReader& r) {
  ObstaclePublisherOptions o;
  r.optionalString("scenario_file", o.scenario_file, true);
  r.optionalString("scene_file", o.scene_file, true);
  if (o.scenario_file.empty() == o.scene_file.empty())
    r.add("scenario_file", "exactly one of scenario_file and scene_file must be given");
  r.string("world_frame", o.world_frame);
  r.number("rate", o.rate, 0.0, 10000.0, true);
  r.optionalNumber("marker_rate", o.marker_rate, 0.0, 1000.0, true);
  r.optionalBoolean("interactive", o.interactive);
  r.checkKnownKeys({"scenario_file", "scene_file", "world_frame", "rate", "marker_rate", "interactive"});
  return o;
}

ObstaclePublisher::ObstaclePublisher(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

bool ObstaclePublisher::init() {
  ParamReader reader(ParamReader::fetch(pnh_), pnh_.getNamespace());
  opt_ = ObstaclePublisherOptions::load(reader);
  if (!parametersValid(reader, "obstacle_publisher")) return false;
  try {
    if (!opt_.scenario_file.empty()) {
      obstacles_ = loadScenarioFile(resolveScenarioPath(opt_.scenario_file)).scene.obstacles;
    } else {
      const Scene scene = loadSceneFile(opt_.scene_file);
      if (!scene.rejected.empty()) {
        // A scene that does not load exactly as written is refused: a missing obstacle is a safety problem.
        ROS_FATAL("obstacle_publisher: %s/scene_file %s: rejected obstacles: %s", pnh_.getNamespace().c_str(),
                  opt_.scene_file.c_str(), joinProblems(scene.rejected, 20).c_str());
        return false;
      }
      obstacles_ = scene.obstacles;
    }
  } catch (const std::exception& e) {
    ROS_FATAL("obstacle_publisher: %s", e.what());
    return false;
  }
  offsets_.assign(obstacles_.size(), Eigen::Vector3d::Zero());
  msg_.header.frame_id = opt_.world_frame;
  msg_.obstacles.resize(obstacles_.size());
  pub_ = nh_.advertise<ObstacleArray>("obstacles", 10);
  markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("obstacle_markers", 2);
  if (opt_.interactive) {
    server_ = std::make_unique<interactive_markers::InteractiveMarkerServer>("obstacle_interaction", "", false);
    makeInteractiveMarkers();
  }
  timer_ = nh_.createTimer(ros::Duration(1.0 / opt_.rate), &ObstaclePublisher::onTimer, this);
  ROS_INFO("obstacle_publisher: %zu obstacles at %.1f Hz", obstacles_.size(), opt_.rate);
  return true;
}

std::vector<Obstacle> ObstaclePublisher::current() const {
  std::vector<Obstacle> obs = obstacles_;
  for (size_t i = 0; i < obs.size(); ++i) {
    obs[i].pose.p += offsets_[i];
    for (auto& p : obs[i].motion.positions) p += offsets_[i];  // waypoints are absolute positions
  }
  return obs;
}

void ObstaclePublisher::makeInteractiveMarkers() {
  for (size_t i = 0; i < obstacles_.size(); ++i) {
    visualization_msgs::InteractiveMarker im;
    im.header.frame_id = opt_.world_frame;
    im.name = obstacles_[i].name;
    im.description = "drag " + obstacles_[i].name;
    im.pose = toPose(obstacles_[i].poseAt(0.0));
    im.scale = static_cast<float>(std::max(0.08, 2.2 * obstacles_[i].boundingRadius()));
    visualization_msgs::InteractiveMarkerControl move;
    move.name = "move_3d";
    move.interaction_mode = visualization_msgs::InteractiveMarkerControl::MOVE_3D;
    move.always_visible = false;
    im.controls.push_back(move);
    const char* axes[3] = {"x", "y", "z"};
    const double q[3][4] = {{1, 1, 0, 0}, {1, 0, 0, 1}, {1, 0, 1, 0}};  // w, x, y, z (normalised below)
    for (int a = 0; a < 3; ++a) {
      visualization_msgs::InteractiveMarkerControl c;
      c.name = std::string("move_") + axes[a];
      c.interaction_mode = visualization_msgs::InteractiveMarkerControl::MOVE_AXIS;
      const double n = std::sqrt(2.0);
      c.orientation.w = q[a][0] / n;
      c.orientation.x = q[a][1] / n;
      c.orientation.y = q[a][2] / n;
      c.orientation.z = q[a][3] / n;
      im.controls.push_back(c);
    }
    server_->insert(im, boost::bind(&ObstaclePublisher::onFeedback, this, boost::placeholders::_1));
  }
  server_->applyChanges();
}

void ObstaclePublisher::onFeedback(const visualization_msgs::InteractiveMarkerFeedbackConstPtr& fb) {
  if (fb->event_type != visualization_msgs::InteractiveMarkerFeedback::POSE_UPDATE) return;
  for (size_t i = 0; i < obstacles_.size(); ++i) {
    if (obstacles_[i].name != fb->marker_name) continue;
    const Eigen::Vector3d p = fromPoint(fb->pose.position);
    if (!p.allFinite()) return;
    const double t = t0_.isZero() ? 0.0 : std::max(0.0, (ros::Time::now() - t0_).toSec());
    offsets_[i] = p - obstacles_[i].poseAt(t).p;
    ROS_INFO_THROTTLE(0.5, "obstacle_publisher: %s dragged by [%.3f %.3f %.3f] m", fb->marker_name.c_str(),
                      offsets_[i].x(), offsets_[i].y(), offsets_[i].z());
  }
}

void ObstaclePublisher::onTimer(const ros::TimerEvent&) {
  const ros::Time now = ros::Time::now();
  if (now.isZero()) return;
  if (jump_.jumpedBack(now)) {
    ROS_WARN("obstacle_publisher: time jumped backward: obstacle motion restarted");
    t0_ = ros::Time();
  }
  if (t0_.isZero()) t0_ = now;
  const double t = (now - t0_).toSec();
  const std::vector<Obstacle> obs = current();
  msg_.header.stamp = now;
  for (size_t i = 0; i < obs.size(); ++i) obstacleToMsg(obs[i], t, msg_.obstacles[i]);
  pub_.publish(msg_);

  if (!last_markers_.isZero() && (now - last_markers_).toSec() < 1.0 / opt_.marker_rate) return;
  last_markers_ = now;
  if (markers_pub_.getNumSubscribers() > 0) {
    visualization_msgs::MarkerArray arr;
    arr.markers.push_back(deleteAllMarker(opt_.world_frame));
    addObstacleMarkers(obs, t, opt_.world_frame, now, arr);
    markers_pub_.publish(arr);
  }
  if (server_) {
    bool changed = false;
    for (size_t i = 0; i < obs.size(); ++i) {
      if (obs[i].motion.type == MotionModel::Type::None) continue;
      server_->setPose(obs[i].name, toPose(obs[i].poseAt(t)));
      changed = true;
    }
    if (changed) server_->applyChanges();
  }
}

}  // namespace continuum_avoidance
