#pragma once
/// \file tracker_node.h
/// \brief tracker_node: target + obstacles + measured configuration -> configuration setpoint + TrackingStatus.
///
/// Subscribes `target` (geometry_msgs/PointStamped) or `target_region` (TargetRegion) (the latest of either is
/// used), `obstacles` (ObstacleArray) and `measured_configuration` (Configuration). Publishes `setpoint`
/// (Configuration), `tracking_status` (TrackingStatus, same stamp as the setpoint), `status_markers` (MarkerArray
/// text) and `/diagnostics`. Services `solve_ik` (SolveIk) and `load_scenario` (LoadScenario).
///
/// Timing: a timer at `rate` [Hz] runs a control step in every period. With `step_on_target` (default), a new
/// target triggers a step at once (so the latency from a target to its setpoint is the solve time, not up to a
/// period) and the timer becomes a watchdog, polled 4 times a period: it steps only when no target stepped for 1.2
/// periods (then every period on its grid until targets resume), so no gap between steps exceeds 1.45 periods.
///
/// Safety: nothing moves until a measured configuration, a valid target and a valid obstacle array have arrived.
/// A target older than `target_timeout`, obstacles older than `obstacle_timeout` or a measured configuration older
/// than `configuration_timeout` (receipt time, ROS clock): HOLD, the previous setpoint is republished, and the
/// status says which input is stale. A NaN/infinite target or an invalid obstacle array (any invalid obstacle,
/// duplicate names) is rejected as a whole and counted; while the latest input is invalid the status is
/// INVALID_INPUT and the setpoint is unchanged. After a stale measured configuration, a backward time jump, or a
/// measured configuration farther than `resync_threshold` from the setpoint, the tracker restarts from the measured
/// configuration (never from an old command).

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PointStamped.h>
#include <ros/ros.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <continuum_avoidance/Configuration.h>
#include <continuum_avoidance/LoadScenario.h>
#include <continuum_avoidance/ObstacleArray.h>
#include <continuum_avoidance/SolveIk.h>
#include <continuum_avoidance/TargetRegion.h>
#include <continuum_avoidance/TrackingStatus.h>

#include "continuum_avoidance/core/tracker.h"
#include "continuum_avoidance/ros/params.h"
#include "continuum_avoidance/ros/realtime.h"
#include "continuum_avoidance/ros/time_jump.h"

namespace continuum_avoidance {

struct TrackerNodeOptions {
  std::string robot_file;           ///< robot file; required unless scenario_file is given
  std::string scenario_file;        ///< optional: robot, safety_margin and limits from this scenario
  std::string world_frame;          ///< required
  double rate = 100.0;              ///< [Hz] control rate; the tracker's dt is 1 / rate
  bool step_on_target = true;       ///< a new target triggers a step at once
  int realtime_priority = 0;        ///< SCHED_FIFO priority of the node's threads (0: normal scheduling)
  int cpu_dma_latency = -1;         ///< [us] CPU wake-up latency request while the node runs (-1: none; 0: poll)
  int cpu_affinity = -1;            ///< CPU (0-based) every thread of the node is pinned to (-1: not pinned)
  double target_timeout = 0.2;      ///< [s] a target older than this: HOLD
  double obstacle_timeout = 0.5;    ///< [s] obstacles older than this: HOLD
  double configuration_timeout = 0.2;  ///< [s] a measured configuration older than this: HOLD
  double resync_threshold = 0.2;    ///< [rad] max |measured - setpoint| (u, v) before restarting from the measured
  TrackerOptions tracker;           ///< safety_margin [m], max_step [rad], max_tip_speed [m/s], ...

  static TrackerNodeOptions load(ParamReader& reader);
};

class TrackerNode {
 public:
  TrackerNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  bool init();

 private:
  using Clock = std::chrono::steady_clock;
  void onTarget(const geometry_msgs::PointStamped::ConstPtr& msg);
  void onTargetRegion(const TargetRegion::ConstPtr& msg);
  void onObstacles(const ObstacleArray::ConstPtr& msg);
  void onMeasured(const Configuration::ConstPtr& msg);
  void onTimer(const ros::TimerEvent& e);
  bool onSolveIk(SolveIk::Request& req, SolveIk::Response& res);
  bool onLoadScenario(LoadScenario::Request& req, LoadScenario::Response& res);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  /// One control step at ROS time `now`; `arrival` is the wall time the triggering target arrived (or none).
  void step(const ros::Time& now, bool triggered_by_target, Clock::time_point arrival);
  void publishSetpoint(const ros::Time& now);
  void resetState(const char* why);
  bool makeTracker(const TrackerOptions& opt, std::string& why);

  ros::NodeHandle nh_, pnh_;
  TrackerNodeOptions opt_;
  std::shared_ptr<const RobotModel> model_;
  std::unique_ptr<Tracker> tracker_;

  // Latest inputs (receipt times on the ROS clock).
  bool have_target_ = false, target_valid_ = false, region_mode_ = false;
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  Region region_;
  ros::Time target_received_, target_stamp_;
  std::string target_problem_;
  bool have_obstacles_ = false, obstacles_valid_ = false;
  std::vector<Obstacle> obstacles_;
  ros::Time obstacles_received_, obstacles_stamp_;
  std::string obstacles_problem_;
  bool have_measured_ = false;
  Eigen::VectorXd measured_;
  ros::Time measured_received_;

  // Output state.
  bool initialized_ = false;   ///< the tracker has been reset to a measured configuration
  bool need_resync_ = true;    ///< restart from the measured configuration at the next good step
  Eigen::VectorXd setpoint_;
  // Timer watchdog (step_on_target): the timer polls kTimerPollsPerPeriod times a period and steps from
  // next_timer_step_ on (ROS time); a target's step pushes it to kTargetSlack periods past one period.
  static constexpr double kTimerPollsPerPeriod = 4.0;
  static constexpr double kTargetSlack = 0.2;
  ros::Time last_step_, next_timer_step_;
  CpuLatencyRequest cpu_latency_;
  TrackingStatus status_;
  Configuration setpoint_msg_;
  TimeJumpDetector jump_;

  ros::Subscriber target_sub_, region_sub_, obstacles_sub_, measured_sub_;
  ros::Publisher setpoint_pub_, status_pub_, markers_pub_;
  ros::ServiceServer ik_srv_, scenario_srv_;
  ros::Timer timer_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::Time last_marker_;
};

}  // namespace continuum_avoidance
