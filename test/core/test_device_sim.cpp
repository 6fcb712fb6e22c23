// The device simulator on its own (driven with encoded frames through BytePlant, no OS transport): motor speed
// first-order response and encoder counts against closed forms, the IMUs against FK (without noise, with bias),
// the device watchdog's 100 ms, the speed limit, and the dropped-byte fault knob.
#include <gtest/gtest.h>

#include <cmath>

#include "continuum_avoidance/core/device_sim.h"
#include "continuum_avoidance/core/kinematics.h"
#include "hil_util.h"
#include "test_util.h"

using namespace continuum_avoidance;
using protocol::MsgType;

namespace {

class DeviceSimTest : public ::testing::Test {
 protected:
  RobotModel model = test::prototype();
  DeviceSimOptions so;  // no noise, no bias
};

TEST_F(DeviceSimTest, MotorSpeedIsFirstOrderAndEncodersCountTheAngle) {
  test::BytePlant p(model, so);
  protocol::DeviceState st;
  p.advance(0.0, st);  // the device's clock starts at its first step
  p.send(MsgType::Enable, 0.0);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(12);
  v[0] = 10.0;  // one spool at 10 rad/s, one at -4 rad/s
  v[5] = -4.0;
  p.send(MsgType::Velocity, 0.0, &v);
  const double tau = so.motor_time_constant;
  for (double t = 0.002; t <= 0.0501; t += 0.002) {
    p.send(MsgType::Velocity, t - 0.002 + 1e-9, &v);  // keep the watchdog fed
    ASSERT_TRUE(p.advance(t, st));
    for (int i : {0, 5}) {
      const double w = v[i] * (1.0 - std::exp(-t / tau));            // speed of a first-order lag
      const double a = v[i] * (t - tau * (1.0 - std::exp(-t / tau)));  // its integral: the spool angle
      EXPECT_NEAR(p.sim.motorSpeeds()[i], w, 1e-9 * std::abs(v[i])) << "motor " << i << " t " << t;
      // trapezoidal angle on sub-steps h: the error accumulates to at most |v| tau (h / tau)^2 / 12 (the integral
      // of h^2 / 12 |w''|), plus rounding
      const double h = so.physics_step;
      EXPECT_NEAR(p.sim.motorAngles()[i], a, std::abs(v[i]) * tau * (h / tau) * (h / tau) / 12 * 1.01 + 1e-12)
          << "motor " << i << " t " << t;
      EXPECT_NEAR(st.motors[i].speed, p.sim.motorSpeeds()[i], 0.5e-5 + 1e-12);  // 1e-5 rad/s on the wire
      EXPECT_LE(std::abs(st.motors[i].encoder - p.sim.motorAngles()[i] * so.counts_per_rev / (2 * M_PI)), 0.5);
    }
    EXPECT_EQ(p.sim.motorSpeeds()[1], 0.0);
    // the spool winds its tendon: delta_l = -r angle
    EXPECT_NEAR(p.sim.tendonLengths()[0], -so.spool_radius * p.sim.motorAngles()[0], 1e-15);
  }
  EXPECT_TRUE(st.flags & protocol::kDevEnabled);
}

TEST_F(DeviceSimTest, CommandsBeyondTheSpeedLimitAreClippedAndFlagged) {
  test::BytePlant p(model, so);
  protocol::DeviceState st;
  p.advance(0.0, st);
  p.send(MsgType::Enable, 0.0);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(12);
  v[2] = 2.0 * so.max_motor_speed;
  p.send(MsgType::Velocity, 0.0, &v);
  ASSERT_TRUE(p.advance(0.002, st));
  EXPECT_EQ(p.sim.targets()[2], so.max_motor_speed);
  EXPECT_TRUE(st.motors[2].status & protocol::kMotorSpeedLimit);
  EXPECT_FALSE(st.motors[1].status & protocol::kMotorSpeedLimit);
}

TEST_F(DeviceSimTest, ImusReadTheFkOrientationAndBiasShiftsIt) {
  Eigen::VectorXd q(6);
  q << 0.5, 0.3, 0.6, -1.2, 0.3, 2.5;
  DeviceSimOptions biased = so;
  biased.imu_orientation_bias = Eigen::Vector3d(0.01, -0.02, 0.005);
  biased.imu_rate_bias = Eigen::Vector3d(0.03, 0.0, -0.01);
  test::BytePlant clean(model, so), bias(model, biased);
  clean.sim.setConfiguration(q);
  bias.sim.setConfiguration(q);
  protocol::DeviceState a, b;
  ASSERT_TRUE(clean.advance(0.002, a));
  ASSERT_TRUE(bias.advance(0.002, b));
  ASSERT_EQ(a.imu_count, 3);
  EXPECT_LT((clean.sim.configuration() - q).norm(), 1e-9);  // the tendon lengths give back the configuration
  KinematicsData kin(model);
  forwardKinematics(model, kin, clean.sim.configuration(), false);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Quaterniond fk(kin.seg[k].end.R);
    const Eigen::Quaterniond qa(a.imus[k].qw, a.imus[k].qx, a.imus[k].qy, a.imus[k].qz);
    const Eigen::Quaterniond qb(b.imus[k].qw, b.imus[k].qx, b.imus[k].qy, b.imus[k].qz);
    EXPECT_TRUE(a.imus[k].flags & protocol::kImuValid);
    // quaternion components are i16 [1/16384] on the wire: a rotation error of at most ~1.3e-4 rad
    EXPECT_LT(quaternionError(fk, qa).norm(), 1.5e-4) << "IMU " << k;
    // the orientation bias is a world-frame rotation applied on the left: q_b = exp(bias) q_fk
    EXPECT_LT((quaternionError(qb, qa) - biased.imu_orientation_bias).norm(), 3e-4) << "IMU " << k;
    // at rest the gyro reads its bias alone (i16 [1e-3 rad/s] on the wire)
    EXPECT_NEAR(a.imus[k].wx, 0.0, 1e-12);
    EXPECT_NEAR(b.imus[k].wx, 0.03, 0.5e-3);
    EXPECT_NEAR(b.imus[k].wy, 0.0, 0.5e-3);
    EXPECT_NEAR(b.imus[k].wz, -0.01, 0.5e-3);
  }
}

TEST_F(DeviceSimTest, WatchdogDisablesTheMotorsAfter100msWithoutAHostFrame) {
  test::BytePlant p(model, so);
  protocol::DeviceState st;
  p.send(MsgType::Enable, 0.0);
  Eigen::VectorXd v = Eigen::VectorXd::Constant(12, 1.0);
  double t = 0.0;
  for (; t < 0.1; t += 0.002) {
    p.send(MsgType::Velocity, t, &v);
    p.advance(t + 0.002, st);
  }
  const double last = t - 0.002;  // the last host frame
  ASSERT_TRUE(p.sim.enabled());
  double t_off = -1.0;
  for (double u = last + 0.003; u < last + 0.3; u += 0.001) {
    p.advance(u, st);
    if (!p.sim.enabled()) {
      t_off = u;
      break;
    }
  }
  ASSERT_GT(t_off, 0.0) << "the watchdog never tripped";
  EXPECT_GT(t_off - last, so.watchdog_timeout - 1e-9);
  EXPECT_LE(t_off - last, so.watchdog_timeout + 0.001 + 1e-9);
  EXPECT_TRUE(p.sim.watchdogTripped());
  EXPECT_EQ(p.sim.targets().norm(), 0.0);
  p.advance(t_off + 0.002, st);
  EXPECT_TRUE(st.flags & protocol::kDevWatchdogTripped);
  EXPECT_FALSE(st.flags & protocol::kDevEnabled);
  // A velocity frame alone does not restart the motors: only an enable does (and it never resumes old commands).
  p.send(MsgType::Velocity, t_off + 0.003, &v);
  p.advance(t_off + 0.004, st);
  EXPECT_FALSE(p.sim.enabled());
  EXPECT_EQ(p.sim.targets().norm(), 0.0);
  p.send(MsgType::Enable, t_off + 0.005);
  EXPECT_TRUE(p.sim.enabled());
  EXPECT_EQ(p.sim.targets().norm(), 0.0);
}

TEST_F(DeviceSimTest, DroppedBytesBreakFramesThatTheParserRejects) {
  DeviceSimOptions o = so;
  o.seed = 3;
  test::BytePlant p(model, o);
  p.sim.faults.drop_byte_probability = 0.01;
  protocol::FrameParser parser;
  std::vector<uint8_t> bytes;
  size_t total = 0;
  int good = 0;
  for (int i = 1; i <= 500; ++i) {
    const double t = 0.002 * i;
    p.sim.advance(t);
    total += p.sim.takeOutput(t, bytes);
    for (size_t off = 0; off < bytes.size();) {
      off += parser.push(bytes.data() + off, bytes.size() - off);
      protocol::Frame f;
      protocol::DeviceState st;
      while (parser.next(f))
        if (f.type == MsgType::State && protocol::decodeState(f.payload, f.length, st)) ++good;
    }
  }
  const uint64_t bad = parser.counters().bad_crc + parser.counters().bad_length;
  EXPECT_GT(bad, 0u) << "no frame was broken by the dropped bytes";
  EXPECT_GT(good, 0) << "no frame survived";
  EXPECT_LT(good, 500);
  EXPECT_GT(total, 0u);
}

}  // namespace
