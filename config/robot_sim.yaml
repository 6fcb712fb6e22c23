# robot_sim parameters (private namespace; include/continuum_avoidance/ros/device_sim_node.h): the simulated motor/IMU
# microcontroller on a pty for hardware-in-the-loop runs. scenario_file (robot and initial configuration) or
# robot_file + initial_configuration, world_frame and link_path come from the launch. Values that must agree with
# the host side: counts_per_rev (driver/counts_per_rev), spool_radius (controller motor/spool_radius), state_period
# (driver/state_period).
step_period: 0.0005          # s, longest sleep of the pty thread between simulator steps (it also wakes on host bytes) (default 0.0005)
publish_rate: 100.0          # Hz, rate of ~true_configuration and ~state (default 100)
motor_time_constant: 0.01    # s, first-order time constant of every motor's speed response (default 0.01)
max_motor_speed: 60.0        # rad/s, device-side motor speed limit (default 60)
counts_per_rev: 4096         # encoder counts per spool revolution (default 4096)
spool_radius: 0.01           # m, tendon spool radius (default 0.01)
state_period: 0.002          # s, period of the unsolicited state frames (default 0.002 = 500 Hz)
reply_to_commands: true      # also send a state frame in reply to every velocity command (default true)
watchdog_timeout: 0.1        # s, the device disables its motors when no host frame arrives for this long (default 0.1)
physics_step: 0.0005         # s, integration sub-step; <= state_period (default 0.0005)
imu_orientation_noise: 0.0002  # rad, standard deviation of the IMU orientation noise per axis (default 0.0002)
imu_rate_noise: 0.002        # rad/s, standard deviation of the gyro noise per axis (default 0.002)
imu_rate_bias: [0.0, 0.0, 0.0]         # rad/s, gyro bias in the IMU frame (default zero)
imu_orientation_bias: [0.0, 0.0, 0.0]  # rad, orientation bias as a rotation vector (default zero)
slack_tolerance: 0.0002      # m, a tendon longer than its path by more than this reports slack (default 0.0002)
seed: 1                      # random seed of the noise (default 1)
realtime_priority: 0         # SCHED_FIFO priority 1..99 of the node's threads (the pty thread too), 0 = normal scheduling; a warning if refused (default 0; sim.launch hil:=true uses 20)
