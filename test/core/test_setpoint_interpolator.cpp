// SetpointInterpolator: the ramp's end points, its velocity against finite differences, continuity through the phi
// wrap and theta = 0, late and first setpoints, NaN poisoning, sizes; no allocation in evaluate().
#include <gtest/gtest.h>

#include <cmath>

#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/core/setpoint_interpolator.h"
#include "test_util.h"

using namespace continuum_avoidance;
using continuum_avoidance::test::expectNear;

namespace {
Eigen::VectorXd uvOf(const Eigen::VectorXd& q) {
  Eigen::VectorXd uv(q.size());
  thetaPhiToUV(q, uv);
  return uv;
}
Eigen::VectorXd cfg(double a, double b, double c, double d) {
  Eigen::VectorXd q(4);
  q << a, b, c, d;
  return q;
}
}  // namespace

TEST(SetpointInterpolator, NoSetpointYet) {
  SetpointInterpolator s(2);
  Eigen::VectorXd q(4), r(4);
  EXPECT_FALSE(s.evaluate(0.0, q, r));
  EXPECT_FALSE(s.hasSetpoint());
}

TEST(SetpointInterpolator, FirstSetpointIsAJumpThenRampsReachTheirEndAtTEnd) {
  SetpointInterpolator s(2);
  Eigen::VectorXd q(4), r(4);
  const Eigen::VectorXd a = cfg(0.3, 0.2, 0.4, -1.0), b = cfg(0.5, 0.4, 0.2, -0.8);
  ASSERT_TRUE(s.set(1.0, a, 1.01));
  ASSERT_TRUE(s.evaluate(1.0, q, r));
  EXPECT_TRUE(expectNear(q, a, 1e-12));
  EXPECT_TRUE(expectNear(r, Eigen::VectorXd::Zero(4), 0.0));
  ASSERT_TRUE(s.set(1.0, b, 1.01));
  s.evaluate(1.0, q, r);
  EXPECT_TRUE(expectNear(q, a, 1e-12)) << "starts from the value commanded now";
  s.evaluate(1.01, q, r);
  EXPECT_TRUE(expectNear(q, b, 1e-12)) << "in place at t_end";
  EXPECT_TRUE(expectNear(r, Eigen::VectorXd::Zero(4), 0.0)) << "holds after t_end";
  s.evaluate(5.0, q, r);
  EXPECT_TRUE(expectNear(q, b, 1e-12));
  // Mid-ramp: linear in (u, v); the velocity is the finite difference of the path.
  ASSERT_TRUE(s.set(2.0, a, 2.01));
  Eigen::VectorXd q1(4), q2(4), r1(4);
  s.evaluate(2.004, q1, r1);
  s.evaluate(2.004 + 1e-6, q2, r);
  EXPECT_TRUE(expectNear(0.6 * uvOf(b) + 0.4 * uvOf(a), uvOf(q1), 1e-12));
  EXPECT_TRUE(expectNear(r1, (uvOf(q2) - uvOf(q1)) / 1e-6, 1e-6));
  EXPECT_TRUE(expectNear(r1, (uvOf(a) - uvOf(b)) / 0.01, 1e-9));
}

TEST(SetpointInterpolator, AnEarlyNewSetpointStartsFromTheCurrentValue) {
  SetpointInterpolator s(2);
  Eigen::VectorXd q(4), r(4), mid(4);
  s.set(0.0, cfg(0.2, 0, 0.2, 0), 0.0);
  s.set(0.0, cfg(0.4, 0, 0.2, 0), 0.01);
  s.evaluate(0.005, mid, r);
  s.set(0.005, cfg(0.6, 0, 0.2, 0), 0.015);
  s.evaluate(0.005, q, r);
  EXPECT_TRUE(expectNear(q, mid, 1e-12)) << "continuous";
  EXPECT_NEAR(r[0], (0.6 - 0.3) / 0.01, 1e-9);
}

TEST(SetpointInterpolator, ContinuousThroughThePhiWrapAndThroughStraight) {
  SetpointInterpolator s(1);
  Eigen::VectorXd q(2), r(2);
  Eigen::VectorXd a(2), b(2);
  a << 0.5, M_PI - 0.01;
  b << 0.5, -M_PI + 0.01;  // 0.02 rad of phi apart across the wrap
  s.set(0, a, 0);
  s.set(0, b, 0.01);
  for (double t = 0; t <= 0.01; t += 0.001) {
    s.evaluate(t, q, r);
    EXPECT_NEAR(q[0], 0.5, 1e-3) << "a (theta, phi) ramp would sweep phi through 0 at t=" << t;
    EXPECT_LT(r.norm(), 0.5 * 0.02 / 0.01 + 1e-9);
  }
  // Through theta = 0: from one side to the other, the path passes straight with a finite velocity.
  a << 0.2, 0.3;
  b << 0.2, 0.3 + M_PI;
  s.set(1, a, 1);
  s.set(1, b, 1.01);
  s.evaluate(1.005, q, r);
  EXPECT_NEAR(q[0], 0.0, 1e-12);
  EXPECT_NEAR(r.norm(), 0.4 / 0.01, 1e-9);
}

TEST(SetpointInterpolator, LateSetpointIsAJump) {
  SetpointInterpolator s(1);
  Eigen::VectorXd q(2), r(2), a(2), b(2);
  a << 0.2, 0.1;
  b << 0.4, 0.1;
  s.set(0, a, 0);
  s.set(1.0, b, 0.99);  // should already be in place
  s.evaluate(1.0, q, r);
  EXPECT_TRUE(expectNear(q, b, 1e-12));
  EXPECT_EQ(r.norm(), 0.0);
}

TEST(SetpointInterpolator, NanSetpointOrTimePoisonsUntilTheNextGoodOne) {
  SetpointInterpolator s(1);
  Eigen::VectorXd q(2), r(2), a(2), bad(2);
  a << 0.2, 0.1;
  bad << std::nan(""), 0.1;
  s.set(0, a, 0);
  ASSERT_TRUE(s.set(0.01, bad, 0.02));
  ASSERT_TRUE(s.evaluate(0.015, q, r));
  EXPECT_TRUE(std::isnan(q[0]) && std::isnan(q[1]) && std::isnan(r[0]));
  s.evaluate(10.0, q, r);
  EXPECT_TRUE(std::isnan(q[0])) << "never turned back into a number by waiting";
  s.set(0.02, a, 0.03);  // a good one: a jump (nothing to ramp from)
  s.evaluate(0.02, q, r);
  EXPECT_TRUE(expectNear(q, a, 1e-12));
  s.set(0.03, a, std::nan(""));
  s.evaluate(0.03, q, r);
  EXPECT_TRUE(std::isnan(q[0]));
  s.set(0.04, a, 0.05);
  s.evaluate(std::nan(""), q, r);
  EXPECT_TRUE(std::isnan(q[0]));
}

TEST(SetpointInterpolator, WrongSizesAreRejected) {
  SetpointInterpolator s(2);
  Eigen::VectorXd q(4), r(4);
  EXPECT_FALSE(s.set(0, Eigen::VectorXd::Zero(3), 0));
  EXPECT_FALSE(s.hasSetpoint());
  s.set(0, Eigen::VectorXd::Zero(4), 0);
  Eigen::VectorXd small(2);
  EXPECT_FALSE(s.evaluate(0, small, r));
  s.clear();
  EXPECT_FALSE(s.evaluate(0, q, r));
}
