// motor_driver_node: the tendon-motor link <-> ROS (motor_driver_node.h).
#include "continuum_avoidance/ros/motor_driver_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "motor_driver_node");
  continuum_avoidance::MotorDriverNode node{ros::NodeHandle(), ros::NodeHandle("~")};
  if (!node.init()) return 1;
  ros::spin();
  return 0;  // ~MotorDriverNode sends the stop and closes the port
}
