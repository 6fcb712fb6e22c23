# Bad obstacle_publisher parameters: neither a scenario nor a scene file. The node must refuse to start, naming the key.
world_frame: world
rate: 50.0
