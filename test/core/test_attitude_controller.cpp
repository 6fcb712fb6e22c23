// Attitude controller: quaternion error, PID step response, anti-windup, saturation, rate limits, every guard,
// option loading, and the closed loop on the device simulator (byte level, no pty).
#include <gtest/gtest.h>

#include <iostream>
#include <limits>
#include <random>

#include "continuum_avoidance/core/attitude_controller.h"
#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/core/yaml_util.h"
#include "hil_util.h"
#include "test_util.h"

using namespace continuum_avoidance;
using continuum_avoidance::test::expectNear;

namespace {
Eigen::Quaterniond expq(const Eigen::Vector3d& r) {
  const double a = r.norm();
  return a > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(a, r / a)) : Eigen::Quaterniond::Identity();
}
std::string shippedConfig() { return std::string(CA_PACKAGE_DIR) + "/config/controller.yaml"; }
}  // namespace

// ------------------------------------------------------------------------------------------------------------------
// Quaternion error
// ------------------------------------------------------------------------------------------------------------------
TEST(QuaternionError, ClosedFormAgainstIdentity) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
  for (double a : {0.0, 1e-9, 1e-4, 0.3, 1.5, 3.0}) {
    const Eigen::Vector3d e = quaternionError(expq(a * axis), Eigen::Quaterniond::Identity());
    EXPECT_TRUE(expectNear(e, Eigen::Vector3d(a * axis), 1e-12)) << "angle " << a;
  }
}

TEST(QuaternionError, IsMultiplicativeNotComponentWise) {
  // exp(e) q_m = q_d for random pairs; the error of q_m with itself is zero; the double cover does not matter.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Quaterniond qd = Eigen::Quaterniond(U(rng), U(rng), U(rng), U(rng)).normalized();
    const Eigen::Quaterniond qm = Eigen::Quaterniond(U(rng), U(rng), U(rng), U(rng)).normalized();
    const Eigen::Vector3d e = quaternionError(qd, qm);
    EXPECT_LE(e.norm(), M_PI + 1e-12);
    EXPECT_TRUE(expectNear((expq(e) * qm).toRotationMatrix(), qd.toRotationMatrix(), 1e-10));
    Eigen::Quaterniond neg = qm;
    neg.coeffs() = -neg.coeffs();
    EXPECT_TRUE(expectNear(quaternionError(qd, neg), e, 1e-10));
    EXPECT_LE(quaternionError(qm, qm).norm(), 1e-12);
    // A non-unit measurement (within the guard's tolerance) gives the same error as its normalisation.
    Eigen::Quaterniond scaled = qm;
    scaled.coeffs() *= 1.07;
    EXPECT_TRUE(expectNear(quaternionError(qd, scaled), e, 1e-10));
  }
}

TEST(QuaternionError, DiffersFromComponentWiseDifferenceForLargeErrors) {
  // About z by 170 deg vs identity: the component-wise vector difference 2 (q_d.vec - q_m.vec) is shorter than the
  // angle; the multiplicative error is exactly the angle.
  const Eigen::Quaterniond qd = expq(Eigen::Vector3d(0, 0, 170 * M_PI / 180));
  const Eigen::Vector3d e = quaternionError(qd, Eigen::Quaterniond::Identity());
  EXPECT_NEAR(e.z(), 170 * M_PI / 180, 1e-12);
  EXPECT_LT(2 * qd.vec().norm(), e.norm() - 0.5);
}

// ------------------------------------------------------------------------------------------------------------------
// Motor speed PID
// ------------------------------------------------------------------------------------------------------------------
namespace {
/// First-order motor w' = (u - w) / tau with a constant load disturbance d (speed loss), exact discretisation.
struct Motor {
  double tau = 0.01, w = 0.0, d = 0.0;
  void step(double u, double dt) { w += (1 - std::exp(-dt / tau)) * (u - d - w); }
};
}  // namespace

TEST(SpeedPid, StepResponseReachesTheReferenceWithoutSteadyStateError) {
  SpeedPidGains g;
  SpeedPid pid;
  Motor m;
  m.d = 2.0;  // a load the feed-forward alone cannot overcome: the integral must
  const double dt = 0.002, ref = 10.0;
  double t_settle = -1, peak = 0;
  bool sat;
  for (int i = 0; i < 1000; ++i) {
    const double u = pid.update(g, ref, m.w, dt, sat);
    m.step(u, dt);
    peak = std::max(peak, m.w);
    if (t_settle < 0 && std::abs(m.w - ref) < 0.02 * ref) t_settle = i * dt;
    if (std::abs(m.w - ref) >= 0.02 * ref) t_settle = -1;
  }
  EXPECT_NEAR(m.w, ref, 1e-3);                          // integral action removes the load error
  EXPECT_NEAR(pid.integral(), m.d, 1e-2);               // and holds exactly the load
  EXPECT_GT(t_settle, 0.0);
  EXPECT_LT(t_settle, 0.5) << "2 % settling time";
  EXPECT_LT(peak, 1.1 * ref) << "overshoot";
}

TEST(SpeedPid, SaturationAndRateLimitAreRespected) {
  SpeedPidGains g;
  g.max_output = 5.0;
  g.max_output_rate = 100.0;
  SpeedPid pid;
  bool sat = false;
  double prev = 0.0;
  for (int i = 0; i < 200; ++i) {
    const double u = pid.update(g, 50.0, 0.0, 0.002, sat);
    EXPECT_LE(std::abs(u), 5.0 + 1e-12);
    EXPECT_LE(std::abs(u - prev), 100.0 * 0.002 + 1e-12);
    EXPECT_TRUE(sat);
    prev = u;
  }
  EXPECT_DOUBLE_EQ(prev, 5.0);
}

TEST(SpeedPid, AntiWindupKeepsTheIntegralFromGrowingWhileSaturated) {
  SpeedPidGains g;
  g.max_output = 5.0;
  g.integral_limit = 1e9;  // only the conditional integration can stop the wind-up here
  SpeedPid pid;
  Motor m;
  bool sat;
  for (int i = 0; i < 2000; ++i) m.step(pid.update(g, 20.0, m.w, 0.002, sat), 0.002);  // unreachable reference
  EXPECT_LT(std::abs(pid.integral()), 1e-9) << "the integral wound up while saturated";
  // Once the reference is reachable again the output leaves the limit at once (no wind-up to unwind).
  int steps_to_recover = 0;
  for (; steps_to_recover < 500; ++steps_to_recover) {
    m.step(pid.update(g, 2.0, m.w, 0.002, sat), 0.002);
    if (std::abs(m.w - 2.0) < 0.05) break;
  }
  EXPECT_LT(steps_to_recover, 100);
  // And a plain integrator without the clamp-and-condition would have reached ki * e * t = 10 * 15 * 4 s = 600.
}

TEST(SpeedPid, IntegralLimitBoundsTheIntegral) {
  SpeedPidGains g;
  g.integral_limit = 0.5;
  g.max_output = 1e9;
  SpeedPid pid;
  Motor m;
  m.d = 3.0;  // needs an integral of 3 > limit
  bool sat;
  for (int i = 0; i < 3000; ++i) m.step(pid.update(g, 10.0, m.w, 0.002, sat), 0.002);
  EXPECT_NEAR(pid.integral(), 0.5, 1e-12);
}

// ------------------------------------------------------------------------------------------------------------------
// The controller: fixture with an ideal measurement at a configuration
// ------------------------------------------------------------------------------------------------------------------
class ControllerTest : public ::testing::Test {
 protected:
  RobotModel model = test::prototype();
  AttitudeControllerOptions opt = AttitudeControllerOptions::fromYamlFile(shippedConfig());
  TendonMap tendons{model};
  KinematicsData kin{model};

  /// IMU samples (world orientation of every end disk, zero rates) at configuration q, stamped t.
  std::vector<ImuSample> imusAt(const Eigen::VectorXd& q, double t) {
    forwardKinematics(model, kin, q, false);
    std::vector<ImuSample> s(model.numSegments());
    for (int k = 0; k < model.numSegments(); ++k) {
      s[k].q = Eigen::Quaterniond(kin.seg[k].end.R);
      s[k].stamp = t;
    }
    return s;
  }
  /// Motor positions [rad] consistent with configuration q (tendons exactly at their path lengths).
  Eigen::VectorXd motorsAt(const Eigen::VectorXd& q, double take_up = 0.0) {
    Eigen::VectorXd dl(model.numTendons());
    tendons.jointToActuator(q, dl);
    dl.array() -= take_up;
    return -dl / opt.spool_radius;
  }
  Eigen::VectorXd q0() {
    Eigen::VectorXd q(6);
    q << 0.4, 0.3, 0.6, -1.2, 0.2, 2.5;
    return q;
  }
};

TEST_F(ControllerTest, ShippedConfigLoadsAndValidates) {
  EXPECT_DOUBLE_EQ(opt.attitude_kp, 8.0);
  EXPECT_DOUBLE_EQ(opt.spool_radius, 0.01);
  EXPECT_DOUBLE_EQ(opt.imu_timeout, 0.006);
}

TEST_F(ControllerTest, LoaderReportsEveryProblemAtOnce) {
  const std::string text = R"(
attitude: {kp: -1.0, max_rate: 2.0, extra: 1}
rate: {kp: 0.5, ki: .nan, integral_limit: 0.5, max_uv_rate: 3.0}
motor: {spool_radius: 0.01, max_speed: 40, max_accel: 2000, kp: 0.5, ki: 10, kd: 0, derivative_filter: 0.005,
        integral_limit: 5, max_command: 45, max_command_rate: 5000}
pretension: {take_up: 0.0005, gain: 5, max_speed: 0.005}
guards: {imu_timeout: 0.006, max_dt: 0.05, quaternion_norm_tolerance: 0.1}
)";
  try {
    AttitudeControllerOptions::fromYaml(yaml_util::loadString(text, "bad.yaml"), "bad.yaml");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("attitude.extra"), std::string::npos) << w;
    EXPECT_NE(w.find("rate.ki"), std::string::npos) << w;
    EXPECT_NE(w.find("guards.max_imu_rate: missing"), std::string::npos) << w;
    EXPECT_EQ(e.source(), "bad.yaml");
  }
  // Value and relation problems (reported once the keys are all present and numeric).
  AttitudeControllerOptions o;
  o.attitude_kp = -1;
  o.max_command = 10;  // < max_motor_speed
  o.quaternion_norm_tolerance = 1.0;
  ProblemList pr;
  o.validate(pr);
  ASSERT_EQ(pr.items().size(), 3u);
  EXPECT_NE(pr.items()[0].find("attitude.kp"), std::string::npos);
  EXPECT_THROW(AttitudeController(model, o), ConfigError);
}

TEST_F(ControllerTest, AtTheSetpointWithTautTendonsTheCommandIsZero) {
  opt.pretension = 0.0;
  AttitudeController c(model, opt);
  ControllerResult r = c.makeResult();
  const Eigen::VectorXd q = q0();
  const Eigen::VectorXd pos = motorsAt(q), speed = Eigen::VectorXd::Zero(12);
  EXPECT_EQ(c.step(0.0, q, imusAt(q, 0.0).data(), pos, speed, r), ControllerStatus::FirstStep);
  EXPECT_EQ(c.step(0.002, q, imusAt(q, 0.002).data(), pos, speed, r), ControllerStatus::Ok);
  EXPECT_LT(r.attitude_error.norm(), 1e-9);
  EXPECT_LT(r.command.cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_TRUE(expectNear(r.measured_q, q, 1e-9));
}

TEST_F(ControllerTest, ConfigurationFromImusInvertsTheEndRotations) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> th(0.01, 1.2), ph(-M_PI + 1e-3, M_PI - 1e-3);
  Eigen::VectorXd q(6), back(6);
  for (int i = 0; i < 200; ++i) {
    for (int k = 0; k < 3; ++k) q[2 * k] = th(rng), q[2 * k + 1] = ph(rng);
    std::vector<ImuSample> imus = imusAt(q, 0.0);
    imus[1].q.coeffs() *= 1.05;  // the scale does not matter
    ASSERT_TRUE(configurationFromImus(model, imus.data(), back));
    ASSERT_TRUE(expectNear(back, q, 1e-9)) << "sample " << i;
  }
  std::vector<ImuSample> imus = imusAt(Eigen::VectorXd::Zero(6), 0.0);
  ASSERT_TRUE(configurationFromImus(model, imus.data(), back));
  EXPECT_TRUE(expectNear(back, Eigen::VectorXd::Zero(6), 1e-12));  // straight: phi = 0
  back.setConstant(7.0);
  imus[2].q.coeffs().setZero();
  EXPECT_FALSE(configurationFromImus(model, imus.data(), back));
  imus[2].q.coeffs() << std::nan(""), 0, 0, 1;
  EXPECT_FALSE(configurationFromImus(model, imus.data(), back));
  EXPECT_TRUE(expectNear(back, Eigen::VectorXd::Constant(6, 7.0), 0.0)) << "untouched on failure";
  Eigen::VectorXd wrong(4);
  EXPECT_FALSE(configurationFromImus(model, imusAt(q, 0.0).data(), wrong));
}

TEST_F(ControllerTest, FeedForwardIsTheSetpointVelocityAndZeroChangesNothing) {
  opt.pretension = 0.0;
  const Eigen::VectorXd q = q0();
  const Eigen::VectorXd pos = motorsAt(q), speed = Eigen::VectorXd::Zero(12);
  // Zero feed-forward: bit-identical to the plain step.
  {
    AttitudeController a(model, opt), b(model, opt);
    ControllerResult ra = a.makeResult(), rb = b.makeResult();
    Eigen::VectorXd qd = q;
    qd[0] += 0.05;
    for (int i = 0; i < 5; ++i) {
      const double t = 0.002 * i;
      a.step(t, qd, imusAt(q, t).data(), pos, speed, ra);
      b.step(t, qd, Eigen::VectorXd::Zero(6), imusAt(q, t).data(), pos, speed, rb);
      ASSERT_EQ(ra.status, rb.status);
      ASSERT_TRUE(expectNear(ra.command, rb.command, 0.0));
    }
  }
  // At the setpoint, the commanded (u, v) rates are the feed-forward itself (no error, no rate measured yet:
  // Omega* = W uvdot_d, and W^+ W = I), below the limits.
  AttitudeController c(model, opt);
  ControllerResult r = c.makeResult();
  Eigen::VectorXd ff(6);
  ff << 0.2, -0.1, 0.05, 0.15, -0.12, 0.0;
  c.step(0.0, q, ff, imusAt(q, 0.0).data(), pos, speed, r);
  ASSERT_EQ(c.step(0.002, q, ff, imusAt(q, 0.002).data(), pos, speed, r), ControllerStatus::Ok);
  // The rate loop adds kp * W^+ (Omega* - 0) = kp * ff on top of the feed-forward path W^+ Omega* = ff.
  EXPECT_TRUE(expectNear(r.uv_rate, (1.0 + opt.rate_kp) * ff, 1e-9));
  EXPECT_LT(r.attitude_error.norm(), 1e-9);
}

TEST_F(ControllerTest, CommandsMoveTowardTheSetpointThroughTheTendonMap) {
  opt.pretension = 0.0;
  std::mt19937 rng(4);
  for (int trial = 0; trial < 50; ++trial) {
    AttitudeController c(model, opt);
    ControllerResult r = c.makeResult();
    const Eigen::VectorXd qm = test::randomConfiguration(model, rng) * 0.8;
    Eigen::VectorXd uvm(6), uvd(6);
    thetaPhiToUV(qm, uvm);
    std::normal_distribution<double> N(0, 0.02);
    uvd = uvm;
    for (int i = 0; i < 6; ++i) uvd[i] += N(rng);
    Eigen::VectorXd qd(6);
    uvToThetaPhi(uvd, qd);
    const Eigen::VectorXd pos = motorsAt(qm), speed = Eigen::VectorXd::Zero(12);
    c.step(0.0, qd, imusAt(qm, 0.0).data(), pos, speed, r);
    ASSERT_EQ(c.step(0.002, qd, imusAt(qm, 0.002).data(), pos, speed, r), ControllerStatus::Ok);
    // (u, v) rates point toward the setpoint, per segment.
    for (int k = 0; k < 3; ++k)
      EXPECT_GT((uvd - uvm).segment<2>(2 * k).dot(r.uv_rate.segment<2>(2 * k)), 0.0) << "trial " << trial;
    // Tendon rates are the tendon map of the (u, v) rates, motor speeds their spool conversion.
    EXPECT_TRUE(expectNear(r.tendon_velocity, Eigen::VectorXd(tendons.uvMatrix() * r.uv_rate), 1e-12));
    if (!r.speed_limited) {
      EXPECT_TRUE(expectNear(r.desired_speed, Eigen::VectorXd(-r.tendon_velocity / opt.spool_radius), 1e-9));
    }
  }
}

TEST_F(ControllerTest, PretensionActsOnlyInTheNullSpaceOfEachSegment) {
  AttitudeController c(model, opt);
  ControllerResult r = c.makeResult();
  const Eigen::VectorXd q = q0();
  const Eigen::VectorXd pos = motorsAt(q, 0.0);  // taut but without the take-up
  const Eigen::VectorXd speed = Eigen::VectorXd::Zero(12);
  c.step(0.0, q, imusAt(q, 0.0).data(), pos, speed, r);
  ASSERT_EQ(c.step(0.002, q, imusAt(q, 0.002).data(), pos, speed, r), ControllerStatus::Ok);
  // Every tendon is pulled (shortened) and the configuration does not change: the own-tendon rows of A annihilate it.
  EXPECT_LT(r.tendon_velocity.maxCoeff(), 0.0);
  Eigen::VectorXd qdot(6), uvdot(6);
  tendons.actuatorToJoint(r.tendon_velocity, qdot);
  thetaPhiToUV(qdot, uvdot);
  EXPECT_LT(uvdot.cwiseAbs().maxCoeff(), 1e-9);
  // With the take-up already in place, nothing is pulled any more.
  AttitudeController c2(model, opt);
  const Eigen::VectorXd pos2 = motorsAt(q, opt.pretension);
  c2.step(0.0, q, imusAt(q, 0.0).data(), pos2, speed, r);
  c2.step(0.002, q, imusAt(q, 0.002).data(), pos2, speed, r);
  EXPECT_LT(r.tendon_velocity.cwiseAbs().maxCoeff(), 1e-9);
}

TEST_F(ControllerTest, SpeedLimitScalesAllMotorsTogether) {
  opt.pretension = 0.0;
  opt.max_motor_speed = 1.0;
  opt.max_motor_accel = 1e9;
  AttitudeController c(model, opt);
  ControllerResult r = c.makeResult();
  Eigen::VectorXd qd = q0(), qm = Eigen::VectorXd::Zero(6);
  qm[0] = 1e-3;
  const Eigen::VectorXd pos = motorsAt(qm), speed = Eigen::VectorXd::Zero(12);
  c.step(0.0, qd, imusAt(qm, 0.0).data(), pos, speed, r);
  ASSERT_EQ(c.step(0.002, qd, imusAt(qm, 0.002).data(), pos, speed, r), ControllerStatus::Ok);
  EXPECT_TRUE(r.speed_limited);
  EXPECT_NEAR(r.desired_speed.cwiseAbs().maxCoeff(), 1.0, 1e-12);
  // Parallel to the unlimited tendon rates: the antagonistic pairs stay coordinated.
  const Eigen::VectorXd unlimited = -r.tendon_velocity / opt.spool_radius;
  EXPECT_NEAR(std::abs(unlimited.normalized().dot(r.desired_speed.normalized())), 1.0, 1e-12);
  EXPECT_LE(r.command.cwiseAbs().maxCoeff(), opt.max_command + 1e-12);
}

TEST_F(ControllerTest, OutputRateLimitAndSaturation) {
  opt.max_command_rate = 100.0;  // rad/s^2
  AttitudeController c(model, opt);
  ControllerResult r = c.makeResult();
  const Eigen::VectorXd qd = q0(), qm = Eigen::VectorXd::Zero(6), speed = Eigen::VectorXd::Zero(12);
  const Eigen::VectorXd pos = motorsAt(qm);
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(12);
  c.step(0.0, qd, imusAt(qm, 0.0).data(), pos, speed, r);
  for (int i = 1; i < 50; ++i) {
    const double t = 0.002 * i;
    ASSERT_EQ(c.step(t, qd, imusAt(qm, t).data(), pos, speed, r), ControllerStatus::Ok);
    EXPECT_LE((r.command - prev).cwiseAbs().maxCoeff(), 100.0 * 0.002 + 1e-9);
    EXPECT_LE(r.command.cwiseAbs().maxCoeff(), opt.max_command + 1e-12);
    prev = r.command;
  }
  EXPECT_GT(c.counters().command_saturated, 0u);
}

TEST_F(ControllerTest, RateIntegralIsBoundedUnderPersistentError) {
  AttitudeController c(model, opt);
  ControllerResult r = c.makeResult();
  const Eigen::VectorXd qd = q0(), qm = Eigen::VectorXd::Zero(6), speed = Eigen::VectorXd::Zero(12);
  const Eigen::VectorXd pos = motorsAt(qm);
  for (int i = 0; i < 2000; ++i) c.step(0.002 * i, qd, imusAt(qm, 0.002 * i).data(), pos, speed, r);  // never moves
  for (int k = 0; k < 3; ++k) EXPECT_LE(c.rateIntegral().col(k).norm(), opt.rate_integral_limit + 1e-12);
  EXPECT_LE(c.motorIntegral().cwiseAbs().maxCoeff(), opt.motor_integral_limit + 1e-12);
}

// ------------------------------------------------------------------------------------------------------------------
// Guards: each bad input gives its status, zero commands, no integrator change, and (except dt <= 0) a latch
// ------------------------------------------------------------------------------------------------------------------
class GuardTest : public ControllerTest {
 protected:
  void SetUp() override {
    c = std::make_unique<AttitudeController>(model, opt);
    r = std::make_unique<ControllerResult>(c->makeResult());
    qd = q0();
    qm = Eigen::VectorXd::Zero(6);
    pos = motorsAt(qm);
    speed = Eigen::VectorXd::Constant(12, 0.3);  // a speed error so that the motor integrals move
    for (int i = 0; i < 20; ++i) {
      t = 0.002 * i;
      c->step(t, qd, imusAt(qm, t).data(), pos, speed, *r);
    }
    ASSERT_EQ(r->status, ControllerStatus::Ok);
    rate_i = c->rateIntegral();
    motor_i = c->motorIntegral();
    ASSERT_GT(rate_i.norm(), 0.0);
    ASSERT_GT(motor_i.norm(), 0.0);
  }
  /// The result is a stop and the integrators did not move.
  void expectSafe(ControllerStatus want) {
    EXPECT_EQ(r->status, want) << controllerStatusName(r->status);
    EXPECT_EQ(r->command.norm(), 0.0);
    EXPECT_TRUE(expectNear(c->rateIntegral(), rate_i, 0.0));
    EXPECT_TRUE(expectNear(c->motorIntegral(), motor_i, 0.0));
  }
  /// Latched: a good step afterwards still stops, until reset().
  void expectLatched(ControllerStatus cause) {
    EXPECT_TRUE(c->latched());
    EXPECT_EQ(c->latchedCause(), cause);
    t += 0.002;
    EXPECT_EQ(c->step(t, qd, imusAt(qm, t).data(), pos, speed, *r), ControllerStatus::Latched);
    EXPECT_EQ(r->command.norm(), 0.0);
    c->reset();
    t += 0.002;
    EXPECT_EQ(c->step(t, qd, imusAt(qm, t).data(), pos, speed, *r), ControllerStatus::FirstStep);
    t += 0.002;
    EXPECT_EQ(c->step(t, qd, imusAt(qm, t).data(), pos, speed, *r), ControllerStatus::Ok);
    EXPECT_LE(r->command.cwiseAbs().maxCoeff(), opt.max_command_rate * 0.002 + 1e-9) << "ramps from zero";
  }
  std::unique_ptr<AttitudeController> c;
  std::unique_ptr<ControllerResult> r;
  Eigen::VectorXd qd, qm, pos, speed;
  Eigen::Matrix2Xd rate_i;
  Eigen::VectorXd motor_i;
  double t = 0;
};

TEST_F(GuardTest, NanImuQuaternion) {
  t += 0.002;
  std::vector<ImuSample> s = imusAt(qm, t);
  s[1].q.x() = std::nan("");
  c->step(t, qd, s.data(), pos, speed, *r);
  expectSafe(ControllerStatus::ImuInvalid);
  EXPECT_EQ(r->bad_index, 1);
  expectLatched(ControllerStatus::ImuInvalid);
}

TEST_F(GuardTest, ZeroAndNonUnitImuQuaternion) {
  t += 0.002;
  std::vector<ImuSample> s = imusAt(qm, t);
  s[2].q.coeffs().setZero();
  c->step(t, qd, s.data(), pos, speed, *r);
  expectSafe(ControllerStatus::ImuInvalid);
  EXPECT_EQ(r->bad_index, 2);
  expectLatched(ControllerStatus::ImuInvalid);
  t += 0.002;
  s = imusAt(qm, t);
  s[0].q.coeffs() *= 1.5;
  c->step(t, qd, s.data(), pos, speed, *r);
  EXPECT_EQ(r->status, ControllerStatus::ImuInvalid);
}

TEST_F(GuardTest, NanOrImplausibleGyro) {
  t += 0.002;
  std::vector<ImuSample> s = imusAt(qm, t);
  s[0].angular_velocity.y() = INFINITY;
  c->step(t, qd, s.data(), pos, speed, *r);
  expectSafe(ControllerStatus::ImuInvalid);
  c->reset();
  s = imusAt(qm, t += 0.002);
  s[0].angular_velocity.y() = 100.0;  // > max_imu_rate
  c->step(t, qd, s.data(), pos, speed, *r);
  EXPECT_EQ(r->status, ControllerStatus::ImuInvalid);
}

TEST_F(GuardTest, StaleImuWithinThreePeriods) {
  // IMU 1 stops updating (its stamp freezes) while the others go on: stale on the third step without a sample.
  const double frozen = t;
  int steps = 0;
  while (steps < 10) {
    t += 0.002;
    ++steps;
    std::vector<ImuSample> s = imusAt(qm, t);
    s[1].stamp = frozen;
    rate_i = c->rateIntegral();
    motor_i = c->motorIntegral();
    if (c->step(t, qd, s.data(), pos, speed, *r) != ControllerStatus::Ok) break;
  }
  EXPECT_EQ(steps, 3);
  EXPECT_EQ(r->bad_index, 1);
  expectSafe(ControllerStatus::ImuStale);
  expectLatched(ControllerStatus::ImuStale);
}

TEST_F(GuardTest, NeverReceivedImuIsStale) {
  c->reset();
  std::vector<ImuSample> s = imusAt(qm, t);
  s[2].stamp = -1.0;
  EXPECT_EQ(c->step(t, qd, s.data(), pos, speed, *r), ControllerStatus::ImuStale);
  EXPECT_EQ(r->bad_index, 2);
}

TEST_F(GuardTest, OutOfOrderImuSampleIsIgnoredNotUsed) {
  t += 0.002;
  std::vector<ImuSample> s = imusAt(qm, t);
  s[0].stamp = t - 0.004;  // older than the last accepted one
  s[0].q = Eigen::Quaterniond(0, 1, 0, 0);  // and wildly different: must not be used
  EXPECT_EQ(c->step(t, qd, s.data(), pos, speed, *r), ControllerStatus::Ok);
  EXPECT_EQ(c->counters().imu_out_of_order, 1u);
  EXPECT_LT(r->measured_q[0], 1e-6);
}

TEST_F(GuardTest, NanSetpoint) {
  t += 0.002;
  Eigen::VectorXd bad = qd;
  bad[3] = std::nan("");
  c->step(t, bad, imusAt(qm, t).data(), pos, speed, *r);
  expectSafe(ControllerStatus::SetpointInvalid);
  expectLatched(ControllerStatus::SetpointInvalid);
}

TEST_F(GuardTest, NanOrWrongSizeFeedForward) {
  t += 0.002;
  Eigen::VectorXd ff = Eigen::VectorXd::Zero(6);
  ff[1] = std::numeric_limits<double>::infinity();
  c->step(t, qd, ff, imusAt(qm, t).data(), pos, speed, *r);
  expectSafe(ControllerStatus::SetpointInvalid);
  expectLatched(ControllerStatus::SetpointInvalid);
  t += 0.002;
  EXPECT_EQ(c->step(t, qd, Eigen::VectorXd::Zero(5), imusAt(qm, t).data(), pos, speed, *r),
            ControllerStatus::SetpointInvalid);
  EXPECT_EQ(r->command.norm(), 0.0);
  EXPECT_TRUE(c->latched());
}

TEST_F(GuardTest, WrongSizeSetpoint) {
  t += 0.002;
  c->step(t, Eigen::VectorXd::Zero(4), imusAt(qm, t).data(), pos, speed, *r);
  expectSafe(ControllerStatus::SetpointInvalid);
}

TEST_F(GuardTest, NonFiniteMotorFeedback) {
  t += 0.002;
  Eigen::VectorXd bad = speed;
  bad[7] = std::nan("");
  c->step(t, qd, imusAt(qm, t).data(), pos, bad, *r);
  expectSafe(ControllerStatus::MotorStateInvalid);
  EXPECT_EQ(r->bad_index, 7);
  expectLatched(ControllerStatus::MotorStateInvalid);
}

TEST_F(GuardTest, DtZeroAndNegativeStopWithoutLatching) {
  c->step(t, qd, imusAt(qm, t).data(), pos, speed, *r);  // the same time again
  expectSafe(ControllerStatus::DtNonPositive);
  EXPECT_FALSE(c->latched());
  c->step(std::nan(""), qd, imusAt(qm, t).data(), pos, speed, *r);
  expectSafe(ControllerStatus::DtNonPositive);
  c->step(t - 1.0, qd, imusAt(qm, t - 1.0).data(), pos, speed, *r);  // backward: timing restarts
  expectSafe(ControllerStatus::DtNonPositive);
  EXPECT_FALSE(c->latched());
  EXPECT_EQ(c->counters().dt_non_positive, 3u);
}

TEST_F(GuardTest, LargeDtLatches) {
  t += 0.2;  // > max_dt
  c->step(t, qd, imusAt(qm, t).data(), pos, speed, *r);
  expectSafe(ControllerStatus::DtTooLarge);
  expectLatched(ControllerStatus::DtTooLarge);
}

// ------------------------------------------------------------------------------------------------------------------
// Closed loop on the device simulator at the byte level (the pty version is in test_hil_pty.cpp)
// ------------------------------------------------------------------------------------------------------------------
TEST_F(ControllerTest, ClosedLoopStepConvergesOnTheSimulator) {
  DeviceSimOptions so;
  so.imu_orientation_noise = 2e-4;
  so.imu_rate_noise = 2e-3;
  so.imu_rate_bias = Eigen::Vector3d(0.01, -0.005, 0.002);
  test::BytePlant plant(model, so);
  AttitudeController c(model, opt);
  ControllerResult r = c.makeResult();
  const double dt = 0.002;
  const Eigen::VectorXd qd = q0();
  protocol::DeviceState st;
  Eigen::VectorXd pos, speed;
  std::vector<ImuSample> imus;
  plant.send(protocol::MsgType::Enable, 0.0);
  double t_conv = -1;
  uint16_t slack_after_1s = 0;
  for (int i = 0; i <= 1000; ++i) {
    const double t = i * dt;
    ASSERT_TRUE(plant.advance(t, st));
    test::fromDeviceState(st, 4096, t, pos, speed, imus);
    const ControllerStatus s = c.step(t, qd, imus.data(), pos, speed, r);
    ASSERT_TRUE(s == ControllerStatus::Ok || (i == 0 && s == ControllerStatus::FirstStep)) << controllerStatusName(s);
    plant.send(protocol::MsgType::Velocity, t, &r.command);
    const double err = test::maxSegmentAttitudeError(model, plant.sim.configuration(), qd);
    if (err < 0.01 && t_conv < 0) t_conv = t;
    if (err >= 0.01) t_conv = -1;
    if (t > 1.0)
      for (int m = 0; m < 12; ++m) slack_after_1s |= st.motors[m].status & protocol::kMotorTendonSlack;
  }
  // Documented (README): a step from straight to q0 settles within 0.01 rad in under 1.2 s at the shipped gains.
  std::cout << "[ info     ] settled within 0.01 rad after " << t_conv << " s\n";
  EXPECT_GT(t_conv, 0.0);
  EXPECT_LT(t_conv, 1.2);
  EXPECT_EQ(slack_after_1s, 0) << "a tendon went slack";
  EXPECT_LT(plant.sim.tendonExcess().maxCoeff(), 0.0) << "every tendon is tensioned by the take-up";
}
