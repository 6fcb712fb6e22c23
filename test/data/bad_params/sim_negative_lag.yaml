# Bad robot_sim_node parameters: a negative lag. The node must refuse to start, naming the key.
robot_file: ROBOT_FILE
world_frame: world
rate: 100.0
lag_time_constant: -0.1
initial_configuration: [0.3, 0.0, 0.3, 0.0, 0.3, 0.0]
