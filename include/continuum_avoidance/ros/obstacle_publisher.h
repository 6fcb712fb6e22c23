#pragma once
/// \file obstacle_publisher.h
/// \brief obstacle_publisher: a scenario or scene file -> `obstacles` (ObstacleArray) at `rate`, with moving
/// obstacles advanced in ROS time (t = 0 at the first publication; a backward time jump restarts it), the
/// `obstacle_markers` (MarkerArray) and interactive markers (server `obstacle_interaction`) that let a user drag
/// an obstacle in rviz: the drag offset is added to the obstacle's position from then on.

#include <interactive_markers/interactive_marker_server.h>
#include <ros/ros.h>

#include <memory>
#include <string>
#include <vector>

#include <continuum_avoidance/ObstacleArray.h>

#include "continuum_avoidance/core/obstacle.h"
#include "continuum_avoidance/ros/params.h"
#include "continuum_avoidance/ros/time_jump.h"

namespace continuum_avoidance {

struct ObstaclePublisherOptions {
  std::string scenario_file;  ///< scenario name or path (its obstacles); one of scenario_file / scene_file
  std::string scene_file;     ///< scene file (doc/scenario_format.md)
  std::string world_frame;    ///< required
  double rate = 50.0;         ///< [Hz] publication rate; required
  double marker_rate = 20.0;  ///< [Hz] rate of the markers
  bool interactive = true;    ///< offer interactive markers to drag obstacles

  static ObstaclePublisherOptions load(ParamReader& reader);
};

class ObstaclePublisher {
 public:
  ObstaclePublisher(ros::NodeHandle nh, ros::NodeHandle pnh);
  bool init();

 private:
  void onTimer(const ros::TimerEvent& e);
  void onFeedback(const visualization_msgs::InteractiveMarkerFeedbackConstPtr& fb);
  void makeInteractiveMarkers();
  /// The obstacles with the drag offsets applied (poses at time 0 of their motion).
  std::vector<Obstacle> current() const;

  ros::NodeHandle nh_, pnh_;
  ObstaclePublisherOptions opt_;
  std::vector<Obstacle> obstacles_;
  std::vector<Eigen::Vector3d> offsets_;  ///< [m] drag offsets, one per obstacle
  ros::Time t0_;
  ros::Time last_markers_;
  TimeJumpDetector jump_;
  ros::Publisher pub_, markers_pub_;
  ros::Timer timer_;
  std::unique_ptr<interactive_markers::InteractiveMarkerServer> server_;
  ObstacleArray msg_;
};

}  // namespace continuum_avoidance
