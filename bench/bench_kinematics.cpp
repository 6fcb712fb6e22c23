// Kinematics benchmarks: tip FK, tip FK + analytic Jacobian, all disk frames, tendon map (prototype, 3 segments).
#include <benchmark/benchmark.h>

#include <random>

#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/core/tendon_map.h"

using namespace continuum_avoidance;

namespace {
const RobotModel& model() {
  static const RobotModel m = RobotModel::fromYamlFile(std::string(CA_PACKAGE_DIR) + "/config/robot.yaml");
  return m;
}

/// 1024 random configurations, cycled through so that the branch predictor sees realistic inputs.
const std::vector<Eigen::VectorXd>& configs() {
  static const std::vector<Eigen::VectorXd> qs = [] {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    std::vector<Eigen::VectorXd> v;
    for (int i = 0; i < 1024; ++i) {
      Eigen::VectorXd q(6);
      for (int k = 0; k < 3; ++k) q[2 * k] = 2.0 * U(rng), q[2 * k + 1] = M_PI * (2 * U(rng) - 1);
      v.push_back(q);
    }
    return v;
  }();
  return qs;
}

void BM_TipFK(benchmark::State& st) {
  KinematicsData d(model());
  size_t i = 0;
  for (auto _ : st) {
    forwardKinematics(model(), d, configs()[i++ & 1023], false);
    benchmark::DoNotOptimize(d.tip().p);
  }
}
BENCHMARK(BM_TipFK);

void BM_TipFKAndJacobian(benchmark::State& st) {
  KinematicsData d(model());
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, 6);
  size_t i = 0;
  for (auto _ : st) {
    forwardKinematics(model(), d, configs()[i++ & 1023], true);
    tipJacobian(model(), d, Chart::UV, &J, nullptr);
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_TipFKAndJacobian);

void BM_TipFKAndJacobianThetaPhiLinearAndAngular(benchmark::State& st) {
  KinematicsData d(model());
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jv(3, 6), Jw(3, 6);
  size_t i = 0;
  for (auto _ : st) {
    forwardKinematics(model(), d, configs()[i++ & 1023], true);
    tipJacobian(model(), d, Chart::ThetaPhi, &Jv, &Jw);
    benchmark::DoNotOptimize(Jv.data());
    benchmark::DoNotOptimize(Jw.data());
  }
}
BENCHMARK(BM_TipFKAndJacobianThetaPhiLinearAndAngular);

void BM_AllDiskFrames(benchmark::State& st) {
  KinematicsData d(model());
  std::vector<Frame> disks(model().numDisks());
  size_t i = 0;
  for (auto _ : st) {
    forwardKinematics(model(), d, configs()[i++ & 1023], false);
    diskFrames(model(), d, disks);
    benchmark::DoNotOptimize(disks.data());
  }
  st.counters["disks"] = static_cast<double>(disks.size());
}
BENCHMARK(BM_AllDiskFrames);

void BM_BodyPointJacobian(benchmark::State& st) {
  KinematicsData d(model());
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, 6);
  forwardKinematics(model(), d, configs()[0], true);
  double s = 0.0;
  for (auto _ : st) {
    s += 0.0137;
    if (s > 0.45) s -= 0.45;
    bodyJacobian(model(), d, s, Eigen::Vector3d(0.02, 0.01, 0), Chart::UV, &J, nullptr);
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_BodyPointJacobian);

void BM_TendonJointToActuator(benchmark::State& st) {
  TendonMap map(model());
  Eigen::VectorXd dl(12);
  size_t i = 0;
  for (auto _ : st) {
    map.jointToActuator(configs()[i++ & 1023], dl);
    benchmark::DoNotOptimize(dl.data());
  }
}
BENCHMARK(BM_TendonJointToActuator);
}  // namespace

BENCHMARK_MAIN();
