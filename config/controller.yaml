# Dual-loop IMU attitude controller (paper Section II-B, eqs. (9)-(13)); see include/continuum_avoidance/core/attitude_controller.h
# and doc/conventions.md ("Attitude controller"). Every key is required (no silent defaults); the value shown is the default
# the project ships and tests with. Units are SI.
attitude:                     # outer loop: Omega* = kp * rotvec(q_d * q_m^-1), per segment
  kp: 8.0                     # 1/s, attitude gain (default 8.0; the error decays with ~1/kp = 0.125 s)
  max_rate: 2.0               # rad/s, limit on |Omega*| (default 2.0)
rate:                         # middle loop: PI on the end-disk angular-rate error, in the segment's (u, v) rate space
  kp: 0.5                     # -, proportional gain on the rate error (default 0.5)
  ki: 5.0                     # 1/s, integral gain (default 5.0)
  integral_limit: 0.5         # rad/s, limit on the integral term's magnitude per segment (default 0.5)
  max_uv_rate: 3.0            # rad/s, limit on the commanded |(du, dv)/dt| per segment (default 3.0)
motor:                        # inner loop: motor speed PID with feed-forward, u = w_des + kp e + ki int e + kd de/dt
  spool_radius: 0.01          # m, tendon spool radius: tendon rate = -spool_radius * motor speed (default 0.01)
  max_speed: 40.0             # rad/s, limit on |w_des|; all motors are scaled together to keep the tendons coordinated (default 40)
  max_accel: 2000.0           # rad/s^2, limit on |dw_des/dt|, all motors scaled together (default 2000)
  kp: 0.5                     # -, proportional gain (default 0.5)
  ki: 10.0                    # 1/s, integral gain (default 10)
  kd: 0.0                     # s, derivative gain, on the measured speed (default 0: the device's speed loop damps)
  derivative_filter: 0.005    # s, time constant of the derivative's first-order filter (default 0.005)
  integral_limit: 5.0         # rad/s, limit on the integral term per motor (default 5)
  max_command: 45.0           # rad/s, output saturation |u|; must be >= max_speed (default 45)
  max_command_rate: 5000.0    # rad/s^2, output rate limit |du/dt| (default 5000)
pretension:                   # keeps antagonistic tendons taut: a take-up in each segment's own-tendon null space
  take_up: 0.0005             # m, tendon shortening beyond the geometric length (default 0.0005; 0 disables)
  gain: 5.0                   # 1/s, gain of the tautness loop (default 5)
  max_speed: 0.005            # m/s, tendon speed limit of the tautness loop (default 0.005)
guards:                       # inputs that never reach the integrators
  imu_timeout: 0.006          # s, an IMU sample older than this is stale and latches the controller (default 0.006 = 3 periods at 500 Hz)
  max_dt: 0.05                # s, a step more than this after the previous one latches (default 0.05)
  quaternion_norm_tolerance: 0.1  # -, accepted IMU quaternion norm range [1 - tol, 1 + tol]; a zero quaternion is rejected (default 0.1)
  max_imu_rate: 30.0          # rad/s, a gyro reading above this is implausible and latches (default 30)
