# Paper, Sim 3: region mode. The tip must stay in a 0.1 m cube while a moving ball pushes into the body, which gives
# way.
# Stated by the paper: region = 0.1 m cube centred at [0, 0, 0.4]; tip starting at [0, 0, 0.4]; a moving ball that
# pushes into the body.
# Gaps filled here (not stated by the paper):
#  - initial configuration: the tip at [0, 0, 0.4] with a gentle S-bend (the straight robot's tip is at z = 0.45).
#  - ball: r = 0.05 m, starting at [0.25, 0, 0.2] and moving at 0.05 m/s along -x for 4 s, through where the
#    straight body was, then holding (waypoints motion).
#  - 500 steps at dt = 0.01 s (5 s).
name: sim3_dynamic_ball
description: "Sim 3: tip held in a region while a ball pushes into the body"
robot: ../robot.yaml
robot_base: {position: [0.0, 0.0, 0.0], rpy: [0, 0, 0]}
dt: 0.01
safety_margin: 0.005
limits: {max_step: 0.05, max_tip_speed: 0.5}
initial_configuration: [0.45, 0.0, 0.9, 3.14159265, 0.45, 0.0]
trajectory:
  type: region
  center: [0.0, 0.0, 0.4]
  size: [0.1, 0.1, 0.1]
  steps: 500
obstacles:
  - name: ball
    type: sphere
    radius: 0.05
    position: [0.25, 0.0, 0.2]
    motion:
      type: waypoints
      times: [0.0, 4.0]
      positions: [[0.25, 0.0, 0.2], [0.05, 0.0, 0.2]]
