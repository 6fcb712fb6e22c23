# trajectory_publisher parameters (private namespace). scenario_file and world_frame come from the launch.
rate: 0.0                # optional; Hz, publishing rate, 0 = the scenario's 1/dt; the path keeps the scenario's timing (targets interpolated) (default: 0)
loop: false              # optional; restart the trajectory after the last target (default: false)
laps: 1                  # optional; repetitions before ~done is set (ignored with loop) (default: 1)
start_delay: 1.0         # optional; s, wait after the first subscriber appears before the first target (default: 1)
