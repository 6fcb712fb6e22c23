# Bad distance_node parameters: obstacle_timeout is missing. The node must refuse to start, naming the key.
robot_file: ROBOT_FILE
world_frame: world
safety_margin: 0.005
