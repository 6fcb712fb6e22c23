// Tendon mapping: closed-form cases, distal tendons through proximal segments, round trips, Jacobian.
#include <gtest/gtest.h>

#include "continuum_avoidance/core/tendon_map.h"
#include "test_util.h"

using namespace continuum_avoidance;
using continuum_avoidance::test::expectNear;

class TendonMapTest : public ::testing::Test {
 protected:
  RobotModel model = test::prototype();
  TendonMap map{model};
  std::mt19937 rng{99};
};

TEST_F(TendonMapTest, StraightPoseChangesNoTendon) {
  Eigen::VectorXd dl(12);
  map.jointToActuator(Eigen::VectorXd::Zero(6), dl);
  EXPECT_EQ(dl.norm(), 0.0);
}

TEST_F(TendonMapTest, SingleSegmentBendClosedForm) {
  // Bend segment 1 by theta toward phi = 0: its tendon at 0 deg shortens by r theta, the one at 180 deg lengthens,
  // the ones at 90/270 deg keep their length. Distal tendons pass through segment 1 and see the same change
  // at their own angle: -r theta cos(0 - sigma).
  const double th = 0.8, r = 0.027;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6), dl(12);
  q[0] = th;
  map.jointToActuator(q, dl);
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(dl[i], -r * th * std::cos(model.tendonAngle(i)), 1e-15) << "tendon " << i;
  EXPECT_NEAR(dl[0], -r * th, 1e-15);
  EXPECT_NEAR(dl[2], r * th, 1e-15);
  EXPECT_NEAR(dl[1], 0.0, 1e-15);
}

TEST_F(TendonMapTest, DistalSegmentDoesNotMoveProximalTendons) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6), dl(12);
  q[4] = 1.2;  // third segment only
  q[5] = 0.4;
  map.jointToActuator(q, dl);
  EXPECT_EQ(dl.head(8).norm(), 0.0);
  for (int i = 8; i < 12; ++i) EXPECT_NEAR(dl[i], -0.027 * 1.2 * std::cos(0.4 - model.tendonAngle(i)), 1e-15);
  // Antagonistic pairs (sigma, sigma + 180 deg) change by opposite amounts.
  EXPECT_NEAR(dl[8] + dl[10], 0.0, 1e-15);
  EXPECT_NEAR(dl[9] + dl[11], 0.0, 1e-15);
}

TEST_F(TendonMapTest, RoundTripOnRandomConfigurations) {
  Eigen::VectorXd dl(12), q2(6), uv(6), uv2(6);
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model, rng, 0.1);
    map.jointToActuator(q, dl);
    const double res = map.actuatorToJoint(dl, q2);
    EXPECT_LT(res, 1e-15);
    thetaPhiToUV(q, uv);
    thetaPhiToUV(q2, uv2);
    ASSERT_TRUE(expectNear(uv, uv2, 1e-12)) << "q = " << q.transpose();
    // Matrix form agrees.
    ASSERT_TRUE(expectNear(map.uvMatrix() * uv, dl, 1e-15));
  }
}

TEST_F(TendonMapTest, OwnTendonsInverseGivenProximalSegments) {
  Eigen::VectorXd dl(12), uv(6);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model, rng);
    map.jointToActuator(q, dl);
    thetaPhiToUV(q, uv);
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector2d uvk;
      const double res = map.segmentFromOwnTendons(k, dl.segment(model.firstTendon(k), 4), uv, uvk);
      EXPECT_LT(res, 1e-15);
      ASSERT_TRUE(expectNear(uvk, Eigen::Vector2d(uv.segment<2>(2 * k)), 1e-12));
    }
  }
}

TEST_F(TendonMapTest, InconsistentLengthsGiveResidual) {
  Eigen::VectorXd dl = Eigen::VectorXd::Zero(12), q(6);
  dl[0] = -0.01;
  dl[2] = -0.01;  // both antagonists pulled: no configuration explains it
  const double res = map.actuatorToJoint(dl, q);
  EXPECT_GT(res, 1e-3);
  EXPECT_TRUE(q.allFinite());
}

TEST_F(TendonMapTest, JacobianMatchesFiniteDifferences) {
  Eigen::MatrixXd J(12, 6), Jfd(12, 6);
  Eigen::VectorXd dp(12), dm(12);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model, rng, 0.1);
    map.jacobianThetaPhi(q, J);
    for (int c = 0; c < 6; ++c) {
      Eigen::VectorXd qp = q, qm = q;
      qp[c] += 1e-6;
      qm[c] -= 1e-6;
      map.jointToActuator(qp, dp);
      map.jointToActuator(qm, dm);
      Jfd.col(c) = (dp - dm) / 2e-6;
    }
    ASSERT_TRUE(expectNear(J, Jfd, 1e-9));
  }
}
