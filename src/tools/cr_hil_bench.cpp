// cr_hil_bench: the closed loop over a real pty in real time, at 500 Hz, for a fixed duration. The device simulator
// runs in its own thread (woken by host bytes, replying at once); the host runs MotorDriver + AttitudeController on
// an absolute-time schedule. Prints missed cycles and the command-to-state latency (send of a velocity frame to the
// arrival of the state frame that echoes it): median, p99, max.
//
//   cr_hil_bench [--duration 60] [--rate 500] [--realtime-priority 0]
//
// --realtime-priority P > 0 runs both threads under SCHED_FIFO priority P (as the robot's driver and controller
// nodes run with realtime_priority); refused (not root, no CAP_SYS_NICE): a warning, normal scheduling.
#include <poll.h>
#include <sched.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "continuum_avoidance/core/attitude_controller.h"
#include "continuum_avoidance/core/device_sim.h"
#include "continuum_avoidance/core/motor_driver.h"

using namespace continuum_avoidance;

namespace {
double mono() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
void sleepUntil(double t) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(t);
  ts.tv_nsec = static_cast<long>((t - ts.tv_sec) * 1e9);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}
double pct(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}
}  // namespace

int main(int argc, char** argv) {
  double duration = 60.0, rate = 500.0;
  int priority = 0;
  if ((argc - 1) % 2 != 0) {
    std::fprintf(stderr, "usage: cr_hil_bench [--duration S] [--rate HZ] [--realtime-priority P]\n");
    return 2;
  }
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--duration")) duration = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--rate")) rate = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--realtime-priority")) priority = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "cr_hil_bench: unknown option %s\nusage: cr_hil_bench [--duration S] [--rate HZ] "
                   "[--realtime-priority P]\n", argv[i]);
      return 2;
    }
  }
  if (!(duration > 0) || !(rate > 0) || priority < 0 || priority > 99) {
    std::fprintf(stderr, "cr_hil_bench: --duration and --rate must be > 0, --realtime-priority in [0, 99]\n");
    return 2;
  }
  if (priority > 0) {  // before the device thread starts: it inherits the policy
    sched_param sp{};
    sp.sched_priority = priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
      std::fprintf(stderr, "cr_hil_bench: SCHED_FIFO %d refused (%s): normal scheduling\n", priority,
                   std::strerror(errno));
      priority = 0;
    }
  }
  const std::string pkg = CA_PACKAGE_DIR;
  const RobotModel model = RobotModel::fromYamlFile(pkg + "/config/robot.yaml");
  DeviceSimOptions so;
  so.imu_orientation_noise = 2e-4;
  so.imu_rate_noise = 2e-3;
  so.state_period = 1.0 / rate;
  DeviceSimulator sim(model, so);
  const std::string link = "/tmp/cr_hil_bench_" + std::to_string(getpid());
  PtyDevice pty(sim, link);
  std::atomic<bool> stop{false};
  const double t0 = mono();
  std::thread device([&] {
    while (!stop) {
      pollfd p{pty.masterFd(), POLLIN, 0};
      timespec to{0, 250000};
      ppoll(&p, 1, &to, nullptr);
      pty.step(mono() - t0);
    }
  });

  MotorDriverOptions dopt = MotorDriverOptions::fromYamlFile(pkg + "/config/motor_driver.yaml");
  dopt.serial.port = link;
  dopt.state_period = 1.0 / rate;
  MotorDriver drv(dopt);
  AttitudeController ctl(model, AttitudeControllerOptions::fromYamlFile(pkg + "/config/controller.yaml"));
  ControllerResult res = ctl.makeResult();
  const int fd_unused = -1;
  (void)fd_unused;
  const double T = 1.0 / rate;
  drv.start(mono() - t0);
  // Connect and enable.
  double next = mono() + T;
  for (int i = 0; i < 1000 && drv.state() != DriverState::Hold; ++i) {
    sleepUntil(next);
    next += T;
    drv.poll(mono() - t0);
  }
  if (drv.state() != DriverState::Hold || !drv.enable(mono() - t0)) {
    std::fprintf(stderr, "cr_hil_bench: could not connect/enable: %s (%s)\n", driverStateName(drv.state()),
                 driverReasonName(drv.reason()));
    stop = true;
    device.join();
    return 1;
  }
  const auto& link_ref = static_cast<const SerialLink&>(drv.link());
  std::vector<double> latency, lateness, step_us;
  latency.reserve(static_cast<size_t>(duration * rate) + 16);
  lateness.reserve(latency.capacity());
  step_us.reserve(latency.capacity());
  long cycles = 0, overruns = 0, no_reply = 0, not_ok = 0, reenables = 0;
  Eigen::VectorXd q(6), pos(12), speed(12);
  const double start = mono();
  next = start + T;
  while (mono() - start < duration) {
    sleepUntil(next);
    const double wake = mono();
    lateness.push_back(wake - next);
    if (wake - next > T) ++overruns;
    const double deadline = next + T;
    next += T;
    ++cycles;
    const double now = wake - t0, ts = wake - start;
    drv.poll(now);
    if (drv.state() != DriverState::Enabled) {
      // Benchmark only: after a fault (a starved thread on a loaded machine) re-enable as an operator would, and
      // count it; the safety logic itself is unchanged.
      ++not_ok;
      if (drv.state() == DriverState::Hold && drv.enable(now)) {
        ++reenables;
        ctl.reset();
      }
      continue;
    }
    // A slow figure in configuration space keeps every motor moving.
    q << 0.5 + 0.2 * std::sin(0.5 * ts), 0.3 + 0.5 * ts, 0.6, -1.2 + 0.3 * std::sin(0.7 * ts), 0.3 + 0.1 * std::cos(ts), 2.5;
    drv.motorPositions(pos);
    drv.motorSpeeds(speed);
    ImuSample imus[3] = {drv.imu(0), drv.imu(1), drv.imu(2)};
    const double c0 = mono();
    const ControllerStatus st = ctl.step(now, q, imus, pos, speed, res);
    step_us.push_back(1e6 * (mono() - c0));
    if (st != ControllerStatus::Ok && st != ControllerStatus::FirstStep) {
      ++not_ok;
      std::fprintf(stderr, "controller: %s\n", controllerStatusName(st));
      drv.disable(now);
      continue;
    }
    const double sent = mono();
    drv.sendVelocities(st == ControllerStatus::Ok ? res.command : Eigen::VectorXd::Zero(12), now, now);
    const uint8_t seq = drv.lastSeq();
    // Wait for the state frame that echoes this command (until shortly before the next cycle).
    bool got = false;
    while (!got && mono() < deadline - 0.0002) {
      pollfd p{link_ref.fd(), POLLIN, 0};
      const double left = deadline - 0.0002 - mono();
      timespec to{0, static_cast<long>(std::max(0.0, left) * 1e9)};
      if (ppoll(&p, 1, &to, nullptr) > 0) {
        const double arrival = mono();
        drv.poll(arrival - t0);
        if (drv.hasState() && drv.deviceState().echo_seq == seq) {
          latency.push_back(arrival - sent);
          got = true;
        }
      }
    }
    if (!got) ++no_reply;
  }
  drv.shutdown(mono() - t0);
  stop = true;
  device.join();
  std::printf("closed loop over a pty at %.0f Hz for %.1f s: %ld cycles (SCHED_FIFO priority %d)\n", rate, duration,
              cycles, priority);
  std::printf("missed cycles: %ld (no echoing state before the next cycle: %ld, wake-up more than one period late: %ld, "
              "not enabled/ok: %ld)\n",
              no_reply + overruns + not_ok, no_reply, overruns, not_ok);
  std::printf("command-to-state latency [us]: median %.1f  p99 %.1f  max %.1f  (n = %zu)\n", 1e6 * pct(latency, 0.5),
              1e6 * pct(latency, 0.99), 1e6 * pct(latency, 1.0), latency.size());
  std::printf("wake-up lateness [us]: median %.1f  p99 %.1f  max %.1f\n", 1e6 * pct(lateness, 0.5),
              1e6 * pct(lateness, 0.99), 1e6 * pct(lateness, 1.0));
  std::printf("controller step [us]: median %.2f  p99 %.2f  max %.2f\n", pct(step_us, 0.5), pct(step_us, 0.99),
              pct(step_us, 1.0));
  std::printf("driver: states %lu, comm_lost %lu, re-enables %ld, corrupt frames %lu, final state %s\n",
              (unsigned long)drv.counters().states, (unsigned long)drv.counters().comm_lost, reenables,
              (unsigned long)link_ref.counters().corrupt_frames, driverStateName(drv.state()));
  return 0;
}
