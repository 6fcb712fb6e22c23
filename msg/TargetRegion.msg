# Region mode target (the paper's Sim 3): the tip must stay inside an axis-aligned box, with the least change.
# header.stamp: time of the target; header.frame_id: the world frame.
std_msgs/Header header
# [m] centre of the box in the world frame
geometry_msgs/Point center
# [m] full edge lengths of the box along the world axes (each > 0)
geometry_msgs/Vector3 size
