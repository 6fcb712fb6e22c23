// robot_sim_node: setpoint -> measured configuration, optional first-order lag (robot_sim_node.h).
#include "continuum_avoidance/ros/robot_sim_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "robot_sim_node");
  continuum_avoidance::RobotSimNode node{ros::NodeHandle(), ros::NodeHandle("~")};
  if (!node.init()) return 1;
  ros::spin();
  return 0;
}
