# motor_driver_node parameters (private namespace; include/continuum_avoidance/ros/motor_driver_node.h). The link
# and its safety timeouts are config/motor_driver.yaml, loaded into ~driver by the launch files (port / CAN interface
# overridden there). With use_sim_time true the node never opens the port (replay interlock).
poll_rate: 1000.0         # Hz, rate of the driver's poll loop (reads state frames, applies the timeouts); >= 2 / driver/state_period (default 1000)
state_rate: 20.0          # Hz, driver_state is republished at this rate, and at once on every change (default 20)
imu_frame_prefix: imu_    # frame_id of the imu_k messages is this prefix + k (default imu_)
auto_enable: false        # true: enable once, at the first connection after start-up (simulation only; never after a fault). Default false: enable with the ~enable service
realtime_priority: 0      # SCHED_FIFO priority 1..99 of the node's threads, 0 = normal scheduling; needs CAP_SYS_NICE or an rtprio limit, else a warning (default 0; sim.launch hil:=true uses 20)
