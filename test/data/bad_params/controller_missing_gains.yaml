# Bad controller_node parameters: the gains (~controller, config/controller.yaml) were not loaded. The node must refuse to start.
robot_file: ROBOT_FILE
world_frame: world
setpoint_period: 0.01             # s, each setpoint is ramped to over this time (the tracker's period, 1/rate); its slope is the velocity feed-forward (default 0.01)
measured_configuration_rate: 100.0  # Hz, publication rate of measured_configuration (from the IMUs) for the tracker (default 100)
driver_state_timeout: 0.5         # s, without a driver_state newer than this the driver counts as not ENABLED: no control steps (default 0.5)
state_rate: 50.0
realtime_priority: 0
