#pragma once
/// \file part_shape.h
/// \brief An obstacle part placed in the world, as a GJK shape: its core plus a swept radius (a sphere is its centre
/// plus its radius, a capsule its segment plus its radius; boxes, cylinders and polytopes have radius 0).

#include <Eigen/Core>

#include "continuum_avoidance/core/gjk.h"
#include "continuum_avoidance/core/obstacle.h"

namespace continuum_avoidance {

/// \brief World-frame core of one obstacle part and its swept radius (for gjk::distance / gjk::penetration).
struct PartShape {
  ShapeType type = ShapeType::Sphere;
  double radius = 0.0;  ///< [m] swept radius (sphere, capsule), 0 otherwise
  gjk::PointShape point;
  gjk::SegmentShape segment;
  gjk::BoxShape box;
  gjk::CylinderShape cylinder;
  gjk::PolytopeShape polytope;

  /// \brief Places `part` with world pose `world` (= obstacle pose at t * part pose). `part` must outlive this
  /// (a polytope refers to its vertices).
  void set(const ConvexPart& part, const Frame& world) {
    type = part.type;
    radius = 0.0;
    switch (part.type) {
      case ShapeType::Sphere:
        point.p = world.p;
        radius = part.radius;
        break;
      case ShapeType::Capsule: {
        const Eigen::Vector3d a = world.R.col(2) * (0.5 * part.height);
        segment.p0 = world.p - a;
        segment.p1 = world.p + a;
        radius = part.radius;
        break;
      }
      case ShapeType::Box:
        box.R = world.R;
        box.p = world.p;
        box.half = 0.5 * part.size;
        break;
      case ShapeType::Cylinder:
        cylinder.R = world.R;
        cylinder.p = world.p;
        cylinder.radius = part.radius;
        cylinder.half_height = 0.5 * part.height;
        break;
      case ShapeType::Convex:
        polytope.R = world.R;
        polytope.p = world.p;
        polytope.v = part.vertices.data();
        polytope.n = static_cast<int>(part.vertices.size());
        polytope.setCentroid();
        break;
    }
  }
  int support(const Eigen::Vector3d& d, Eigen::Vector3d& out) const {
    switch (type) {
      case ShapeType::Sphere: return point.support(d, out);
      case ShapeType::Capsule: return segment.support(d, out);
      case ShapeType::Box: return box.support(d, out);
      case ShapeType::Cylinder: return cylinder.support(d, out);
      case ShapeType::Convex: return polytope.support(d, out);
    }
    out.setZero();
    return 0;
  }
  /// \brief Closest point of a cylinder part to x (gjk::Options::vertex_closure); false for the other shapes and for
  /// x inside.
  bool closestPoint(const Eigen::Vector3d& x, Eigen::Vector3d& q) const {
    return type == ShapeType::Cylinder && cylinder.closestPoint(x, q);
  }
  Eigen::Vector3d center() const {
    switch (type) {
      case ShapeType::Sphere: return point.center();
      case ShapeType::Capsule: return segment.center();
      case ShapeType::Box: return box.center();
      case ShapeType::Cylinder: return cylinder.center();
      case ShapeType::Convex: return polytope.center();
    }
    return Eigen::Vector3d::Zero();
  }
};

}  // namespace continuum_avoidance
