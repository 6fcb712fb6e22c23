#pragma once
/// \file trajectory_publisher.h
/// \brief trajectory_publisher: a scenario's trajectory -> targets at the scenario's rate (1 / dt) or at `rate`, and
/// the path as a marker.
///
/// The path keeps the scenario's timing at any rate: the scenario's targets are one per dt, and at another `rate` the
/// published target is the linear interpolation along the path at that time (at 500 Hz on a dt = 0.01 s scenario,
/// four points between two of its targets), so that raising the rate does not make the target run faster. Region
/// targets are not interpolated (the region of the last scenario step passed is published).
///
/// Publishes `target` (geometry_msgs/PointStamped; point modes) or `target_region` (TargetRegion; region mode),
/// `trajectory_markers` (MarkerArray, latched: the path, and the current target) and `~done` (std_msgs/Bool,
/// latched: true once the last target has been published). After the end, the last target is repeated (so that the
/// tracker does not see a stale target) unless `loop` restarts the trajectory. Starts `start_delay` [s] after the
/// first subscriber to the target topic appears. A backward time jump restarts the trajectory.

#include <ros/ros.h>

#include <memory>
#include <string>

#include "continuum_avoidance/core/scenario.h"
#include "continuum_avoidance/ros/params.h"
#include "continuum_avoidance/ros/time_jump.h"

namespace continuum_avoidance {

struct TrajectoryPublisherOptions {
  std::string scenario_file;  ///< scenario name (config/scenarios/NAME.yaml) or path; required
  std::string world_frame;    ///< required
  double rate = 0.0;          ///< [Hz] publishing rate; 0: the scenario's 1 / dt (the path's timing is kept)
  bool loop = false;          ///< restart at the first target after the last
  double start_delay = 1.0;   ///< [s] wait after the first subscriber before the first target
  int laps = 1;               ///< repetitions of the trajectory before `done` (loop: ignored)

  static TrajectoryPublisherOptions load(ParamReader& reader);
};

class TrajectoryPublisher {
 public:
  TrajectoryPublisher(ros::NodeHandle nh, ros::NodeHandle pnh);
  bool init();

 private:
  void onTimer(const ros::TimerEvent& e);
  void publishPath();
  void restart();

  ros::NodeHandle nh_, pnh_;
  TrajectoryPublisherOptions opt_;
  Scenario scenario_;
  bool region_ = false;
  double index_ = 0.0;     ///< next target, fractional: between targets the point is interpolated
  double advance_ = 1.0;   ///< index advance per tick: 1 / (rate * dt)
  int lap_ = 0;
  bool done_ = false;
  ros::Time first_subscriber_;
  TimeJumpDetector jump_;
  ros::Publisher target_pub_, markers_pub_, done_pub_;
  ros::Timer timer_;
};

}  // namespace continuum_avoidance
