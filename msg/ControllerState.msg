# State of controller_node (the core AttitudeController, include/continuum_avoidance/core/attitude_controller.h).
# header.stamp: time of the control step (the stamp of the motor_states message it ran on).
std_msgs/Header header
# status of the last step (core ControllerStatus)
uint8 OK=0
uint8 FIRST_STEP=1
uint8 DT_NON_POSITIVE=2
uint8 DT_TOO_LARGE=3
uint8 SETPOINT_INVALID=4
uint8 IMU_INVALID=5
uint8 IMU_STALE=6
uint8 MOTOR_STATE_INVALID=7
uint8 LATCHED=8
uint8 IDLE=255        # no step: the driver is not ENABLED (or no state yet)
uint8 status
string status_name
bool latched          # a fault latched: zero commands until the next enable (which resets the controller)
string latched_cause  # status name of the latching fault ("" if not latched)
int32 bad_index       # segment / IMU / motor index of the fault (-1: none)
# The MotorDriverState.enable_stamp at which the controller last reset (zero: never). The driver acts on `latched` only
# once this equals its own enable_stamp (a controller that has not yet seen the new enable is not judged).
time reset_for_enable
float64[] attitude_error  # [rad] |e_k| per segment (the multiplicative attitude error)
uint64 steps
uint64 ok_steps
uint64 latches
uint64 setpoints_rejected # invalid setpoint messages (each one latches the controller)
