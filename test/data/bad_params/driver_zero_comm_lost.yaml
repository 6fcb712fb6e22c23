# Bad motor_driver_node parameters: driver/comm_lost_periods 0 (and a typo key). The node must refuse to start, naming both.
poll_rate: 1000.0         # Hz, rate of the driver's poll loop (reads state frames, applies the timeouts); >= 2 / driver/state_period (default 1000)
state_rate: 20.0          # Hz, driver_state is republished at this rate, and at once on every change (default 20)
imu_frame_prefix: imu_    # frame_id of the imu_k messages is this prefix + k (default imu_)
auto_enable: false        # true: enable once, at the first connection after start-up (simulation only; never after a fault). Default false: enable with the ~enable service
poll_rat: 500
realtime_priority: 0
driver:
  transport: serial             # serial | can (default serial)
  serial:
    port: /dev/ttyUSB0          # device path; the simulator's pty link for HIL (default /dev/ttyUSB0)
    baud: 1000000               # bit/s, a standard termios rate; 500 Hz states need >= 2000000 on a real UART, ignored by USB-CDC and ptys (default 1000000)
  can:
    interface: can0             # SocketCAN interface name (used when transport is can; default can0)
  motor_count: 12               # motors the device must report (default 12: one per tendon)
  imu_count: 3                  # IMUs the device must report (default 3: one per segment end disk)
  counts_per_rev: 4096          # encoder counts per spool revolution (default 4096)
  state_period: 0.002           # s, period of the device's state frames (default 0.002 = 500 Hz)
  comm_lost_periods: 0          # missing state periods before COMM_LOST (default 3)
  command_timeout: 0.02         # s, no new command for this long while enabled: the driver sends zeros (default 0.02)
  max_speed: 50.0               # rad/s, velocity commands are saturated to this and counted (default 50)
  connect_timeout: 0.5          # s, after opening the port, wait this long for the first state frame (default 0.5)
  heartbeat_period: 0.01        # s, heartbeat / e-stop repeat period while not commanding; < 0.1 (device watchdog) (default 0.01)
  reconnect_initial: 0.05       # s, first reconnect delay after COMM_LOST, doubled at each failure (default 0.05)
  reconnect_max: 1.0            # s, reconnect delay cap (default 1.0)
  refuse_to_open: false         # never open the port: set true (or use_sim_time) for bag replay (default false)
