// tracker_node: target + obstacles + measured configuration -> setpoint + TrackingStatus (tracker_node.h).
#include "continuum_avoidance/ros/tracker_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "tracker_node");
  continuum_avoidance::TrackerNode node{ros::NodeHandle(), ros::NodeHandle("~")};
  if (!node.init()) return 1;
  ros::spin();
  return 0;
}
