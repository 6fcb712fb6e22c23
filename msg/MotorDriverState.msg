# State of motor_driver_node: the core MotorDriver's state machine (include/continuum_avoidance/core/motor_driver.h,
# doc/motor_protocol.md "Driver safety behaviour"). Published on every change and at the node's state_rate.
# header.stamp: ROS time of the poll that produced it.
std_msgs/Header header
uint8 IDLE=0         # not started
uint8 REFUSED=1      # replay interlock (use_sim_time or refuse_to_open): the port is never opened
uint8 CONNECTING=2   # port open, waiting for the first state frame
uint8 HOLD=3         # connected, motors disabled, waiting for ~enable
uint8 ENABLED=4      # forwarding motor commands
uint8 COMM_LOST=5    # no state frames / link error: not commanding, reconnecting with back-off
uint8 FAULT=6        # a motor error bit: all tendons stopped; ~reset then ~enable
uint8 ESTOP=7        # e-stop latched; ~reset goes to HOLD, never to ENABLED
uint8 SHUTDOWN=8     # stopped and closed
uint8 state
string state_name    # upper-case name of state
string reason        # the last event (core DriverReason name), e.g. "motor_error", "controller_latched"
# ROS time of the last successful enable (zero: never). The controller resets itself once for each new value.
time enable_stamp
bool state_fresh     # the last device state frame is at most comm_lost_periods periods old
uint16 motor_status_or   # OR of every motor's status bits (doc/motor_protocol.md)
# monotonic counters
uint64 states            # state frames accepted
uint64 comm_lost         # COMM_LOST events
uint64 reconnects        # successful reconnects
uint64 commands_sent     # velocity frames forwarded
uint64 commands_rejected # commands rejected (not enabled, stale, NaN, wrong size)
uint64 commands_saturated  # commands with a velocity clipped to max_speed
uint64 command_timeouts  # zero commands sent by the host-side dead-man (no command for command_timeout)
uint64 motor_faults
uint64 estops
string last_error        # the last link error text (empty if none)
