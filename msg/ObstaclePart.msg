# One convex part of an obstacle (see SceneObstacle.msg). Dimensions follow shape_msgs/SolidPrimitive's layout.
uint8 SPHERE=0    # dimensions: [radius] [m]
uint8 BOX=1       # dimensions: [size_x, size_y, size_z] [m], full edge lengths
uint8 CYLINDER=2  # dimensions: [height, radius] [m], axis = local z, centred on the part origin
uint8 CAPSULE=3   # dimensions: [height, radius] [m], height = distance between the cap centres along local z
uint8 CONVEX=4    # dimensions: []; vertices: >= 4 non-coplanar points [m] in the part frame
# shape, one of the constants above
uint8 type
# [m] shape dimensions as listed with the constants
float64[] dimensions
# [m] polytope vertices in the part frame (CONVEX only, else empty)
geometry_msgs/Point[] vertices
# part frame in the obstacle frame (position [m], unit quaternion); identity for a single-part obstacle
geometry_msgs/Pose pose
