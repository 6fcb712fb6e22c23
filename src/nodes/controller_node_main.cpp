// controller_node: IMUs + setpoint -> motor commands (controller_node.h).
#include "continuum_avoidance/ros/controller_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "controller_node");
  continuum_avoidance::ControllerNode node{ros::NodeHandle(), ros::NodeHandle("~")};
  if (!node.init()) return 1;
  ros::spin();
  return 0;
}
