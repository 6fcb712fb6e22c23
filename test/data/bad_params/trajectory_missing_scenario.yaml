# Bad trajectory_publisher parameters: a scenario file that does not exist. The node must refuse to start, naming the key.
scenario_file: /nonexistent/scenario.yaml
world_frame: world
