# distance_node parameters (private namespace). robot_file or scenario_file, and world_frame, come from the launch.
safety_margin: 0.005     # m, colours the witness lines: red at or below it, green from 4 x margin (default: 0.005)
obstacle_timeout: 0.5    # s, obstacles older than this are not used: no clearances are published (default: 0.5)
max_rate: 100.0          # optional; Hz, at most this many clearance arrays per second (default: 100)
pieces_per_segment: 10   # optional; convex pieces covering each segment (default: 10, with 32-sided end polygons: <= 0.91 mm over the tube)
broad_phase_cutoff: 0.1  # optional; m, pairs whose bounding spheres are farther apart are culled (default: 0.1)
warm_start: false        # optional; GJK warm start from each pair's previous query: faster, but a result then depends
                         # on the query history (within 1e-9 m, and whether a pair beyond the cut-off is reported
                         # culled), so a replayed bag no longer reproduces the recorded /clearances (default: false)
