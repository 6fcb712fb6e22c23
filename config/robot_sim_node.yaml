# robot_sim_node parameters (private namespace): the kinematic robot simulator of sim.launch.
# robot_file or scenario_file (then the initial configuration is the scenario's), and world_frame, come from the launch.
rate: 100.0              # Hz, publication rate of the measured configuration (default: 100)
lag_time_constant: 0.0   # s, first-order lag of the measured configuration behind the setpoint, 0 = none (default: 0)
# initial_configuration: [0.3, 0.0, 0.3, 0.0, 0.3, 0.0]   # rad, theta_1, phi_1, ...; required without scenario_file
