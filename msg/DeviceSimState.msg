# State of robot_sim (the simulated motor/IMU microcontroller behind a pty, core DeviceSimulator). Test and
# diagnostic use only: the host side never sees this.
std_msgs/Header header
string pty_path          # the pty's slave path (the driver opens this or link_path)
string link_path         # the symlink kept pointing at the current slave
bool enabled             # the device's motors are enabled
bool estop_latched
bool watchdog_tripped    # the device watchdog disabled the motors (no host frame for watchdog_timeout)
uint64 nonzero_commands  # velocity frames with a non-zero target received while enabled
uint64 frames_received
uint64 bad_frames_received
uint64 states_sent
uint64 bytes_received
float64[] motor_targets  # [rad/s] velocity targets the motors follow now (zero when disabled)
float64[] motor_speeds   # [rad/s]
