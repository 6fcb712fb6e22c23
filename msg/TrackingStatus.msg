# Outcome of one control step of tracker_node, published with the setpoint of the same step (same header.stamp).
# Status codes: identical to the core's TrackStatus enum (include/continuum_avoidance/core/tracker.h).
uint8 TRACKING=0       # tip error below the tracking tolerance
uint8 BLOCKED=1        # target infeasible because of an obstacle: nearest feasible point
uint8 UNREACHABLE=2    # target outside the workspace or the joint limits: nearest reachable point
uint8 LIMITED=3        # step or tip-speed limits slowed the motion; still converging
uint8 RECOVERING=4     # the start configuration violated the margin: clearance is being increased first
uint8 HOLD=5           # no acceptable solution, or stale inputs: the previous setpoint is kept (text says why)
uint8 INVALID_INPUT=6  # NaN/infinite target or invalid obstacle array: rejected, the setpoint is unchanged
# header.stamp: the control step's time (= the setpoint's stamp); header.frame_id: the world frame
std_msgs/Header header
# one of the constants above
uint8 status
# the constant's name ("TRACKING", ...)
string status_name
# why the status; for HOLD, which input is stale or what failed ("stale obstacles: age 0.61 s > obstacle_timeout 0.5 s")
string text
# true if the corresponding input is older than its timeout (or was never received) at this step
bool target_stale
bool obstacles_stale
bool configuration_stale
# true in region mode (target = region centre, error = distance of the tip to the region)
bool region_mode
# [m] target point in the world frame (region mode: the region's centre); NaN if there is no valid target
geometry_msgs/Point target
# [m] tip position of the setpoint in the world frame
geometry_msgs/Point tip
# [m] |tip - target| (region mode: distance of the tip to the region, 0 inside)
float64 error
# [m] min signed distance of the body of the setpoint to any obstacle at the step's time (+inf without obstacles)
float64 min_clearance
# [m] the safety margin the step was solved with
float64 safety_margin
# name of the obstacle at min_clearance (empty without obstacles)
string closest_obstacle
# [us] wall time of the core tracker step
float64 solve_time_us
# objective evaluations of the step; NLopt result code (0 if NLopt did not run)
int32 evaluations
int32 nlopt_result
# [us] wall time from the arrival of the target used by this step to the publication of the setpoint (-1 for a
# step that was not triggered by a new target)
float64 latency_us
# stamp of the target message used by this step (zero if none)
time target_stamp
# counters since start-up (or the last reset): targets / obstacle arrays rejected as invalid, steps done, HOLD steps
uint32 rejected_targets
uint32 rejected_obstacle_arrays
uint32 steps
uint32 holds
