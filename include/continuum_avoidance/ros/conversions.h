#pragma once
/// \file conversions.h
/// \brief Message <-> core conversions, with validation at the boundary: a NaN, a wrong size, an out-of-range
/// angle, a zero quaternion or an invalid obstacle is rejected with a message naming the field, never clamped.

#include <geometry_msgs/Point.h>
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <geometry_msgs/Vector3.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include <continuum_avoidance/ClearanceArray.h>
#include <continuum_avoidance/Configuration.h>
#include <continuum_avoidance/ObstacleArray.h>
#include <continuum_avoidance/TrackingStatus.h>

#include "continuum_avoidance/core/distance.h"
#include "continuum_avoidance/core/obstacle.h"
#include "continuum_avoidance/core/robot_model.h"
#include "continuum_avoidance/core/tracker.h"

namespace continuum_avoidance {

/// \brief Tolerance [rad] on theta in [0, theta_max] when reading a configuration (round-off of a published value).
constexpr double kThetaTolerance = 1e-9;

/// \brief q = [theta_1, phi_1, ...] from a Configuration message. Returns false and says why for a wrong size, a
/// non-finite value or theta outside [0, theta_max] (by more than kThetaTolerance; within it, theta is clamped).
bool configurationFromMsg(const RobotModel& model, const Configuration& msg, Eigen::VectorXd& q, std::string& why);
/// \brief Fills theta/phi of `msg` from q (header untouched).
void configurationToMsg(const Eigen::VectorXd& q, Configuration& msg);

geometry_msgs::Point toPoint(const Eigen::Vector3d& p);
geometry_msgs::Vector3 toVector3(const Eigen::Vector3d& v);
Eigen::Vector3d fromPoint(const geometry_msgs::Point& p);
Eigen::Vector3d fromVector3(const geometry_msgs::Vector3& v);
geometry_msgs::Pose toPose(const Frame& f);
geometry_msgs::Transform toTransform(const Frame& f);
/// \brief Frame from a Pose; false (and why) for a non-finite value or a quaternion whose norm is not within 1e-3
/// of 1 (a zero quaternion is never turned into the identity). The quaternion is renormalised.
bool fromPose(const geometry_msgs::Pose& pose, Frame& f, std::string& why);

/// \brief True if all three coordinates are finite.
bool isFinite(const geometry_msgs::Point& p);

/// \brief One obstacle message -> a core obstacle, with the motion model `linear` from twist.linear (time 0 =
/// the array's stamp). Structural problems (unknown type, wrong number of dimensions, bad pose) and every problem of
/// validateObstacle() are appended to `problems` as "NAME.field: problem"; returns false if there is any.
bool obstacleFromMsg(const SceneObstacle& msg, Obstacle& out, std::vector<std::string>& problems);
/// \brief A whole array: every obstacle must be valid and names unique and non-empty (a rejected array is
/// rejected as a whole: acting on part of a scene could ignore a real obstacle).
bool obstaclesFromMsg(const ObstacleArray& msg, std::vector<Obstacle>& out, std::vector<std::string>& problems);
/// \brief A core obstacle at time t [s] -> message (pose and linear velocity at t).
void obstacleToMsg(const Obstacle& o, double t, SceneObstacle& msg);
/// \brief Radius of a sphere about the part origin (in the part frame) containing the part [m].
double partBoundingRadius(const ConvexPart& part);

/// \brief A distance query result -> ClearanceArray (header untouched).
void clearancesToMsg(const DistanceResult& r, const std::vector<Obstacle>& obstacles, ClearanceArray& msg);

/// \brief Fills the step fields of a TrackingStatus from a core step result (header, staleness, counters and
/// latency are the node's).
void stepResultToMsg(const StepResult& r, TrackingStatus& msg);

/// \brief "a; b; c" of at most `max_items` items (and "... (N more)").
std::string joinProblems(const std::vector<std::string>& problems, size_t max_items = 5);

}  // namespace continuum_avoidance
