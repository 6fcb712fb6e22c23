# Paper, Sim 2b: a window of four rectangular prisms; the tip follows a heart-shaped path through it.
# Stated by the paper: window 0.48 m x 0.32 m made of four rectangular prisms; heart-shaped path followed through it.
# Gaps filled here (not stated by the paper):
#  - window: outer size 0.48 m x 0.32 m in a horizontal plane at z = 0.2 m (bars 0.05 m wide and 0.04 m thick), so
#    the opening is 0.38 m x 0.22 m; the robot (base at the origin, pointing up) reaches through the opening and its
#    body passes between the bars.
#  - heart: 0.16 m wide, in the horizontal plane z = 0.36 m above the window's centre; 800 targets (about 0.07 m/s).
name: sim2b_window_heart
description: "Sim 2b: heart-shaped path through a window of four prisms"
robot: ../robot.yaml
robot_base: {position: [0.0, 0.0, 0.0], rpy: [0, 0, 0]}
dt: 0.01
safety_margin: 0.005
limits: {max_step: 0.05, max_tip_speed: 0.5}
initial_configuration: [0.3, 0.0, 0.3, 0.0, 0.3, 0.0]
trajectory:
  type: heart
  center: [0.0, 0.0, 0.36]
  size: 0.16
  normal: [0, 0, 1]
  points: 800
obstacles:
  - name: window
    type: composite
    parts:
      - {type: box, size: [0.48, 0.05, 0.04], position: [0.0, 0.135, 0.0]}
      - {type: box, size: [0.48, 0.05, 0.04], position: [0.0, -0.135, 0.0]}
      - {type: box, size: [0.05, 0.22, 0.04], position: [0.215, 0.0, 0.0]}
      - {type: box, size: [0.05, 0.22, 0.04], position: [-0.215, 0.0, 0.0]}
    position: [0.0, 0.0, 0.2]
