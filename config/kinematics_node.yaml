# kinematics_node parameters (private namespace). robot_file or scenario_file, and world_frame, come from the launch.
frame_prefix: "cr_"      # optional; prefix of the tf frames <prefix>base, <prefix>disk_<i>, <prefix>tip; must match
                         # the URDF's (cr_cli urdf --prefix) (default: "cr_")
marker_rate: 30.0        # optional; Hz, maximum rate of the body markers; tf goes out for every message (default: 30)
trail_length: 500        # optional; points of the tip trail, 0 disables it (default: 500)
backbone_samples: 60     # optional; points of the backbone line (default: 60)
