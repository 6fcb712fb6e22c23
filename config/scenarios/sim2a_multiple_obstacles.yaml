# Paper, Sim 2a: several obstacles around a tilted circular tip path.
# Stated by the paper: sphere r = 0.07 m at [0.26, 0.20, 0.20]; two cylinders r = 0.1 m, h = 0.3 m; circle r = 0.13 m
# centred at [0.24, 0.24, 0.16] with normal [1, 0, 1].
# Gaps filled here (not stated by the paper):
#  - robot_base: the base pose is not given. The robot is mounted facing the circle's plane, on the side opposite
#    the sphere: 0.33 m from the circle's centre along -normal, its axis along the normal (pitch 45 deg). With the
#    base at the origin half of the circle would be out of reach.
#  - cylinder positions and axes: parallel to the robot's axis, 0.12 m along it from the base, 0.28 m to either side
#    (their surfaces 0.18 m from the robot's axis), so that the body swings between them while the tip circles in
#    front of the sphere, which sits 0.042 m behind the circle's plane and blocks the arc nearest to it. (Closer
#    pillars, 0.20-0.22 m to either side, trap this local IK against a pillar for most of the lap: see the README.)
#  - 600 targets per lap at dt = 0.01 s (about 0.14 m/s).
name: sim2a_multiple_obstacles
description: "Sim 2a: sphere and two cylinders; tilted circle in front of the sphere"
robot: ../robot.yaml
robot_base: {position: [0.0067, 0.24, -0.0733], rpy: [0, 0.7853981634, 0]}
dt: 0.01                      # s
safety_margin: 0.005          # m
limits: {max_step: 0.05, max_tip_speed: 0.5}   # rad per (u, v) coordinate per step, m/s
initial_configuration: [0.2, 0.0, 0.2, 0.0, 0.2, 0.0]
trajectory:
  type: circle
  center: [0.24, 0.24, 0.16]
  radius: 0.13
  normal: [1, 0, 1]
  points: 600
  laps: 1
obstacles:
  - name: ball
    type: sphere
    radius: 0.07
    position: [0.26, 0.20, 0.20]
  - name: cylinder_left
    type: cylinder
    radius: 0.1
    height: 0.3
    position: [0.0916, 0.5200, 0.0116]
    rpy: [0, 0.7853981634, 0]
  - name: cylinder_right
    type: cylinder
    radius: 0.1
    height: 0.3
    position: [0.0916, -0.0400, 0.0116]
    rpy: [0, 0.7853981634, 0]
