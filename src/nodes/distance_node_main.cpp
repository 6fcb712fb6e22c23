// distance_node: configuration + obstacles -> clearances, witness markers, ComputeDistance (distance_node.h).
#include "continuum_avoidance/ros/distance_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "distance_node");
  continuum_avoidance::DistanceNode node{ros::NodeHandle(), ros::NodeHandle("~")};
  if (!node.init()) return 1;
  ros::spin();
  return 0;
}
