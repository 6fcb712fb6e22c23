# Paper, lab experiment: a box beside the robot and a horizontal circle above it.
# Stated by the paper: box at [0, 0.15, 0], 0.4 m high; horizontal circle r = 0.2 m centred at [0, 0, 0.4].
# Gaps filled here (not stated by the paper):
#  - box footprint 0.08 m x 0.08 m, centred at [0, 0.15, 0] (so it spans z = -0.2..0.2 m).
#  - robot_base: [0, 0, 0.05]. With the base at the origin the circle (0.447 m from it) is beyond the reach of a
#    0.45 m robot whose base tangent is vertical; raised by 0.05 m it is within reach.
#  - 800 targets per lap at dt = 0.01 s (about 0.16 m/s).
name: lab_box_circle
description: "Lab: box beside the robot, horizontal circle above it"
robot: ../robot.yaml
robot_base: {position: [0.0, 0.0, 0.05], rpy: [0, 0, 0]}
dt: 0.01
safety_margin: 0.005
limits: {max_step: 0.05, max_tip_speed: 0.5}
initial_configuration: [0.3, 0.0, 0.3, 0.0, 0.3, 0.0]
trajectory:
  type: circle
  center: [0.0, 0.0, 0.4]
  radius: 0.2
  normal: [0, 0, 1]
  points: 800
obstacles:
  - name: box
    type: box
    size: [0.08, 0.08, 0.4]
    position: [0.0, 0.15, 0.0]
