#pragma once
/// \file test_util.h
/// \brief Shared helpers for the core tests: Eigen comparisons that print both sides, random configurations,
/// finite differences.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>
#include <sstream>
#include <string>

#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/core/robot_model.h"

namespace continuum_avoidance {
namespace test {

/// \brief gtest assertion: max |A - B| <= tol, printing both matrices on failure (cf. grid_map's gtest_eigen.hpp).
template <typename A, typename B>
::testing::AssertionResult expectNear(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "size mismatch " << a.rows() << "x" << a.cols() << " vs " << b.rows()
                                         << "x" << b.cols();
  const double err = (a - b).cwiseAbs().maxCoeff();
  if (err <= tol && a.allFinite() && b.allFinite()) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os << "max |A - B| = " << err << " > " << tol << "\nA =\n" << a << "\nB =\n" << b;
  return ::testing::AssertionFailure() << os.str();
}

/// \brief The shipped prototype model (config/robot.yaml).
inline RobotModel prototype() { return RobotModel::fromYamlFile(std::string(CA_PACKAGE_DIR) + "/config/robot.yaml"); }

/// \brief A uniform random configuration within the limits: theta in [0, theta_max], phi in [-pi, pi].
/// With probability `p_small` a segment gets theta in [0, 1e-8] (near the straight-pose singularity).
inline Eigen::VectorXd randomConfiguration(const RobotModel& m, std::mt19937& rng, double p_small = 0.0) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Eigen::VectorXd q(m.numJoints());
  for (int k = 0; k < m.numSegments(); ++k) {
    q[2 * k] = U(rng) < p_small ? 1e-8 * U(rng) : m.segment(k).theta_max * U(rng);
    q[2 * k + 1] = M_PI * (2.0 * U(rng) - 1.0);
  }
  return q;
}

/// \brief Uniform random number in [a, b).
inline double uniform(std::mt19937& rng, double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }

/// \brief Random rotation (normalised random quaternion).
inline Eigen::Matrix3d randomRotation(std::mt19937& rng) {
  Eigen::Quaterniond q(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
  return q.normalized().toRotationMatrix();
}

/// \brief Random vector with coordinates uniform in [-s, s].
inline Eigen::Vector3d randomVector(std::mt19937& rng, double s) {
  return Eigen::Vector3d(uniform(rng, -s, s), uniform(rng, -s, s), uniform(rng, -s, s));
}

/// \brief Angular velocity vector w with [w]x = dR R^T from two rotations R(+h), R(-h).
inline Eigen::Vector3d angularDifference(const Eigen::Matrix3d& Rp, const Eigen::Matrix3d& Rm, const Eigen::Matrix3d& R,
                                         double h) {
  const Eigen::Matrix3d W = (Rp - Rm) / (2.0 * h) * R.transpose();
  return Eigen::Vector3d(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)), 0.5 * (W(1, 0) - W(0, 1)));
}

}  // namespace test
}  // namespace continuum_avoidance
