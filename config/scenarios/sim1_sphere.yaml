# Paper, Sim 1: one large sphere; a circular tip path part of which lies inside the sphere.
# Stated by the paper: sphere r = 0.13 m at [0.12, 0.11, 0.16]; circle of radius 0.12-0.13 m centred at
# [0.24, 0.24, 0.16] with points inside the sphere.
# Gaps filled here (not stated by the paper):
#  - robot_base: the paper does not give the base pose in this frame. With the base at the origin most of the
#    circle lies beyond the 0.45 m robot's reach, so the robot is mounted 0.15 m below the circle's centre,
#    pointing up; the sphere then sits beside the body and reaches into the circle.
#  - circle radius 0.125 m (the middle of the stated range), in the horizontal plane (normal [0, 0, 1]).
#  - 600 targets per lap at dt = 0.01 s: the tip moves at about 0.13 m/s, below the 0.5 m/s limit.
#  - initial configuration: the robot bent toward the circle's first point, clear of the sphere.
name: sim1_sphere
description: "Sim 1: circle partly inside a sphere (nearest feasible point where the target is inside)"
robot: ../robot.yaml
robot_base: {position: [0.24, 0.24, -0.15], rpy: [0, 0, 0]}
dt: 0.01                      # s
safety_margin: 0.005          # m
limits: {max_step: 0.05, max_tip_speed: 0.5}   # rad per (u, v) coordinate per step, m/s
initial_configuration: [0.2, 0.0, 0.2, 0.0, 0.2, 0.0]
trajectory:
  type: circle
  center: [0.24, 0.24, 0.16]
  radius: 0.125
  normal: [0, 0, 1]
  points: 600
  laps: 1
obstacles:
  - name: sphere
    type: sphere
    radius: 0.13
    position: [0.12, 0.11, 0.16]
