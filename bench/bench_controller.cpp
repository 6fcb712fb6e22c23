// Controller and protocol benchmarks: one attitude-controller step (3 segments, 12 motors; target <= 5 us), the
// serial codec (encode a velocity command, encode/parse a 12-motor 3-IMU state frame), the CAN state assembly.
// The closed loop over a real pty is measured by cr_hil_bench (src/tools/cr_hil_bench.cpp), not here.
#include <benchmark/benchmark.h>

#include <random>

#include "continuum_avoidance/core/attitude_controller.h"
#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/core/motor_protocol.h"

using namespace continuum_avoidance;

namespace {
const RobotModel& model() {
  static const RobotModel m = RobotModel::fromYamlFile(std::string(CA_PACKAGE_DIR) + "/config/robot.yaml");
  return m;
}

/// 256 measured situations (configuration, IMU samples, motor state) near random setpoints.
struct Case {
  Eigen::VectorXd setpoint, pos, speed;
  ImuSample imu[3];
};
const std::vector<Case>& cases() {
  static const std::vector<Case> cs = [] {
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    KinematicsData kin(model());
    TendonMap tm(model());
    std::vector<Case> v;
    for (int i = 0; i < 256; ++i) {
      Case c;
      Eigen::VectorXd q(6);
      for (int k = 0; k < 3; ++k) q[2 * k] = 1.5 * U(rng), q[2 * k + 1] = M_PI * (2 * U(rng) - 1);
      c.setpoint = q;
      for (int k = 0; k < 3; ++k) c.setpoint[2 * k] += 0.05;
      forwardKinematics(model(), kin, q, false);
      for (int k = 0; k < 3; ++k) {
        c.imu[k].q = Eigen::Quaterniond(kin.seg[k].end.R);
        c.imu[k].angular_velocity = Eigen::Vector3d(0.1 * U(rng), 0.1 * U(rng), 0.0);
      }
      Eigen::VectorXd dl(12);
      tm.jointToActuator(q, dl);
      c.pos = -dl / 0.01;
      c.speed = Eigen::VectorXd::Constant(12, 0.5);
      v.push_back(c);
    }
    return v;
  }();
  return cs;
}

void BM_ControllerStep3Seg12Motors(benchmark::State& st) {
  AttitudeController c(model(), AttitudeControllerOptions::fromYamlFile(std::string(CA_PACKAGE_DIR) + "/config/controller.yaml"));
  ControllerResult r = c.makeResult();
  double t = 0.0;
  size_t i = 0;
  ImuSample imu[3];
  for (auto _ : st) {
    const Case& cs = cases()[i++ & 255];
    t += 0.002;
    for (int k = 0; k < 3; ++k) imu[k] = cs.imu[k], imu[k].stamp = t;
    const ControllerStatus s = c.step(t, cs.setpoint, imu, cs.pos, cs.speed, r);
    if (s != ControllerStatus::Ok && s != ControllerStatus::FirstStep) st.SkipWithError(controllerStatusName(s));
    benchmark::DoNotOptimize(r.command.data());
  }
}
BENCHMARK(BM_ControllerStep3Seg12Motors);

void BM_EncodeVelocityCommand(benchmark::State& st) {
  protocol::HostCommand c;
  c.type = protocol::MsgType::Velocity;
  c.count = 12;
  for (int i = 0; i < 12; ++i) c.velocity[i] = 1.25 * i;
  uint8_t buf[protocol::kMaxFrame];
  size_t len;
  for (auto _ : st) {
    ++c.seq;
    protocol::encodeCommand(c, buf, sizeof buf, len);
    benchmark::DoNotOptimize(buf);
  }
}
BENCHMARK(BM_EncodeVelocityCommand);

protocol::DeviceState sampleState() {
  protocol::DeviceState s;
  s.motor_count = 12;
  s.imu_count = 3;
  for (int i = 0; i < 12; ++i) s.motors[i].encoder = 1000 * i, s.motors[i].speed = 0.5 * i;
  for (int k = 0; k < 3; ++k) s.imus[k].qw = 0.9, s.imus[k].qx = 0.1, s.imus[k].wx = 0.3;
  return s;
}

void BM_EncodeStateFrame(benchmark::State& st) {
  const protocol::DeviceState s = sampleState();
  uint8_t buf[protocol::kMaxFrame];
  size_t len;
  for (auto _ : st) {
    protocol::encodeState(s, 1, buf, sizeof buf, len);
    benchmark::DoNotOptimize(buf);
  }
}
BENCHMARK(BM_EncodeStateFrame);

void BM_ParseAndDecodeStateFrame(benchmark::State& st) {
  uint8_t buf[protocol::kMaxFrame];
  size_t len;
  protocol::encodeState(sampleState(), 1, buf, sizeof buf, len);
  protocol::FrameParser p;
  protocol::DeviceState out;
  for (auto _ : st) {
    p.push(buf, len);
    protocol::Frame f;
    if (!p.next(f) || !protocol::decodeState(f.payload, f.length, out)) st.SkipWithError("parse failed");
    benchmark::DoNotOptimize(out.motors[0].encoder);
  }
  st.SetBytesProcessed(st.iterations() * len);
}
BENCHMARK(BM_ParseAndDecodeStateFrame);

void BM_ParseGarbageByteStream(benchmark::State& st) {
  std::vector<uint8_t> junk(4096);
  std::mt19937 rng(9);
  for (uint8_t& b : junk) b = static_cast<uint8_t>(rng());
  protocol::FrameParser p;
  for (auto _ : st) {
    size_t off = 0;
    while (off < junk.size()) {
      off += p.push(junk.data() + off, junk.size() - off);
      protocol::Frame f;
      while (p.next(f)) benchmark::DoNotOptimize(f.length);
    }
  }
  st.SetBytesProcessed(st.iterations() * junk.size());
}
BENCHMARK(BM_ParseGarbageByteStream);

void BM_CanStateAssembly(benchmark::State& st) {
  protocol::CanFrame frames[32];
  const int n = protocol::encodeCanState(sampleState(), frames, 32);
  protocol::CanStateAssembler as;
  protocol::DeviceState out;
  for (auto _ : st) {
    for (int i = 0; i < n; ++i) as.feed(frames[i], out);
    benchmark::DoNotOptimize(out.motors[0].encoder);
  }
}
BENCHMARK(BM_CanStateAssembly);
}  // namespace
BENCHMARK_MAIN();
