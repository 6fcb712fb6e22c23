# A configuration of the n-segment PCC continuum robot (doc/conventions.md), base to tip.
# header.stamp: time the configuration refers to (measured: sample time; setpoint: the control step's end time).
# header.frame_id: the world frame the robot base is given in (see the robot file's `base` pose).
std_msgs/Header header
# [rad] bending angle theta_k of each segment, in [0, theta_max_k]; size n (one per segment)
float64[] theta
# [rad] bending-plane angle phi_k of each segment, in [-pi, pi], measured from the local x axis of segment k's base
# frame; size n
float64[] phi
