// kinematics_node: configuration -> tf frames, body markers, ForwardKinematics service (kinematics_node.h).
#include "continuum_avoidance/ros/kinematics_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "kinematics_node");
  continuum_avoidance::KinematicsNode node{ros::NodeHandle(), ros::NodeHandle("~")};
  if (!node.init()) return 1;
  ros::spin();
  return 0;
}
