# Bad kinematics_node parameters: world_frame is missing. The node must refuse to start, naming the key.
robot_file: ROBOT_FILE
