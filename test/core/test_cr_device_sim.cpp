// The standalone device simulator (tools/cr_device_sim, no ROS) as a user runs it: a separate process on a pty that
// the host's MotorDriver opens as a serial port, in real time. Checks that it connects into HOLD, follows velocity
// commands after an enable (at speed, spools turned by at most speed x time), stops when the host stops commanding
// (the driver's dead-man zeros), that the host sees the process go away as COMM_LOST, and that bad options exit
// non-zero.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "continuum_avoidance/core/motor_driver.h"

extern char** environ;

using namespace continuum_avoidance;

namespace {

double wallNow() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

pid_t spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  return pid;
}

int waitExit(pid_t pid, double timeout) {
  const double end = wallNow() + timeout;
  int st = 0;
  while (wallNow() < end) {
    if (waitpid(pid, &st, WNOHANG) == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &st, 0);
  return -1;
}

TEST(CrDeviceSim, DriverConnectsEnablesAndTheMotorsFollow) {
  const std::string link = "/tmp/cr_device_test_" + std::to_string(getpid());
  const pid_t pid = spawn({CR_DEVICE_SIM_PATH, "--link", link, "--duration", "30", "--quiet"});
  ASSERT_GT(pid, 0);
  for (int i = 0; i < 400 && access(link.c_str(), F_OK) != 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(access(link.c_str(), F_OK), 0) << "cr_device_sim did not create " << link;

  MotorDriverOptions o = MotorDriverOptions::fromYamlFile(std::string(CA_PACKAGE_DIR) + "/config/motor_driver.yaml");
  o.serial.port = link;
  o.comm_lost_periods = 50;  // real time on a shared machine: scheduling gaps are not what this test is about
  MotorDriver drv(o);
  const double t0 = wallNow();
  auto now = [&] { return wallNow() - t0; };
  auto pollFor = [&](double seconds, const Eigen::VectorXd* v) {
    const double end = now() + seconds;
    while (now() < end) {
      drv.poll(now());
      if (v && drv.state() == DriverState::Enabled) drv.sendVelocities(*v, now(), now());
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  };
  drv.start(now());
  for (double end = now() + 5.0; now() < end && drv.state() != DriverState::Hold;) pollFor(0.01, nullptr);
  ASSERT_EQ(drv.state(), DriverState::Hold) << driverReasonName(drv.reason()) << " " << drv.lastError();

  const double t_enable = now();
  ASSERT_TRUE(drv.enable(t_enable));
  const Eigen::VectorXd v = Eigen::VectorXd::Constant(12, 3.0);  // rad/s; tau 10 ms: at speed after 0.1 s
  pollFor(0.3, &v);
  ASSERT_EQ(drv.state(), DriverState::Enabled) << driverReasonName(drv.reason());
  Eigen::VectorXd speed(12), pos(12);
  drv.motorSpeeds(speed);
  drv.motorPositions(pos);
  EXPECT_NEAR(speed.minCoeff(), 3.0, 0.01);
  EXPECT_NEAR(speed.maxCoeff(), 3.0, 0.01);
  // the spools turned: at most 3 rad/s over the time since the enable, and at speed for at least 0.2 s of the 0.3 s
  // (the enable handshake, the 10 ms lag and the age of the last state frame take the rest, in real time)
  EXPECT_GT(pos.minCoeff(), 3.0 * 0.2);
  EXPECT_LT(pos.maxCoeff(), 3.0 * (now() - t_enable) + 0.001);

  // The host stops commanding but keeps polling: the driver's dead-man sends zeros, the motors stop.
  pollFor(0.3, nullptr);
  drv.motorSpeeds(speed);
  EXPECT_LT(speed.cwiseAbs().maxCoeff(), 1e-3);

  // The process ends (SIGTERM): the host sees COMM_LOST.
  kill(pid, SIGTERM);
  EXPECT_EQ(waitExit(pid, 5.0), 0);
  for (double end = now() + 2.0; now() < end && drv.state() != DriverState::CommLost;) pollFor(0.01, nullptr);
  EXPECT_EQ(drv.state(), DriverState::CommLost);
}

TEST(CrDeviceSim, BadOptionsExitNonZero) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{CR_DEVICE_SIM_PATH, "--drop", "2"},
        std::vector<std::string>{CR_DEVICE_SIM_PATH, "--motor-error", "99:1"},
        std::vector<std::string>{CR_DEVICE_SIM_PATH, "--no-such-option", "1"},
        std::vector<std::string>{CR_DEVICE_SIM_PATH, "--robot", "/nonexistent/robot.yaml", "--duration", "1"}}) {
    const pid_t pid = spawn(args);
    ASSERT_GT(pid, 0);
    EXPECT_NE(waitExit(pid, 5.0), 0) << args[1] << " " << args[2];
  }
}

}  // namespace
