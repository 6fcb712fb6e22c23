# (Named SceneObstacle, not Obstacle: generated messages live in namespace continuum_avoidance, where the core
# already defines struct Obstacle.)
# A named convex obstacle (a composite obstacle, such as the paper's window, is a list of convex parts).
# Frames: `pose` and `twist` are expressed in the frame of the enclosing ObstacleArray's header (the world frame),
# at the ObstacleArray's header.stamp.
uint8 SPHERE=0     # single part; dimensions: [radius] [m]
uint8 BOX=1        # single part; dimensions: [size_x, size_y, size_z] [m], full edge lengths
uint8 CYLINDER=2   # single part; dimensions: [height, radius] [m], axis = obstacle z
uint8 CAPSULE=3    # single part; dimensions: [height, radius] [m], height between cap centres along obstacle z
uint8 CONVEX=4     # single part; vertices: >= 4 non-coplanar points [m] in the obstacle frame
uint8 COMPOSITE=5  # dimensions and vertices unused; `parts` lists the convex parts in the obstacle frame
# unique, non-empty name (used in TrackingStatus.closest_obstacle and Clearance.obstacle)
string name
# shape, one of the constants above
uint8 type
# [m] dimensions of a single-part obstacle as listed with the constants (empty for COMPOSITE)
float64[] dimensions
# [m] polytope vertices in the obstacle frame (CONVEX only, else empty)
geometry_msgs/Point[] vertices
# parts in the obstacle frame (COMPOSITE only, at least one, else empty)
ObstaclePart[] parts
# obstacle frame in the world frame at header.stamp (position [m], unit quaternion)
geometry_msgs/Pose pose
# velocity of the obstacle origin in the world frame at header.stamp: linear [m/s]; angular [rad/s] is ignored by
# the tracker (orientations are held fixed over a prediction, as in the core's motion models)
geometry_msgs/Twist twist
