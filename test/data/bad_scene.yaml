# A scene with one invalid obstacle (negative radius): obstacle_publisher must refuse it (a scene must load exactly
# as written).
obstacles:
  - {name: ok_box, type: box, size: [0.1, 0.1, 0.1], position: [0.3, 0.0, 0.1]}
  - {name: ball, type: sphere, radius: -0.05, position: [0.2, 0.2, 0.2]}
