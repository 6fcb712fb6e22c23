# Example scene: every obstacle shape, a composite (the paper's window of four rectangular prisms) and every motion
# model. Format: doc/scenario_format.md. Units: m, s, rad. World frame = the robot's world frame (config/robot.yaml).
obstacles:
  - name: ball                  # a sphere moving at constant velocity
    type: sphere
    radius: 0.05                # m
    position: [0.26, 0.20, 0.20]  # m, centre at t = 0
    motion: {type: linear, velocity: [0.0, -0.02, 0.0]}   # m/s
  - name: crate                 # a box, rotated 0.3 rad about z
    type: box
    size: [0.10, 0.08, 0.12]    # m, full edge lengths along the local x, y, z axes
    position: [-0.25, 0.05, 0.15]
    rpy: [0.0, 0.0, 0.3]        # rad, roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll))
  - name: post                  # a cylinder oscillating along x: p(t) = p0 + amplitude sin(2 pi f t + phase)
    type: cylinder
    radius: 0.03                # m
    height: 0.40                # m, along the local z axis, centred on the position
    position: [0.0, -0.25, 0.20]
    motion: {type: oscillate, amplitude: [0.04, 0.0, 0.0], frequency: 0.2, phase: 0.0}  # m, Hz, rad
  - name: rod                   # a capsule lying along the world x axis (local z rotated by pitch = pi/2)
    type: capsule
    radius: 0.02                # m
    height: 0.20                # m, distance between the two cap centres (local z)
    quaternion: [0.0, 0.7071067811865476, 0.0, 0.7071067811865476]  # [x, y, z, w], unit
    position: [0.15, -0.15, 0.45]
  - name: wedge                 # a convex polytope (its vertices' convex hull) following waypoints
    type: convex
    vertices: [[0.0, 0.0, 0.0], [0.06, 0.0, 0.0], [0.0, 0.06, 0.0], [0.0, 0.0, 0.06], [0.05, 0.05, 0.05]]  # m, obstacle frame
    motion: {type: waypoints, times: [0.0, 5.0, 10.0], positions: [[-0.2, -0.2, 0.5], [-0.1, -0.2, 0.5], [-0.1, -0.1, 0.5]]}  # s, m (absolute; holds the last)
  - name: window                # the paper's window: four rectangular prisms framing a 0.14 m x 0.14 m opening
    type: composite
    position: [0.0, 0.30, 0.30] # m, centre of the opening; the window lies in the obstacle's x-z plane
    rpy: [0.0, 0.0, 0.0]
    parts:                      # each part is given in the obstacle frame
      - {type: box, size: [0.22, 0.04, 0.04], position: [0.0, 0.0, 0.09]}    # top bar
      - {type: box, size: [0.22, 0.04, 0.04], position: [0.0, 0.0, -0.09]}   # bottom bar
      - {type: box, size: [0.04, 0.04, 0.14], position: [0.09, 0.0, 0.0]}    # right post
      - {type: box, size: [0.04, 0.04, 0.14], position: [-0.09, 0.0, 0.0]}   # left post
