# Every obstacle of the scene at one time. An empty list is a valid scene without obstacles (it still counts as a
# fresh obstacle message for the tracker's obstacle_timeout).
# header.stamp: the time the poses refer to; header.frame_id: the world frame of the poses.
std_msgs/Header header
SceneObstacle[] obstacles
