#include "continuum_avoidance/ros/tracker_node.h"

#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/core/scenario.h"
#include "continuum_avoidance/ros/conversions.h"
#include "continuum_avoidance/ros/realtime.h"
#include "continuum_avoidance/ros/markers.h"

namespace continuum_avoidance {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string fmt(double v, const char* f = "%.3g") {
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

/// True if two robot models describe the same robot (same segments and base).
bool sameRobot(const RobotModel& a, const RobotModel& b) {
  if (a.numSegments() != b.numSegments()) return false;
  for (int k = 0; k < a.numSegments(); ++k) {
    const SegmentParams &x = a.segment(k), &y = b.segment(k);
    if (x.length != y.length || x.disk_radius != y.disk_radius || x.disk_count != y.disk_count ||
        x.tendon_hole_radius != y.tendon_hole_radius || x.theta_max != y.theta_max ||
        x.tendon_angles != y.tendon_angles)
      return false;
  }
  return (a.base().p - b.base().p).norm() < 1e-12 && (a.base().R - b.base().R).norm() < 1e-12;
}

}  // namespace

TrackerNodeOptions TrackerNodeOptions::load(ParamReader& r) {
  TrackerNodeOptions o;
  readRobotSource(r, o.scenario_file, o.robot_file);
  r.string("world_frame", o.world_frame);
  r.number("rate", o.rate, 0.0, 5000.0, true);
  r.optionalBoolean("step_on_target", o.step_on_target);
  r.optionalInteger("realtime_priority", o.realtime_priority, 0, 99);
  r.optionalInteger("cpu_dma_latency", o.cpu_dma_latency, -1, 1000000);
  r.optionalInteger("cpu_affinity", o.cpu_affinity, -1, 1023);
  r.number("target_timeout", o.target_timeout, 0.0, 3600.0, true);
  r.number("obstacle_timeout", o.obstacle_timeout, 0.0, 3600.0, true);
  r.number("configuration_timeout", o.configuration_timeout, 0.0, 3600.0, true);
  r.number("resync_threshold", o.resync_threshold, 0.0, 10.0, true);
  TrackerOptions& t = o.tracker;
  r.number("safety_margin", t.safety_margin, 0.0, 1.0, true);
  r.number("max_step", t.max_step, 0.0, 10.0, true);
  r.number("max_tip_speed", t.max_tip_speed, 0.0, 100.0, true);
  r.number("tracking_tolerance", t.tracking_tolerance, 0.0, 1.0, true);
  r.number("regularization", t.regularization, 0.0, 1.0);
  r.integer("max_evaluations", t.max_evaluations, 1, 1000000);
  r.number("max_time", t.max_time, 0.0, 10.0, true);
  r.optionalNumber("tendon_stroke", t.tendon_stroke, 0.0, 1.0);
  r.optionalInteger("pieces_per_segment", t.distance.pieces_per_segment, 1, 1000);
  r.optionalNumber("broad_phase_cutoff", t.distance.broad_phase_cutoff, 0.0, 100.0, true);
  r.optionalNumber("candidate_cutoff", t.candidate_cutoff, 0.0, 1.0);
  r.optionalInteger("max_resolves", t.max_resolves, 0, 100);
  r.checkKnownKeys({"robot_file", "scenario_file", "world_frame", "rate", "step_on_target", "realtime_priority",
                    "cpu_dma_latency", "cpu_affinity", "target_timeout", "obstacle_timeout", "configuration_timeout",
                    "resync_threshold", "safety_margin", "max_step", "max_tip_speed", "tracking_tolerance",
                    "regularization", "max_evaluations", "max_time", "tendon_stroke", "pieces_per_segment",
                    "broad_phase_cutoff", "candidate_cutoff", "max_resolves"});
  if (r.ok()) {
    const double period = 1.0 / o.rate;
    t.dt = period;
    if (t.max_time >= period)
      r.add("max_time", "must be < the control period 1/rate = " + fmt(period) + " s (got " + fmt(t.max_time) + ")");
    if (o.target_timeout < period)
      r.add("target_timeout", "must be >= the control period 1/rate = " + fmt(period) + " s");
    if (o.configuration_timeout < period)
      r.add("configuration_timeout", "must be >= the control period 1/rate = " + fmt(period) + " s");
    if (t.distance.broad_phase_cutoff <= t.safety_margin)
      r.add("broad_phase_cutoff", "must be > safety_margin (" + fmt(t.safety_margin) + " m), or pairs within the "
            "margin would be culled");
  }
  return o;
}

TrackerNode::TrackerNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

bool TrackerNode::makeTracker(const TrackerOptions& opt, std::string& why) {
  try {
    auto t = std::make_unique<Tracker>(*model_, opt);
    tracker_ = std::move(t);
    return true;
  } catch (const std::exception& e) {
    why = e.what();
    return false;
  }
}

bool TrackerNode::init() {
  ParamReader reader(ParamReader::fetch(pnh_), pnh_.getNamespace());
  opt_ = TrackerNodeOptions::load(reader);
  if (!parametersValid(reader, "tracker_node")) return false;
  try {
    if (!opt_.scenario_file.empty()) {
      const Scenario s = loadScenarioFile(resolveScenarioPath(opt_.scenario_file));
      model_ = s.robot;
      opt_.tracker.safety_margin = s.tracker.safety_margin;
      opt_.tracker.max_step = s.tracker.max_step;
      opt_.tracker.max_tip_speed = s.tracker.max_tip_speed;
      ROS_INFO("tracker_node: scenario %s: safety_margin %.4f m, max_step %.3f rad, max_tip_speed %.3f m/s",
               s.name.c_str(), s.tracker.safety_margin, s.tracker.max_step, s.tracker.max_tip_speed);
    } else {
      model_ = std::make_shared<RobotModel>(RobotModel::fromYamlFile(opt_.robot_file));
    }
  } catch (const std::exception& e) {
    ROS_FATAL("tracker_node: %s", e.what());
    return false;
  }
  std::string why;
  if (!makeTracker(opt_.tracker, why)) {
    ROS_FATAL("tracker_node: invalid tracker options: %s", why.c_str());
    return false;
  }
  setpoint_ = Eigen::VectorXd::Zero(model_->numJoints());
  setpoint_msg_.header.frame_id = opt_.world_frame;
  status_.header.frame_id = opt_.world_frame;
  status_.safety_margin = opt_.tracker.safety_margin;
  status_.target.x = status_.target.y = status_.target.z = std::numeric_limits<double>::quiet_NaN();
  status_.min_clearance = kInf;

  setpoint_pub_ = nh_.advertise<Configuration>("setpoint", 10);
  status_pub_ = nh_.advertise<TrackingStatus>("tracking_status", 10);
  markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("status_markers", 2);
  const auto hints = ros::TransportHints().tcpNoDelay();
  target_sub_ = nh_.subscribe("target", 10, &TrackerNode::onTarget, this, hints);
  region_sub_ = nh_.subscribe("target_region", 10, &TrackerNode::onTargetRegion, this, hints);
  obstacles_sub_ = nh_.subscribe("obstacles", 10, &TrackerNode::onObstacles, this, hints);
  measured_sub_ = nh_.subscribe("measured_configuration", 10, &TrackerNode::onMeasured, this, hints);
  ik_srv_ = nh_.advertiseService("solve_ik", &TrackerNode::onSolveIk, this);
  scenario_srv_ = nh_.advertiseService("load_scenario", &TrackerNode::onLoadScenario, this);
  updater_ = std::make_unique<diagnostic_updater::Updater>(nh_, pnh_);
  updater_->setHardwareID("continuum_avoidance_tracker");
  updater_->add("tracker", this, &TrackerNode::diagnose);
  // With step_on_target the timer is a watchdog polled kTimerPollsPerPeriod times a period (see onTimer).
  const double polls = opt_.step_on_target ? kTimerPollsPerPeriod : 1.0;
  timer_ = nh_.createTimer(ros::Duration(1.0 / (polls * opt_.rate)), &TrackerNode::onTimer, this);
  // Last, so that every thread is included (roscpp's timer thread starts with the first timer).
  if (!setRealtimePriority(opt_.realtime_priority, why))
    ROS_WARN("tracker_node: realtime_priority %d not applied: %s", opt_.realtime_priority, why.c_str());
  if (!setCpuAffinity(opt_.cpu_affinity, why))
    ROS_WARN("tracker_node: cpu_affinity %d not applied: %s", opt_.cpu_affinity, why.c_str());
  if (!cpu_latency_.request(opt_.cpu_dma_latency, why))
    ROS_WARN("tracker_node: cpu_dma_latency %d us not applied: %s", opt_.cpu_dma_latency, why.c_str());
  ROS_INFO("tracker_node: %.0f Hz, margin %.4f m, timeouts target %.2f s, obstacles %.2f s, configuration %.2f s",
           opt_.rate, opt_.tracker.safety_margin, opt_.target_timeout, opt_.obstacle_timeout,
           opt_.configuration_timeout);
  return true;
}

void TrackerNode::onTarget(const geometry_msgs::PointStamped::ConstPtr& msg) {
  const Clock::time_point arrival = Clock::now();
  have_target_ = true;
  region_mode_ = false;
  target_received_ = ros::Time::now();
  target_stamp_ = msg->header.stamp;
  if (!isFinite(msg->point)) {
    target_valid_ = false;
    ++status_.rejected_targets;
    target_problem_ = "target rejected: non-finite point (" + fmt(msg->point.x) + ", " + fmt(msg->point.y) + ", " +
                      fmt(msg->point.z) + ")";
    ROS_WARN_THROTTLE(1.0, "tracker_node: %s (%u so far)", target_problem_.c_str(), status_.rejected_targets);
  } else {
    target_valid_ = true;
    target_ = fromPoint(msg->point);
  }
  if (opt_.step_on_target) step(target_received_, true, arrival);
}

void TrackerNode::onTargetRegion(const TargetRegion::ConstPtr& msg) {
  const Clock::time_point arrival = Clock::now();
  have_target_ = true;
  region_mode_ = true;
  target_received_ = ros::Time::now();
  target_stamp_ = msg->header.stamp;
  const Eigen::Vector3d c = fromPoint(msg->center), s = fromVector3(msg->size);
  if (!c.allFinite() || !s.allFinite() || !(s.minCoeff() > 0.0)) {
    target_valid_ = false;
    ++status_.rejected_targets;
    target_problem_ = "target region rejected: centre and size must be finite, size > 0";
    ROS_WARN_THROTTLE(1.0, "tracker_node: %s (%u so far)", target_problem_.c_str(), status_.rejected_targets);
  } else {
    target_valid_ = true;
    region_.center = c;
    region_.size = s;
    target_ = c;
  }
  if (opt_.step_on_target) step(target_received_, true, arrival);
}

void TrackerNode::onObstacles(const ObstacleArray::ConstPtr& msg) {
  std::vector<Obstacle> obs;
  std::vector<std::string> problems;
  have_obstacles_ = true;
  obstacles_received_ = ros::Time::now();
  if (!obstaclesFromMsg(*msg, obs, problems)) {
    obstacles_valid_ = false;
    ++status_.rejected_obstacle_arrays;
    obstacles_problem_ = "obstacle array rejected: " + joinProblems(problems, 3);
    ROS_WARN_THROTTLE(1.0, "tracker_node: %s (%u so far)", obstacles_problem_.c_str(),
                      status_.rejected_obstacle_arrays);
    return;
  }
  obstacles_valid_ = true;
  obstacles_ = std::move(obs);
  obstacles_stamp_ = msg->header.stamp;
}

void TrackerNode::onMeasured(const Configuration::ConstPtr& msg) {
  Eigen::VectorXd q;
  std::string why;
  if (!configurationFromMsg(*model_, *msg, q, why)) {
    ROS_WARN_THROTTLE(1.0, "tracker_node: measured configuration rejected: %s", why.c_str());
    return;
  }
  measured_ = q;
  measured_received_ = ros::Time::now();
  have_measured_ = true;
}

void TrackerNode::onTimer(const ros::TimerEvent& e) {
  const ros::Time now = ros::Time::now();
  if (opt_.step_on_target) {
    // A watchdog: step only when no step is due from a target. After a target's step the next is due from the timer
    // kTargetSlack periods late (a target a little late still triggers its own step, and a timer step does not run
    // just before it); after a timer step, one period later on the timer's grid. So steps keep the rate when targets
    // stop or come late, never leave a gap longer than (1 + kTargetSlack + 1 / kTimerPollsPerPeriod) periods, and
    // on-time targets are never doubled by timer steps. A clock that went backwards (bag loop) steps at once.
    if (!next_timer_step_.isZero() && now < next_timer_step_ && now >= last_step_) return;
    step(now, false, Clock::time_point());
    // The next timer step one period on, on the timer's grid; a tick that came late (the process was not scheduled)
    // restarts the grid from now rather than catching up with back-to-back steps.
    const double poll = 1.0 / (kTimerPollsPerPeriod * opt_.rate);
    const ros::Time base = (now - e.current_expected).toSec() > 0.5 * poll ? now : e.current_expected;
    next_timer_step_ = base + ros::Duration(1.0 / opt_.rate - 0.5 * poll);
    return;
  }
  step(now, false, Clock::time_point());
}

void TrackerNode::resetState(const char* why) {
  ROS_WARN("tracker_node: %s: inputs cleared, restarting from the next measured configuration", why);
  have_target_ = target_valid_ = false;
  have_obstacles_ = obstacles_valid_ = false;
  have_measured_ = false;
  initialized_ = false;
  need_resync_ = true;
}

void TrackerNode::step(const ros::Time& now, bool triggered_by_target, Clock::time_point arrival) {
  if (now.isZero()) return;  // use_sim_time and no clock yet
  if (jump_.jumpedBack(now)) resetState("time jumped backward");
  last_step_ = now;
  if (triggered_by_target) next_timer_step_ = now + ros::Duration((1.0 + kTargetSlack) / opt_.rate);

  auto age = [&](bool have, const ros::Time& t) { return have ? (now - t).toSec() : kInf; };
  const double target_age = age(have_target_, target_received_);
  const double obstacles_age = age(have_obstacles_, obstacles_received_);
  const double measured_age = age(have_measured_, measured_received_);
  status_.target_stale = target_age > opt_.target_timeout;
  status_.obstacles_stale = obstacles_age > opt_.obstacle_timeout;
  status_.configuration_stale = measured_age > opt_.configuration_timeout;
  status_.region_mode = region_mode_;
  status_.target_stamp = have_target_ ? target_stamp_ : ros::Time();
  status_.safety_margin = opt_.tracker.safety_margin;
  if (have_target_ && target_valid_) status_.target = toPoint(target_);

  auto describe = [](const char* what, bool have, double a, double timeout) {
    return have ? std::string("stale ") + what + " (age " + fmt(a) + " s > " + fmt(timeout) + " s)"
                : std::string("no ") + what + " received";
  };

  if (!initialized_) {
    if (status_.configuration_stale) {
      status_.status = TrackingStatus::HOLD;
      status_.status_name = trackStatusName(TrackStatus::HOLD);
      status_.text = describe("measured configuration", have_measured_, measured_age, opt_.configuration_timeout) +
                     ": waiting (no setpoint before the robot's state is known)";
      ++status_.holds;
      status_.header.stamp = now;
      status_pub_.publish(status_);
      updater_->update();
      return;
    }
    tracker_->reset(measured_);
    setpoint_ = measured_;
    initialized_ = true;
    need_resync_ = false;
  }

  std::string hold;
  auto add = [&](const std::string& s) { hold += (hold.empty() ? "" : "; ") + s; };
  if (status_.configuration_stale) {
    add(describe("measured configuration", have_measured_, measured_age, opt_.configuration_timeout));
    need_resync_ = true;
  }
  if (status_.obstacles_stale) add(describe("obstacles", have_obstacles_, obstacles_age, opt_.obstacle_timeout));
  if (status_.target_stale) add(describe("target", have_target_, target_age, opt_.target_timeout));
  std::string invalid;
  if (have_target_ && !target_valid_) invalid = target_problem_;
  if (have_obstacles_ && !obstacles_valid_) invalid += (invalid.empty() ? "" : "; ") + obstacles_problem_;

  if (!invalid.empty() || !hold.empty()) {
    const TrackStatus s = invalid.empty() ? TrackStatus::HOLD : TrackStatus::INVALID_INPUT;
    status_.status = static_cast<uint8_t>(s);
    status_.status_name = trackStatusName(s);
    status_.text = invalid.empty() ? hold + ": setpoint held" : invalid + (hold.empty() ? "" : "; " + hold) +
                                                                    ": setpoint unchanged";
    status_.solve_time_us = 0.0;
    status_.evaluations = 0;
    status_.nlopt_result = 0;
    ++status_.holds;
  } else {
    if (need_resync_) {
      tracker_->reset(measured_);
      need_resync_ = false;
    } else {
      Eigen::VectorXd a(setpoint_.size()), b(setpoint_.size());
      thetaPhiToUV(measured_, a);
      thetaPhiToUV(setpoint_, b);
      if ((a - b).lpNorm<Eigen::Infinity>() > opt_.resync_threshold) {
        ROS_WARN_THROTTLE(1.0, "tracker_node: measured configuration %.3f rad from the setpoint: restarting from it",
                          (a - b).lpNorm<Eigen::Infinity>());
        tracker_->reset(measured_);
      }
    }
    // The core evaluates obstacles at the time the result is in place: the end of this step.
    const double t = (now - obstacles_stamp_).toSec() + opt_.tracker.dt;
    StepResult r;
    try {
      r = region_mode_ ? tracker_->stepRegion(region_, obstacles_, t) : tracker_->step(target_, obstacles_, t);
    } catch (const std::exception& e) {  // the core promises not to throw here; never let it kill the node
      r.status = TrackStatus::HOLD;
      r.q = tracker_->configuration();
      r.message = std::string("tracker step threw: ") + e.what();
    }
    stepResultToMsg(r, status_);
    if (r.q.size() == setpoint_.size() && r.q.allFinite()) setpoint_ = r.q;
    if (r.status == TrackStatus::HOLD) ++status_.holds;
    ++status_.steps;
  }
  double latency_us = -1.0;
  publishSetpoint(now);
  if (triggered_by_target)
    latency_us = std::chrono::duration<double, std::micro>(Clock::now() - arrival).count();
  status_.latency_us = latency_us;
  status_pub_.publish(status_);
  updater_->update();
}

void TrackerNode::publishSetpoint(const ros::Time& now) {
  setpoint_msg_.header.stamp = now;
  configurationToMsg(setpoint_, setpoint_msg_);
  setpoint_pub_.publish(setpoint_msg_);
  status_.header.stamp = now;
  if (markers_pub_.getNumSubscribers() > 0 && (last_marker_.isZero() || (now - last_marker_).toSec() > 0.1 ||
                                               now < last_marker_)) {
    last_marker_ = now;
    visualization_msgs::MarkerArray arr;
    char b[256];
    std::snprintf(b, sizeof(b), "%s  err %.2f mm  clr %.1f mm  %.0f us", status_.status_name.c_str(),
                  1000.0 * status_.error, 1000.0 * status_.min_clearance, status_.solve_time_us);
    std_msgs::ColorRGBA c = MarkerColors::rgba(0.3f, 1.0f, 0.3f, 1.0f);
    if (status_.status == TrackingStatus::HOLD || status_.status == TrackingStatus::INVALID_INPUT)
      c = MarkerColors::rgba(1.0f, 0.3f, 0.3f, 1.0f);
    else if (status_.status != TrackingStatus::TRACKING)
      c = MarkerColors::rgba(1.0f, 0.85f, 0.2f, 1.0f);
    const Eigen::Vector3d where = model_->base().p + model_->base().R * Eigen::Vector3d(0, 0, 1.25 * model_->totalLength());
    arr.markers.push_back(textMarker(b, where, 0.025, c, opt_.world_frame, now));
    markers_pub_.publish(arr);
  }
}

void TrackerNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  using diagnostic_msgs::DiagnosticStatus;
  const uint8_t s = status_.status;
  uint8_t level = DiagnosticStatus::OK;
  if (s == TrackingStatus::HOLD || s == TrackingStatus::RECOVERING) level = DiagnosticStatus::WARN;
  if (s == TrackingStatus::INVALID_INPUT) level = DiagnosticStatus::ERROR;
  stat.summary(level, status_.status_name + (status_.text.empty() ? "" : ": " + status_.text));
  stat.add("steps", status_.steps);
  stat.add("holds", status_.holds);
  stat.add("rejected targets", status_.rejected_targets);
  stat.add("rejected obstacle arrays", status_.rejected_obstacle_arrays);
  // The message's bools are uint8_t: as bool they print "True"/"False", not a control character.
  stat.add("target stale", static_cast<bool>(status_.target_stale));
  stat.add("obstacles stale", static_cast<bool>(status_.obstacles_stale));
  stat.add("measured configuration stale", static_cast<bool>(status_.configuration_stale));
  stat.add("error [m]", status_.error);
  stat.add("min clearance [m]", status_.min_clearance);
  stat.add("safety margin [m]", status_.safety_margin);
  stat.add("solve time [us]", status_.solve_time_us);
  stat.add("rate [Hz]", opt_.rate);
  stat.add("cpu_affinity", opt_.cpu_affinity);
  stat.add("cpu_dma_latency request [us]", cpu_latency_.held() ? std::to_string(opt_.cpu_dma_latency) : "none");
}

bool TrackerNode::onSolveIk(SolveIk::Request& req, SolveIk::Response& res) {
  res.success = false;
  if (!isFinite(req.target)) {
    res.message = "target: must be finite";
    return true;
  }
  if (req.max_steps < 1 || req.max_steps > 100000) {
    res.message = "max_steps: must be in [1, 100000] (got " + std::to_string(req.max_steps) + ")";
    return true;
  }
  Eigen::VectorXd start;
  if (req.start.theta.empty() && req.start.phi.empty()) {
    if (!initialized_) {
      res.message = "start: empty, and there is no setpoint yet (no measured configuration received)";
      return true;
    }
    start = setpoint_;
  } else {
    std::string why;
    if (!configurationFromMsg(*model_, req.start, start, why)) {
      res.message = "start: " + why;
      return true;
    }
  }
  std::vector<Obstacle> obs;
  if (req.use_latest_obstacles) {
    if (!have_obstacles_ || !obstacles_valid_) {
      res.message = "no valid obstacle array received on the obstacle topic";
      return true;
    }
    const double t = (ros::Time::now() - obstacles_stamp_).toSec();
    obs = obstacles_;
    for (auto& o : obs) {  // held fixed at their current pose
      o.pose = o.poseAt(t);
      o.motion = MotionModel();
    }
  } else {
    std::vector<std::string> problems;
    if (!obstaclesFromMsg(req.obstacles, obs, problems)) {
      res.message = "obstacles rejected: " + joinProblems(problems);
      return true;
    }
  }
  try {
    Tracker ik(*model_, opt_.tracker);
    ik.reset(start);
    StepResult r;
    int steps = 0;
    const Eigen::Vector3d target = fromPoint(req.target);
    do {
      r = ik.step(target, obs, 0.0);
      ++steps;
    } while (r.status != TrackStatus::TRACKING && r.status != TrackStatus::INVALID_INPUT && steps < req.max_steps);
    res.success = true;
    res.message = r.message.empty() ? "ok" : r.message;
    res.status = static_cast<uint8_t>(r.status);
    res.status_name = trackStatusName(r.status);
    res.configuration.header.stamp = ros::Time::now();
    res.configuration.header.frame_id = opt_.world_frame;
    configurationToMsg(ik.configuration(), res.configuration);
    res.tip = toPoint(r.tip);
    res.error = r.error;
    res.min_clearance = r.min_clearance;
    res.steps = steps;
  } catch (const std::exception& e) {
    res.success = false;
    res.message = std::string("start: ") + e.what();
  }
  return true;
}

bool TrackerNode::onLoadScenario(LoadScenario::Request& req, LoadScenario::Response& res) {
  res.success = false;
  try {
    const std::string path = resolveScenarioPath(req.scenario);
    const Scenario s = loadScenarioFile(path);
    if (!sameRobot(*s.robot, *model_)) {
      res.message = path + ": robot: differs from the robot tracker_node was started with (restart the node)";
      return true;
    }
    TrackerOptions o = opt_.tracker;
    o.safety_margin = s.tracker.safety_margin;
    o.max_step = s.tracker.max_step;
    o.max_tip_speed = s.tracker.max_tip_speed;
    std::string why;
    if (!makeTracker(o, why)) {
      res.message = path + ": " + why;
      return true;
    }
    opt_.tracker = o;
    opt_.scenario_file = path;
    need_resync_ = true;
    initialized_ = false;  // restart from the next measured configuration
    res.success = true;
    res.name = s.name;
    res.steps = static_cast<int>(s.steps());
    res.message = "loaded " + path + ": safety_margin " + fmt(o.safety_margin) + " m, max_step " + fmt(o.max_step) +
                  " rad, max_tip_speed " + fmt(o.max_tip_speed) + " m/s";
    ROS_INFO("tracker_node: %s", res.message.c_str());
  } catch (const std::exception& e) {
    res.message = e.what();
  }
  return true;
}

}  // namespace continuum_avoidance
