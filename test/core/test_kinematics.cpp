// PCC forward kinematics and Jacobians: closed forms, backbone ODE integration, finite differences, frame properties.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "continuum_avoidance/core/kinematics.h"
#include "test_util.h"

using namespace continuum_avoidance;
using continuum_avoidance::test::expectNear;

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

/// Integrates dp/ds = R e_z, dR/ds = R [kappa (-sin phi, cos phi, 0)]x with classical RK4 (independent of the
/// closed-form implementation).
Frame integrateBackbone(const RobotModel& m, const Eigen::VectorXd& q, double s_end, int steps_per_segment) {
  Frame F = m.base();
  for (int k = 0; k < m.numSegments(); ++k) {
    const double L = m.segment(k).length, s0 = m.segmentStart(k);
    if (s_end <= s0) break;
    const double len = std::min(L, s_end - s0);
    const double kappa = q[2 * k] / L, phi = q[2 * k + 1];
    const Eigen::Matrix3d Om = skew(kappa * Eigen::Vector3d(-std::sin(phi), std::cos(phi), 0.0));
    const int N = std::max(1, static_cast<int>(std::ceil(steps_per_segment * len / L)));
    const double h = len / N;
    auto f = [&](const Eigen::Matrix3d& R) { return std::make_pair(Eigen::Vector3d(R.col(2)), Eigen::Matrix3d(R * Om)); };
    for (int i = 0; i < N; ++i) {
      auto [p1, R1] = f(F.R);
      auto [p2, R2] = f(F.R + 0.5 * h * R1);
      auto [p3, R3] = f(F.R + 0.5 * h * R2);
      auto [p4, R4] = f(F.R + h * R3);
      F.p += h / 6.0 * (p1 + 2 * p2 + 2 * p3 + p4);
      F.R += h / 6.0 * (R1 + 2 * R2 + 2 * R3 + R4);
    }
  }
  return F;
}

class KinematicsTest : public ::testing::Test {
 protected:
  RobotModel model = test::prototype();
  KinematicsData data{model};
  std::mt19937 rng{12345};
};

}  // namespace

TEST_F(KinematicsTest, PrototypeModel) {
  EXPECT_EQ(model.numSegments(), 3);
  EXPECT_EQ(model.numJoints(), 6);
  EXPECT_EQ(model.numDisks(), 18);
  EXPECT_EQ(model.numTendons(), 12);
  EXPECT_NEAR(model.totalLength(), 0.45, 1e-15);
}

TEST_F(KinematicsTest, StraightRobot) {
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  forwardKinematics(model, data, q);
  EXPECT_TRUE(expectNear(data.tip().p, Eigen::Vector3d(0, 0, 0.45), 1e-15));
  EXPECT_TRUE(expectNear(data.tip().R, Eigen::Matrix3d::Identity(), 1e-15));
  for (int i = 0; i <= 100; ++i) {
    const Frame F = frameAt(model, data, 0.45 * i / 100.0);
    EXPECT_TRUE(expectNear(F.p, Eigen::Vector3d(0, 0, 0.45 * i / 100.0), 1e-15));
  }
}

TEST_F(KinematicsTest, PlanarBendMatchesCircularArcs) {
  for (int trial = 0; trial < 200; ++trial) {
    std::uniform_real_distribution<double> U(0.0, 2.0), P(-M_PI, M_PI);
    const double phi = P(rng);
    Eigen::VectorXd q(6);
    for (int k = 0; k < 3; ++k) q[2 * k] = U(rng), q[2 * k + 1] = phi;
    forwardKinematics(model, data, q);
    // In the bending plane (coordinate x' along (cos phi, sin phi, 0), z up): tangent angle alpha from z.
    double alpha = 0.0, x = 0.0, z = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double th = q[2 * k], L = 0.15;
      x += L / th * (std::cos(alpha) - std::cos(alpha + th));
      z += L / th * (std::sin(alpha + th) - std::sin(alpha));
      alpha += th;
      const Eigen::Vector3d expected(x * std::cos(phi), x * std::sin(phi), z);
      ASSERT_TRUE(expectNear(data.seg[k].end.p, expected, 1e-12));
      const Eigen::Vector3d tangent(std::sin(alpha) * std::cos(phi), std::sin(alpha) * std::sin(phi), std::cos(alpha));
      ASSERT_TRUE(expectNear(data.seg[k].end.R.col(2), tangent, 1e-12));
      // The bending axis (-sin phi, cos phi, 0) is invariant under an in-plane bend.
      ASSERT_TRUE(expectNear(data.seg[k].end.R * Eigen::Vector3d(-std::sin(phi), std::cos(phi), 0),
                             Eigen::Vector3d(-std::sin(phi), std::cos(phi), 0), 1e-12));
    }
  }
}

TEST_F(KinematicsTest, MatchesBackboneOdeOn1000RandomConfigurations) {
  double worst = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model, rng, 0.1);
    forwardKinematics(model, data, q, false);
    const Frame F = integrateBackbone(model, q, model.totalLength(), 400);
    worst = std::max(worst, (F.p - data.tip().p).norm());
    ASSERT_LT((F.p - data.tip().p).norm(), 1e-9) << "q = " << q.transpose();
    ASSERT_LT((F.R - data.tip().R).cwiseAbs().maxCoeff(), 1e-9) << "q = " << q.transpose();
    // An intermediate arc length inside a segment.
    std::uniform_real_distribution<double> S(0.0, model.totalLength());
    const double s = S(rng);
    const Frame Fs = integrateBackbone(model, q, s, 400);
    ASSERT_LT((Fs.p - frameAt(model, data, s).p).norm(), 1e-9) << "s = " << s;
  }
  RecordProperty("worst_ode_error_m", std::to_string(worst));
}

TEST_F(KinematicsTest, FramesOrthonormalAndDisksEquallySpaced) {
  std::vector<Frame> disks(model.numDisks());
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model, rng, 0.1);
    forwardKinematics(model, data, q, false);
    diskFrames(model, data, disks);
    for (int i = 0; i < model.numDisks(); ++i) {
      const Eigen::Matrix3d& R = disks[i].R;
      ASSERT_TRUE(expectNear(R.transpose() * R, Eigen::Matrix3d::Identity(), 1e-12));
      ASSERT_NEAR(R.determinant(), 1.0, 1e-12);
      ASSERT_TRUE(expectNear(disks[i].p, frameAt(model, data, model.diskArcLength(i)).p, 1e-14));
    }
    // Consecutive disks of a segment lie on one circular arc, L/N of arc apart: chord = 2 rho sin(dtheta / 2).
    for (int k = 0; k < 3; ++k) {
      const double L = model.segment(k).length, N = model.segment(k).disk_count, th = q[2 * k];
      const double dth = th / N;
      const double chord = th > 1e-12 ? 2.0 * (L / th) * std::sin(0.5 * dth) : L / N;
      Eigen::Vector3d prev = k == 0 ? model.base().p : data.seg[k - 1].end.p;
      for (int j = 0; j < model.segment(k).disk_count; ++j) {
        const int i = k * 6 + j;
        ASSERT_NEAR((disks[i].p - prev).norm(), chord, 1e-12);
        ASSERT_NEAR(model.diskArcLength(i) - (i ? model.diskArcLength(i - 1) : 0.0), L / N, 1e-15);
        prev = disks[i].p;
      }
    }
  }
}

TEST_F(KinematicsTest, TipJacobianMatchesCentralDifferences) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jv(3, 6), Jw(3, 6), Jv_uv(3, 6), Jw_uv(3, 6);
  KinematicsData d2(model);
  const double h = 1e-6;
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model, rng, 0.2);
    forwardKinematics(model, data, q, true);
    tipJacobian(model, data, Chart::ThetaPhi, &Jv, &Jw);
    ASSERT_TRUE(Jv.allFinite() && Jw.allFinite());
    Eigen::Matrix<double, 3, Eigen::Dynamic> Jv_fd(3, 6), Jw_fd(3, 6);
    for (int c = 0; c < 6; ++c) {
      Eigen::VectorXd qp = q, qm = q;
      qp[c] += h;
      qm[c] -= h;
      forwardKinematics(model, d2, qp, false);
      const Frame Fp = d2.tip();
      forwardKinematics(model, d2, qm, false);
      const Frame Fm = d2.tip();
      Jv_fd.col(c) = (Fp.p - Fm.p) / (2 * h);
      Jw_fd.col(c) = test::angularDifference(Fp.R, Fm.R, data.tip().R, h);
    }
    ASSERT_LT((Jv - Jv_fd).norm() / Jv.norm(), 1e-6) << "q = " << q.transpose() << "\n" << Jv << "\n" << Jv_fd;
    ASSERT_LT((Jw - Jw_fd).norm() / Jw.norm(), 1e-6) << "q = " << q.transpose();
    // The (u, v) chart, differentiated in (u, v).
    Eigen::VectorXd uv(6);
    thetaPhiToUV(q, uv);
    forwardKinematicsUV(model, data, uv, true);
    tipJacobian(model, data, Chart::UV, &Jv_uv, &Jw_uv);
    for (int c = 0; c < 6; ++c) {
      Eigen::VectorXd up = uv, um = uv;
      up[c] += h;
      um[c] -= h;
      forwardKinematicsUV(model, d2, up, false);
      const Frame Fp = d2.tip();
      forwardKinematicsUV(model, d2, um, false);
      const Frame Fm = d2.tip();
      Jv_fd.col(c) = (Fp.p - Fm.p) / (2 * h);
      Jw_fd.col(c) = test::angularDifference(Fp.R, Fm.R, data.tip().R, h);
    }
    ASSERT_LT((Jv_uv - Jv_fd).norm() / Jv_uv.norm(), 1e-6) << "uv = " << uv.transpose();
    ASSERT_LT((Jw_uv - Jw_fd).norm() / Jw_uv.norm(), 1e-6) << "uv = " << uv.transpose();
  }
}

TEST_F(KinematicsTest, BodyPointJacobianMatchesCentralDifferences) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jv(3, 6), Jw(3, 6), Jv_fd(3, 6), Jw_fd(3, 6);
  KinematicsData d2(model);
  std::uniform_real_distribution<double> S(0.0, model.totalLength()), O(-0.032, 0.032);
  const double h = 1e-6;
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model, rng, 0.2);
    const double s = trial < 20 ? model.segmentStart(trial % 4) : S(rng);  // include segment boundaries
    const Eigen::Vector3d off(O(rng), O(rng), trial % 2 ? 0.0 : O(rng));
    const Chart chart = trial % 2 ? Chart::ThetaPhi : Chart::UV;
    Eigen::VectorXd x0 = q;
    if (chart == Chart::UV) thetaPhiToUV(q, x0);
    auto fk = [&](KinematicsData& d, const Eigen::VectorXd& x, bool der) {
      if (chart == Chart::UV) {
        forwardKinematicsUV(model, d, x, der);
      } else {
        forwardKinematics(model, d, x, der);
      }
    };
    fk(data, x0, true);
    bodyJacobian(model, data, s, off, chart, &Jv, &Jw);
    const Frame F0 = frameAt(model, data, s);
    for (int c = 0; c < 6; ++c) {
      Eigen::VectorXd xp = x0, xm = x0;
      xp[c] += h;
      xm[c] -= h;
      fk(d2, xp, false);
      const Frame Fp = frameAt(model, d2, s);
      fk(d2, xm, false);
      const Frame Fm = frameAt(model, d2, s);
      Jv_fd.col(c) = (Fp * off - Fm * off) / (2 * h);
      Jw_fd.col(c) = test::angularDifference(Fp.R, Fm.R, F0.R, h);
    }
    ASSERT_TRUE(Jv.allFinite() && Jw.allFinite());
    const double nv = std::max(Jv.norm(), 1e-3), nw = std::max(Jw.norm(), 1e-3);  // s = 0: J = 0
    ASSERT_LT((Jv - Jv_fd).norm() / nv, 1e-6) << "q = " << q.transpose() << " s = " << s;
    ASSERT_LT((Jw - Jw_fd).norm() / nw, 1e-6) << "q = " << q.transpose() << " s = " << s;
    // Columns of segments beyond the point's segment are zero.
    for (int k = model.segmentAt(s) + 1; k < 3; ++k) {
      ASSERT_EQ(Jv.col(2 * k).norm() + Jv.col(2 * k + 1).norm(), 0.0);
    }
  }
}

TEST_F(KinematicsTest, StraightPoseIsExactAndPhiColumnVanishes) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jv(3, 6), Jw(3, 6);
  for (double th : {0.0, 1e-300, 1e-12, 1e-8, 1e-4}) {
    for (double phi : {0.0, 1.0, -2.5, M_PI}) {
      Eigen::VectorXd q(6);
      q << th, phi, th, phi, th, phi;
      forwardKinematics(model, data, q, true);
      tipJacobian(model, data, Chart::ThetaPhi, &Jv, &Jw);
      ASSERT_TRUE(data.tip().p.allFinite() && data.tip().R.allFinite() && Jv.allFinite() && Jw.allFinite());
      if (th == 0.0) {
        for (int k = 0; k < 3; ++k) {
          EXPECT_EQ(Jv.col(2 * k + 1).norm(), 0.0);
          EXPECT_EQ(Jw.col(2 * k + 1).norm(), 0.0);
        }
        // d tip / d theta_k at the straight pose: a bend of segment k swings the distal length about its base.
        for (int k = 0; k < 3; ++k) {
          const double lever = 0.15 * (2 - k) + 0.15 / 2;
          EXPECT_TRUE(expectNear(Jv.col(2 * k), lever * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0), 1e-14));
        }
      }
    }
  }
}

TEST_F(KinematicsTest, ChartConversionsRoundTrip) {
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model, rng, 0.1);
    Eigen::VectorXd uv(6), q2(6), uv2(6);
    thetaPhiToUV(q, uv);
    uvToThetaPhi(uv, q2);
    thetaPhiToUV(q2, uv2);
    ASSERT_TRUE(expectNear(uv, uv2, 1e-15));
    for (int k = 0; k < 3; ++k) {
      ASSERT_NEAR(q2[2 * k], q[2 * k], 1e-15);
      if (q[2 * k] > 1e-6) {
        ASSERT_NEAR(std::remainder(q2[2 * k + 1] - q[2 * k + 1], 2 * M_PI), 0.0, 1e-9);
      }
    }
  }
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(6), q(6);
  uvToThetaPhi(zero, q);
  EXPECT_EQ(q.norm(), 0.0);
}

TEST(KinematicsGeneral, FiveSegmentRobotWithBasePose) {
  // n is not hard-coded: a 5-segment robot with unequal segments and a rotated, offset base.
  std::vector<SegmentParams> segs;
  for (int k = 0; k < 5; ++k) {
    SegmentParams s;
    s.length = 0.05 + 0.02 * k;
    s.disk_radius = 0.01;
    s.disk_count = 3 + k;
    s.tendon_hole_radius = 0.008;
    s.tendon_angles = {0.0, 2.0, 4.0};
    s.theta_max = 1.5;
    segs.push_back(s);
  }
  Frame base;
  base.R = rpyToMatrix(0.3, -0.2, 1.0);
  base.p = Eigen::Vector3d(0.1, -0.2, 0.3);
  const RobotModel m(segs, base);
  EXPECT_EQ(m.numDisks(), 3 + 4 + 5 + 6 + 7);
  KinematicsData d(m), d2(m);
  std::mt19937 rng(7);
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jv(3, 10), Jfd(3, 10);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(m, rng, 0.1);
    forwardKinematics(m, d, q, true);
    const Frame F = integrateBackbone(m, q, m.totalLength(), 400);
    ASSERT_LT((F.p - d.tip().p).norm(), 1e-9);
    tipJacobian(m, d, Chart::ThetaPhi, &Jv, nullptr);
    for (int c = 0; c < 10; ++c) {
      Eigen::VectorXd qp = q, qm = q;
      qp[c] += 1e-6;
      qm[c] -= 1e-6;
      forwardKinematics(m, d2, qp, false);
      const Eigen::Vector3d pp = d2.tip().p;
      forwardKinematics(m, d2, qm, false);
      Jfd.col(c) = (pp - d2.tip().p) / 2e-6;
    }
    ASSERT_LT((Jv - Jfd).norm() / Jv.norm(), 1e-6);
  }
}

TEST(KinematicsSeries, SeriesAndClosedFormAgreeAtTheSwitch) {
  // segmentLocalFrame switches from series to closed form at bending angle a = 1: both sides must agree.
  Frame Tm, Tp;
  Eigen::Vector3d dpm[2], dpp[2], wm[2], wp[2];
  for (double phi : {0.0, 0.7, -2.0}) {
    const double e = 1e-9;
    segmentLocalFrame(0.15, 1.0, (1 - e) * std::cos(phi), (1 - e) * std::sin(phi), Tm, dpm, wm);
    segmentLocalFrame(0.15, 1.0, (1 + e) * std::cos(phi), (1 + e) * std::sin(phi), Tp, dpp, wp);
    EXPECT_TRUE(expectNear(Tm.p, Tp.p, 1e-9));
    EXPECT_TRUE(expectNear(Tm.R, Tp.R, 1e-8));
    for (int c = 0; c < 2; ++c) {
      EXPECT_TRUE(expectNear(dpm[c], dpp[c], 1e-8));
      EXPECT_TRUE(expectNear(wm[c], wp[c], 1e-8));
    }
  }
}
