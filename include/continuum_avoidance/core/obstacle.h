#pragma once
/// \file obstacle.h
/// \brief Convex obstacles (sphere, box, cylinder, capsule, convex polytope, composite of convex parts), their
/// motion models, and the YAML scene format (doc/scenario_format.md).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "continuum_avoidance/core/robot_model.h"

namespace YAML {
class Node;
}

namespace continuum_avoidance {

/// \brief Shape of one convex obstacle part.
enum class ShapeType { Sphere, Box, Cylinder, Capsule, Convex };

/// \brief Lower-case name as used in scene files ("sphere", "box", ...).
const char* shapeTypeName(ShapeType t);

/// \brief One convex part, in its obstacle's frame.
struct ConvexPart {
  ShapeType type = ShapeType::Sphere;
  double radius = 0.0;                       ///< [m] sphere, cylinder, capsule
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< [m] full edge lengths (box)
  double height = 0.0;                       ///< [m] along local z (cylinder; capsule: between cap centres)
  std::vector<Eigen::Vector3d> vertices;     ///< [m] convex polytope vertices in the part frame
  Frame pose;                                ///< part frame in the obstacle frame (identity for a simple obstacle)
  double bounding_radius = 0.0;              ///< [m] radius of a sphere about the part origin containing the part
};

/// \brief How an obstacle's position moves with time t [s] (orientation stays fixed).
struct MotionModel {
  enum class Type { None, Linear, Oscillate, Waypoints };
  Type type = Type::None;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();   ///< [m/s] linear
  Eigen::Vector3d amplitude = Eigen::Vector3d::Zero();  ///< [m] oscillate: p(t) = p0 + amplitude sin(2 pi f t + phase)
  double frequency = 0.0;                               ///< [Hz] oscillate
  double phase = 0.0;                                   ///< [rad] oscillate
  std::vector<double> times;                            ///< [s] waypoints, strictly increasing
  std::vector<Eigen::Vector3d> positions;               ///< [m] waypoints (absolute positions; piecewise linear, holds the last)

  /// \brief Position of the obstacle origin at time t given its nominal position p0.
  Eigen::Vector3d positionAt(const Eigen::Vector3d& p0, double t) const;
  /// \brief Velocity [m/s] of the obstacle origin at time t.
  Eigen::Vector3d velocityAt(double t) const;
  /// \brief Upper bound of |velocity| over all t [m/s] (for margins over a control period).
  double maxSpeed() const;
};

/// \brief A named obstacle: one convex part, or several (composite), with a pose and an optional motion.
struct Obstacle {
  std::string name;
  bool composite = false;
  std::vector<ConvexPart> parts;
  Frame pose;           ///< obstacle frame in the world at t = 0 (or the nominal pose for waypoints)
  MotionModel motion;

  /// \brief The obstacle frame in the world at time t.
  Frame poseAt(double t) const;
  /// \brief Linear velocity [m/s] at time t.
  Eigen::Vector3d velocityAt(double t) const { return motion.velocityAt(t); }
  /// \brief Radius of a sphere about the obstacle origin that contains every part [m].
  double boundingRadius() const;
};

/// \brief A loaded scene: the valid obstacles, and one message per rejected obstacle ("name.field: problem").
struct Scene {
  std::vector<Obstacle> obstacles;
  std::vector<std::string> rejected;
};

/// \brief Radius of a sphere about the part origin (in the part frame) that contains the part, computed from its
/// shape data [m].
double computePartBoundingRadius(const ConvexPart& part);

/// \brief Part builders (part frame = identity, bounding radius filled in). Sizes are not checked here:
/// validateObstacle() does that.
ConvexPart spherePart(double radius);
ConvexPart boxPart(const Eigen::Vector3d& size);
ConvexPart cylinderPart(double radius, double height);
ConvexPart capsulePart(double radius, double height);
ConvexPart convexPart(const std::vector<Eigen::Vector3d>& vertices);

/// \brief Builds an obstacle from parts (composite if more than one) and fills every part's bounding radius.
Obstacle makeObstacle(const std::string& name, std::vector<ConvexPart> parts, const Frame& pose,
                      const MotionModel& motion = MotionModel());

/// \brief Validates one obstacle (sizes positive and finite, >= 4 non-coplanar vertices, finite pose, unique part
/// data, motion parameters finite, waypoint times increasing). Returns the problems found ("field: problem").
std::vector<std::string> validateObstacle(const Obstacle& o);

/// \brief Parses one obstacle map (see doc/scenario_format.md). Throws ConfigError(source, problems) naming the
/// obstacle and the field; `index` is its position in the list (for unnamed obstacles).
Obstacle parseObstacle(const YAML::Node& node, int index, const std::string& source);

/// \brief Parses the `obstacles:` list of a scene or scenario file. Invalid obstacles are skipped and reported in
/// Scene::rejected; the rest still load. A missing or non-list `obstacles` key throws ConfigError; an empty list is
/// a valid empty scene. Duplicate names are rejected (the second one).
Scene parseScene(const YAML::Node& root, const std::string& source);

/// \brief Loads a scene file (YAML with a top-level `obstacles:` list).
Scene loadSceneFile(const std::string& path);

}  // namespace continuum_avoidance
