# Bad tracker_node parameters: a timeout that is not a number. The node must refuse to start, naming the key.
world_frame: "world"
rate: 100.0
target_timeout: 0.2
obstacle_timeout: "half a second"
configuration_timeout: 0.2
resync_threshold: 0.2
safety_margin: 0.005
max_step: 0.05
max_tip_speed: 0.5
tracking_tolerance: 1.0e-4
regularization: 1.0e-6
max_evaluations: 100
max_time: 0.002
robot_file: "ROBOT_FILE"
