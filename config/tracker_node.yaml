# tracker_node parameters (loaded into the node's private namespace by the launch files).
# Every key is required unless marked "optional"; a missing or invalid key stops the node at start-up naming it.
# robot_file / scenario_file / world_frame are set by the launch files.

rate: 100.0                 # Hz, control rate; the tracker's dt is 1/rate (default: 100)
step_on_target: true        # optional; a new target triggers a step at once, so a target's latency is the solve
                            # time, not up to a period; the timer keeps the rate when targets stop (default: true)
realtime_priority: 0        # optional; SCHED_FIFO priority 1-99 of the node's threads (needs root or CAP_SYS_NICE;
                            # refused: a warning, normal scheduling), 0 = normal scheduling (default: 0)
cpu_dma_latency: -1         # optional; us, CPU wake-up latency requested from the kernel (/dev/cpu_dma_latency,
                            # PM QoS, system-wide) while the node runs: 0 = idle CPUs poll instead of halting (on a
                            # virtual machine a halted vCPU can take milliseconds to wake); needs root, refused: a
                            # warning; -1 = no request (default: -1)
cpu_affinity: -1            # optional; CPU (0-based) all the node's threads are pinned to, e.g. a core kept for the
                            # control loop; no such CPU: a warning, not pinned; -1 = not pinned (default: -1)
target_timeout: 0.2         # s, a target older than this (receipt time): HOLD, "stale target" (default: 0.2)
obstacle_timeout: 0.5       # s, an obstacle array older than this: HOLD, "stale obstacles" (default: 0.5)
configuration_timeout: 0.2  # s, a measured configuration older than this: HOLD, then restart from the measured
                            # configuration when it is fresh again (default: 0.2)
resync_threshold: 0.2       # rad, max |measured - setpoint| in (u, v) before the tracker restarts from the measured
                            # configuration (default: 0.2)

# Tracker (core TrackerOptions). With scenario_file, safety_margin, max_step and max_tip_speed come from the scenario.
safety_margin: 0.005        # m, minimum clearance of the body to every obstacle (default: 0.005)
max_step: 0.05              # rad, bound on |q - q_prev| per (u, v) coordinate per step (default: 0.05)
max_tip_speed: 0.5          # m/s, bound on the tip speed (default: 0.5)
tracking_tolerance: 1.0e-4  # m, tip error below which a step is TRACKING (default: 1e-4)
regularization: 1.0e-6      # m^2/rad^2, weight of 0.5 |q - q_prev|^2 in the objective (default: 1e-6)
max_evaluations: 100        # NLopt maxeval per step (default: 100)
max_time: 0.002             # s, NLopt maxtime per step; must be < 1/rate (default: 0.002)
tendon_stroke: 0.0          # optional; m, |delta_l| bound per tendon, 0 disables it (default: 0)
pieces_per_segment: 10      # optional; convex pieces covering each segment (default: 10, with 32-sided end polygons: <= 0.91 mm over the tube)
broad_phase_cutoff: 0.1     # optional; m, pairs farther apart than this are culled; must be > safety_margin (default: 0.1)
candidate_cutoff: 0.015     # optional; m, pairs farther than this beyond their margin at the start of a step are left
                            # out of the NLP (the post-check of all pairs adds any that is violated) (default: 0.015)
max_resolves: 2             # optional; re-solves with added pairs after a post-check found one violated (default: 2)
