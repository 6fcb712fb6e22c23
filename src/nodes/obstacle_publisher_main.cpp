// obstacle_publisher: scenario/scene file -> obstacles, markers, interactive markers (obstacle_publisher.h).
#include "continuum_avoidance/ros/obstacle_publisher.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "obstacle_publisher");
  continuum_avoidance::ObstaclePublisher node{ros::NodeHandle(), ros::NodeHandle("~")};
  if (!node.init()) return 1;
  ros::spin();
  return 0;
}
