#pragma once
/// \file fcl_util.h
/// \brief Test/benchmark helpers that wrap shapes as FCL geometry (FCL is a test and benchmark dependency only).

#include <fcl/fcl.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace continuum_avoidance {
namespace test {

/// \brief Triangles (outward, counter-clockwise) of the convex hull of `pts` by brute force: every triple whose
/// plane has all points on one side. O(n^4), for small test polytopes; coplanar point sets give extra (harmless)
/// triangles inside hull faces.
inline std::vector<int> hullTriangles(const std::vector<Eigen::Vector3d>& pts, int& num_faces) {
  std::vector<int> faces;
  num_faces = 0;
  const int n = static_cast<int>(pts.size());
  double scale = 0.0;
  for (const auto& p : pts) scale = std::max(scale, p.cwiseAbs().maxCoeff());
  const double eps = 1e-12 * std::max(scale, 1e-3);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k) {
        Eigen::Vector3d nn = (pts[j] - pts[i]).cross(pts[k] - pts[i]);
        if (nn.norm() < 1e-15) continue;
        nn.normalize();
        bool pos = false, neg = false;
        for (int l = 0; l < n && !(pos && neg); ++l) {
          const double s = nn.dot(pts[l] - pts[i]);
          pos = pos || s > eps;
          neg = neg || s < -eps;
        }
        if (pos && neg) continue;
        faces.push_back(3);
        if (pos) {  // others on the + side: the outward normal is -nn, reverse the order
          faces.push_back(i), faces.push_back(k), faces.push_back(j);
        } else {
          faces.push_back(i), faces.push_back(j), faces.push_back(k);
        }
        ++num_faces;
      }
  return faces;
}

/// \brief An FCL convex polytope from a vertex list (local frame).
inline std::shared_ptr<fcl::Convexd> fclConvex(const std::vector<Eigen::Vector3d>& pts) {
  int nf = 0;
  auto faces = std::make_shared<std::vector<int>>(hullTriangles(pts, nf));
  auto verts = std::make_shared<std::vector<fcl::Vector3d>>(pts.begin(), pts.end());
  return std::make_shared<fcl::Convexd>(verts, nf, faces);
}

/// \brief fcl::Transform3d from a rotation and a translation.
inline fcl::Transform3d fclPose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  fcl::Transform3d T = fcl::Transform3d::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

/// \brief fcl::distance between two placed shapes (signed if `signed_distance`), with nearest points.
inline double fclDistance(const std::shared_ptr<fcl::CollisionGeometryd>& a, const fcl::Transform3d& Ta,
                          const std::shared_ptr<fcl::CollisionGeometryd>& b, const fcl::Transform3d& Tb,
                          bool signed_distance, fcl::GJKSolverType solver = fcl::GST_LIBCCD,
                          double tolerance = 1e-6) {
  fcl::CollisionObjectd oa(a, Ta), ob(b, Tb);
  fcl::DistanceRequestd req(true, signed_distance, 0.0, 0.0, tolerance, solver);
  fcl::DistanceResultd res;
  fcl::distance(&oa, &ob, req, res);
  return res.min_distance;
}

}  // namespace test
}  // namespace continuum_avoidance
