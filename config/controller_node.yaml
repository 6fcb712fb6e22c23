# controller_node parameters (private namespace; include/continuum_avoidance/ros/controller_node.h). The gains and
# guards are config/controller.yaml, loaded into ~controller by the launch files. robot_file or scenario_file (the
# robot and its robot_base, which must be the driver's and the device's), and world_frame, come from the launch.
setpoint_period: 0.01             # s, each setpoint is ramped to over this time (the tracker's period, 1/rate); its slope is the velocity feed-forward (default 0.01)
measured_configuration_rate: 100.0  # Hz, publication rate of measured_configuration (from the IMUs) for the tracker (default 100)
driver_state_timeout: 0.5         # s, without a driver_state newer than this the driver counts as not ENABLED: no control steps (default 0.5)
state_rate: 50.0                  # Hz, controller_state rate; it is also published at once on every change of status or latch (default 50)
realtime_priority: 0              # SCHED_FIFO priority 1..99 of the node's threads, 0 = normal scheduling; needs CAP_SYS_NICE or an rtprio limit, else a warning (default 0; sim.launch hil:=true uses 20)
