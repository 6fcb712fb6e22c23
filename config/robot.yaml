# The reference prototype: a three-segment, 0.45 m, 12-tendon continuum robot with an IMU on each segment's end disk.
# Every key is required per segment (no silent defaults); units are SI except tendon angles (degrees).
name: prototype_3seg

base:                        # pose of the first segment's base frame in the world frame
  position: [0.0, 0.0, 0.0]  # m (default [0, 0, 0])
  rpy: [0.0, 0.0, 0.0]       # rad, roll-pitch-yaw (or quaternion: [x, y, z, w]); default identity

segments:                    # from the base to the tip; any number of segments >= 1
  - length: 0.15             # m, backbone arc length L
    disk_radius: 0.032       # m, disk radius = body tube radius (64 mm diameter disks)
    disk_count: 6            # disks of this segment, at arc j*L/disk_count, j = 1..disk_count (18 in all)
    tendon_hole_radius: 0.027  # m, distance of the tendon holes from the backbone (<= disk_radius)
    tendon_angles_deg: [0, 90, 180, 270]  # deg from the local x axis, tendons that end on this segment's end disk
    theta_max: 2.0           # rad, bending limit: theta in [0, theta_max], at most pi
  - length: 0.15
    disk_radius: 0.032
    disk_count: 6
    tendon_hole_radius: 0.027
    tendon_angles_deg: [30, 120, 210, 300]
    theta_max: 2.0
  - length: 0.15
    disk_radius: 0.032
    disk_count: 6
    tendon_hole_radius: 0.027
    tendon_angles_deg: [60, 150, 240, 330]
    theta_max: 2.0
