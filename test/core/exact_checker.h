#pragma once
/// \file exact_checker.h
/// \brief An independent clearance checker for tests: samples the exact tube (disks perpendicular to the backbone
/// every 1 mm of arc, each disk sampled on its rim and inner rings) against the exact obstacle shapes (closed-form
/// signed distance functions). It shares nothing with the body cover or the GJK code.

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/core/obstacle.h"

namespace continuum_avoidance {
namespace test {

/// \brief Signed distance [m] from world point x to one convex part of obstacle `o` at time t (closed forms).
inline double exactPartDistance(const Obstacle& o, const ConvexPart& part, double t, const Eigen::Vector3d& x) {
  const Frame W = o.poseAt(t) * part.pose;
  const Eigen::Vector3d p = W.R.transpose() * (x - W.p);  // in the part frame
  switch (part.type) {
    case ShapeType::Sphere:
      return p.norm() - part.radius;
    case ShapeType::Box: {
      const Eigen::Vector3d q = p.cwiseAbs() - 0.5 * part.size;
      return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    }
    case ShapeType::Cylinder: {
      const Eigen::Vector2d dd(std::hypot(p.x(), p.y()) - part.radius, std::abs(p.z()) - 0.5 * part.height);
      return dd.cwiseMax(0.0).norm() + std::min(dd.maxCoeff(), 0.0);
    }
    case ShapeType::Capsule: {
      const double z = std::clamp(p.z(), -0.5 * part.height, 0.5 * part.height);
      return (p - Eigen::Vector3d(0, 0, z)).norm() - part.radius;
    }
    case ShapeType::Convex:
      break;
  }
  throw std::runtime_error("exact checker: convex polytopes are not supported");
}

/// \brief Signed distance of a point to the whole obstacle (minimum over its parts).
inline double exactObstacleDistance(const Obstacle& o, double t, const Eigen::Vector3d& x) {
  double d = HUGE_VAL;
  for (const ConvexPart& p : o.parts) d = std::min(d, exactPartDistance(o, p, t, x));
  return d;
}

/// \brief Minimum over the sampled exact tube of the signed distance to every obstacle at time t [m]
/// (sampling: cross-sections every `ds` of arc, on each 48 rim points plus rings at 2/3 and 1/3 radius and the centre).
inline double exactMinClearance(const RobotModel& model, const Eigen::VectorXd& q, const std::vector<Obstacle>& obs,
                                double t, double ds = 0.001) {
  KinematicsData data(model);
  forwardKinematics(model, data, q, false);
  double best = HUGE_VAL;
  const int ns = static_cast<int>(std::ceil(model.totalLength() / ds));
  for (int i = 0; i <= ns; ++i) {
    const double s = std::min(model.totalLength(), i * ds);
    const Frame F = frameAt(model, data, s);
    const double r = model.segment(model.segmentAt(s)).disk_radius;
    for (const Obstacle& o : obs) {
      // The signed distance is 1-Lipschitz: no point of this disk is closer than sdf(centre) - r, so a disk whose
      // bound cannot lower the minimum found so far is skipped.
      const double dc = exactObstacleDistance(o, t, F.p);
      if (dc - r >= best) continue;
      best = std::min(best, dc);
      for (double frac : {1.0, 2.0 / 3.0, 1.0 / 3.0})
        for (int k = 0; k < 48; ++k) {
          const double a = 2 * M_PI * k / 48;
          const Eigen::Vector3d x = F * Eigen::Vector3d(frac * r * std::cos(a), frac * r * std::sin(a), 0.0);
          best = std::min(best, exactObstacleDistance(o, t, x));
        }
    }
  }
  return best;
}

}  // namespace test
}  // namespace continuum_avoidance
