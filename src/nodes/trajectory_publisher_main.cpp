// trajectory_publisher: scenario trajectory -> targets and the path marker (trajectory_publisher.h).
#include "continuum_avoidance/ros/trajectory_publisher.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "trajectory_publisher");
  continuum_avoidance::TrajectoryPublisher node{ros::NodeHandle(), ros::NodeHandle("~")};
  if (!node.init()) return 1;
  ros::spin();
  return 0;
}
