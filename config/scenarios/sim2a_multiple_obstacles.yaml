# Paper, Sim 2a: several obstacles around a tilted circular tip path.
# Stated by the paper: sphere r = 0.07 m at [0.26, 0.20, 0.20]; two cylinders r = 0.1 m, h = 0.3 m; circle r = 0.13 m
# centred at [0.24, 0.24, 0.16] with normal [1, 0, 1].
# Gaps filled here (not stated by the paper):
#  - robot_base: mounted 0.31 m below the circle's centre, pointing up, so that the whole circle is within reach; the
#    sphere is then right above the base and the body must bend around it to reach the circle.
#  - cylinder positions and axes: two vertical cylinders standing on either side of the body (their surfaces 0.1 m
#    from the base axis), so that the body is squeezed between them as it swings around the sphere.
#  - 600 targets per lap at dt = 0.01 s (about 0.14 m/s).
#  - initial configuration: found by sampling for a start clear of every obstacle near the first target (a straight
#    start would be inside the ball).
name: sim2a_multiple_obstacles
description: "Sim 2a: sphere and two cylinders; tilted circle around the sphere"
robot: ../robot.yaml
robot_base: {position: [0.24, 0.24, -0.15], rpy: [0, 0, 0]}
dt: 0.01
safety_margin: 0.005
limits: {max_step: 0.05, max_tip_speed: 0.5}
initial_configuration: [0.329, 2.355, 0.068, 0.437, 1.309, -2.025]   # clear of all obstacles (>= 15 mm), tip 16 mm from the first target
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
    position: [0.04, 0.24, 0.0]
  - name: cylinder_right
    type: cylinder
    radius: 0.1
    height: 0.3
    position: [0.44, 0.24, 0.0]
