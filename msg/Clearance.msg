# Signed distance of one (body piece, obstacle part) pair, in the frame of the enclosing ClearanceArray's header.
# index of the body segment (0-based, base to tip) and of the convex piece over the whole body (segment-major)
int32 segment
int32 piece
# name of the obstacle, and the index of its convex part (0 for single-part obstacles)
string obstacle
int32 part
# [m] signed distance: > 0 separation, < 0 penetration depth. For a culled pair: a lower bound (bounding spheres)
float64 distance
# true if the broad phase culled the pair: `distance` is only the bounding-sphere lower bound, no witness points
bool culled
# false if GJK/EPA did not converge (then distance <= 0: reported as in collision)
bool trusted
# [m] witness points in the world frame, on the body piece and on the obstacle part (zero when culled)
geometry_msgs/Point point_on_body
geometry_msgs/Point point_on_obstacle
# unit separation direction in the world frame, from the body toward the obstacle
geometry_msgs/Vector3 normal
