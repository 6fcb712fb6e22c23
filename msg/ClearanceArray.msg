# Every (body piece, obstacle part) pair of one configuration.
# header.stamp: the configuration's stamp (obstacles are advanced to it); header.frame_id: the world frame.
std_msgs/Header header
Clearance[] clearances
# [m] min over all pairs (culled pairs contribute their lower bound); +inf without obstacles
float64 min_distance
# index into clearances of the minimum, -1 without obstacles
int32 min_index
