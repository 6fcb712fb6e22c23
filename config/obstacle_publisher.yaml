# obstacle_publisher parameters (private namespace). scenario_file or scene_file, and world_frame, come from the launch.
rate: 50.0               # Hz, publication rate of the obstacle array (default: 50)
marker_rate: 20.0        # optional; Hz, rate of the obstacle markers (default: 20)
interactive: true        # optional; interactive markers to drag obstacles in rviz (default: true)
