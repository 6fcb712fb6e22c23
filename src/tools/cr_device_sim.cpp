// cr_device_sim: plays the prototype's motor/IMU microcontroller on a pseudo-terminal, in real time, with no ROS.
//
//   cr_device_sim [--link /tmp/cr_device] [--robot config/robot.yaml] [--duration S] [--latency S] [--drop P]
//                 [--corrupt P] [--imu-noise RAD] [--gyro-noise RAD_S] [--gyro-bias X,Y,Z] [--silent-imu K]
//                 [--motor-error I:BITS] [--tau S] [--seed N] [--quiet]
//
// Point the driver's serial.port at the link path. At run time: SIGUSR1 toggles silence (a cut cable that does not
// hang up), SIGUSR2 hangs up and re-creates the pty 1 s later (a pulled and re-plugged USB cable), SIGINT/SIGTERM exit.
#include <poll.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>

#include "continuum_avoidance/core/device_sim.h"
#include "continuum_avoidance/core/errors.h"

using namespace continuum_avoidance;

namespace {
volatile sig_atomic_t g_stop = 0, g_toggle_silent = 0, g_hangup = 0;
void onSignal(int s) {
  if (s == SIGUSR1) g_toggle_silent = 1;
  else if (s == SIGUSR2) g_hangup = 1;
  else g_stop = 1;
}
double now() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
int usage(const char* msg) {
  std::cerr << "cr_device_sim: " << msg << "\n"
            << "usage: cr_device_sim [--link PATH] [--robot FILE] [--duration S] [--latency S] [--drop P] [--corrupt P]\n"
               "                     [--imu-noise RAD] [--gyro-noise RAD/S] [--gyro-bias X,Y,Z] [--silent-imu K]\n"
               "                     [--motor-error I:BITS] [--tau S] [--seed N] [--quiet]\n";
  return 2;
}
bool parseDouble(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end && *end == '\0' && std::isfinite(out);
}
}  // namespace

int main(int argc, char** argv) {
  std::string link = "/tmp/cr_device", robot = std::string(CA_PACKAGE_DIR) + "/config/robot.yaml";
  double duration = 0.0;
  bool quiet = false;
  DeviceSimOptions so;
  DeviceFaults faults;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto val = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    double d = 0;
    if (a == "--quiet") { quiet = true; continue; }
    const char* v = val();
    if (!v) return usage(("missing value for " + a).c_str());
    if (a == "--link") link = v;
    else if (a == "--robot") robot = v;
    else if (a == "--duration" && parseDouble(v, d) && d >= 0) duration = d;
    else if (a == "--latency" && parseDouble(v, d) && d >= 0) faults.reply_latency = d;
    else if (a == "--drop" && parseDouble(v, d) && d >= 0 && d <= 1) faults.drop_byte_probability = d;
    else if (a == "--corrupt" && parseDouble(v, d) && d >= 0 && d <= 1) faults.corrupt_byte_probability = d;
    else if (a == "--imu-noise" && parseDouble(v, d) && d >= 0) so.imu_orientation_noise = d;
    else if (a == "--gyro-noise" && parseDouble(v, d) && d >= 0) so.imu_rate_noise = d;
    else if (a == "--tau" && parseDouble(v, d) && d > 0) so.motor_time_constant = d;
    else if (a == "--seed" && parseDouble(v, d) && d >= 0) so.seed = static_cast<uint32_t>(d);
    else if (a == "--silent-imu" && parseDouble(v, d) && d >= 0 && d < 32) faults.silent_imu_mask |= 1u << int(d);
    else if (a == "--gyro-bias") {
      double x, y, z;
      if (std::sscanf(v, "%lf,%lf,%lf", &x, &y, &z) != 3) return usage("--gyro-bias wants X,Y,Z [rad/s]");
      so.imu_rate_bias = Eigen::Vector3d(x, y, z);
    } else if (a == "--motor-error") {
      int m, bits;
      if (std::sscanf(v, "%d:%i", &m, &bits) != 2 || m < 0 || m >= protocol::kMaxMotors)
        return usage("--motor-error wants MOTOR:BITS, e.g. 3:0x1");
      faults.motor_error[m] = static_cast<uint16_t>(bits);
    } else {
      return usage(("bad option or value: " + a + " " + v).c_str());
    }
  }
  try {
    const RobotModel model = RobotModel::fromYamlFile(robot);
    DeviceSimulator sim(model, so);
    sim.faults = faults;
    PtyDevice pty(sim, link);
    struct sigaction sa {};
    sa.sa_handler = onSignal;
    for (int s : {SIGINT, SIGTERM, SIGUSR1, SIGUSR2}) sigaction(s, &sa, nullptr);
    std::cout << "cr_device_sim: " << model.numTendons() << " motors, " << model.numSegments() << " IMUs on "
              << pty.slavePath() << " (link " << link << ")" << std::endl;
    const double t0 = now();
    double reopen_at = -1, last_report = t0;
    while (!g_stop && (duration <= 0 || now() - t0 < duration)) {
      if (g_toggle_silent) {
        g_toggle_silent = 0;
        sim.faults.silent = !sim.faults.silent;
        std::cout << "cr_device_sim: " << (sim.faults.silent ? "silent (cable cut)" : "talking again") << std::endl;
      }
      if (g_hangup) {
        g_hangup = 0;
        pty.hangup();
        reopen_at = now() + 1.0;
        std::cout << "cr_device_sim: hung up; back in 1 s" << std::endl;
      }
      if (reopen_at > 0 && now() >= reopen_at) {
        pty.reopen();
        reopen_at = -1;
        std::cout << "cr_device_sim: back on " << pty.slavePath() << std::endl;
      }
      // Wake on host bytes (to reply at once) or every 0.5 ms for the physics and periodic states.
      if (pty.isOpen()) {
        pollfd p{pty.masterFd(), POLLIN, 0};
        poll(&p, 1, 0);
        if (!(p.revents & POLLIN)) {
          timespec ts{0, 500000};
          nanosleep(&ts, nullptr);
        }
      } else {
        usleep(1000);
      }
      const double t = now() - t0;
      pty.step(t);
      if (!quiet && now() - last_report > 5.0) {
        last_report = now();
        std::cout << "cr_device_sim: t=" << t << " s enabled=" << sim.enabled() << " estop=" << sim.estopLatched()
                  << " frames=" << sim.framesReceived() << " states=" << sim.statesSent() << std::endl;
      }
    }
    std::cout << "cr_device_sim: exiting (frames received " << sim.framesReceived() << ", states sent "
              << sim.statesSent() << ")" << std::endl;
  } catch (const ConfigError& e) {
    std::cerr << "cr_device_sim: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "cr_device_sim: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
