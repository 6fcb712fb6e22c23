// robot_sim: the simulated motor/IMU microcontroller on a pty, for hardware-in-the-loop runs (device_sim_node.h).
#include "continuum_avoidance/ros/device_sim_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "robot_sim");
  continuum_avoidance::DeviceSimNode node{ros::NodeHandle(), ros::NodeHandle("~")};
  if (!node.init()) return 1;
  ros::spin();
  return 0;
}
