# Bad obstacle_publisher parameters: a scene with an invalid obstacle (negative radius). The node must refuse to start, naming the key.
world_frame: world
rate: 50.0
scene_file: BAD_SCENE
