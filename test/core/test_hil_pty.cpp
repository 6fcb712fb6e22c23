// Hardware in the loop over a real pseudo-terminal: AttitudeController + MotorDriver + SerialLink (termios) on the
// host side, DeviceSimulator behind PtyDevice on the other. The loop runs in lock step on a virtual 500 Hz clock
// (every byte really crosses the kernel's pty; the harness waits for it) so the tests are deterministic and fast on
// a loaded machine. Each fault must reach its safe state within 3 control periods, say so in its status, and the
// device must receive no motion command afterwards until an explicit re-enable.
#include <gtest/gtest.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "continuum_avoidance/core/attitude_controller.h"
#include "continuum_avoidance/core/device_sim.h"
#include "continuum_avoidance/core/motor_driver.h"
#include "hil_util.h"
#include "test_util.h"

using namespace continuum_avoidance;
using protocol::MsgType;

namespace {
constexpr double T = 0.002;  // control period [s] (500 Hz)

using test::uniqueLink;
using test::waitBytes;

class Hil : public ::testing::Test {
 protected:
  void SetUp() override { build(); }
  void build(bool refuse = false) {
    drv.reset();
    pty.reset();
    sim.reset();
    so.imu_orientation_noise = 2e-4;
    so.imu_rate_noise = 2e-3;
    so.seed = 5;
    sim = std::make_unique<DeviceSimulator>(model, so);
    pty = std::make_unique<PtyDevice>(*sim, uniqueLink());
    MotorDriverOptions d = MotorDriverOptions::fromYamlFile(std::string(CA_PACKAGE_DIR) + "/config/motor_driver.yaml");
    d.serial.port = pty->linkPath();
    d.refuse_to_open = refuse;
    drv = std::make_unique<MotorDriver>(d);
    ctl = std::make_unique<AttitudeController>(
        model, AttitudeControllerOptions::fromYamlFile(std::string(CA_PACKAGE_DIR) + "/config/controller.yaml"));
    res = std::make_unique<ControllerResult>(ctl->makeResult());
    setpoint = Eigen::VectorXd::Zero(6);
    setpoint << 0.5, 0.3, 0.6, -1.2, 0.3, 2.5;
    t = 0.0;
    drv->start(t);
    pump();
  }
  const SerialLink& serial() const { return static_cast<const SerialLink&>(drv->link()); }

  /// Device step at time t, with the bytes crossing the pty in both directions.
  void pump() {
    waitBytes(pty->isOpen() ? pty->masterFd() : -1, serial().counters().bytes_sent - host_bytes_seen_);
    host_bytes_seen_ = serial().counters().bytes_sent;
    // Bytes the host has not read yet (normally none) count too: waiting for `w` alone would be satisfied by an
    // older frame still unread, and the loop would then run one frame behind from that moment on (seen under load:
    // the 3-period bounds then measured 4).
    const size_t unread = serial().isOpen() ? test::bytesAvailable(serial().fd()) : 0;
    const size_t w = pty->step(t);
    if (serial().isOpen()) waitBytes(serial().fd(), unread + w);
  }

  /// One control period: driver poll, controller step, command, device step.
  void tick() {
    t += T;
    drv->poll(t);
    if (getenv("HIL_DEBUG"))
      fprintf(stderr, "t=%.3f %s (%s) states=%lu corrupt=%lu garbage=%lu err=%s\n", t, driverStateName(drv->state()),
              driverReasonName(drv->reason()), (unsigned long)drv->counters().states,
              (unsigned long)serial().counters().corrupt_frames, (unsigned long)serial().counters().garbage_bytes,
              drv->lastError().c_str());
    if (drv->state() == DriverState::Enabled) {
      Eigen::VectorXd pos(12), speed(12);
      drv->motorPositions(pos);
      drv->motorSpeeds(speed);
      ImuSample imus[3] = {drv->imu(0), drv->imu(1), drv->imu(2)};
      last_status = ctl->step(t, setpoint, imus, pos, speed, *res);
      if (last_status == ControllerStatus::Ok)
        drv->sendVelocities(res->command, t, t);
      else if (ctl->latched())
        drv->disable(t);  // a controller fault holds the driver: re-enable needed
      else
        drv->sendVelocities(Eigen::VectorXd::Zero(12), t, t);
    }
    pump();
  }
  void ticks(int n) {
    for (int i = 0; i < n; ++i) tick();
  }
  /// The node's ~enable: the controller restarts from zero, the driver enables.
  bool enable() {
    ctl->reset();
    const bool ok = drv->enable(t);
    pump();
    return ok;
  }
  void connectAndEnable() {
    for (int i = 0; i < 5 && drv->state() != DriverState::Hold; ++i) tick();
    ASSERT_EQ(drv->state(), DriverState::Hold) << driverReasonName(drv->reason()) << " " << drv->lastError();
    ASSERT_TRUE(enable());
    tick();
    ASSERT_EQ(drv->state(), DriverState::Enabled);
  }
  /// Ticks until the driver leaves ENABLED; returns the number of control periods counted from the last good
  /// frame: for a fault injected on the device, the first tick still delivers the frame the device sent before the
  /// fault (in_flight = 1) and does not count; for a fault on the host side (in_flight = 0) every tick counts.
  int ticksUntilSafe(int in_flight = 1, int max = 20) {
    for (int i = 1; i <= max; ++i) {
      tick();
      if (drv->state() != DriverState::Enabled) return i - in_flight;
    }
    return max + 1;
  }
  /// After the safe state: one more tick for the stop already in flight, then the device sees no motion command for
  /// `n` periods and is disabled.
  void expectNoMotionFor(int n) {
    tick();
    const uint64_t moves = sim->nonzeroCommands();
    for (int i = 0; i < n; ++i) {
      tick();
      ASSERT_NE(drv->state(), DriverState::Enabled) << "tick " << i;
    }
    EXPECT_EQ(sim->nonzeroCommands(), moves) << "the device received a motion command without a re-enable";
    EXPECT_EQ(sim->targets().norm(), 0.0);
  }
  /// After a link fault has cleared: the driver reconnects into HOLD (reason Reconnected), the device receives no
  /// motion command and stays disabled for `n` periods; only an explicit enable moves the motors again.
  void expectReconnectHoldsUntilReenable(int n = 200) {
    for (int i = 0; i < 1000 && drv->state() != DriverState::Hold; ++i) tick();
    ASSERT_EQ(drv->state(), DriverState::Hold) << driverReasonName(drv->reason());
    EXPECT_EQ(drv->reason(), DriverReason::Reconnected);
    const uint64_t moves = sim->nonzeroCommands();
    for (int i = 0; i < n; ++i) {
      tick();
      ASSERT_EQ(drv->state(), DriverState::Hold) << "tick " << i << ": " << driverReasonName(drv->reason());
    }
    EXPECT_EQ(sim->nonzeroCommands(), moves) << "the device received a motion command without a re-enable";
    EXPECT_FALSE(sim->enabled());
    EXPECT_EQ(sim->targets().norm(), 0.0);
    expectReenableMoves();
  }
  /// An explicit enable resumes control: the driver is ENABLED and the device receives motion commands again.
  void expectReenableMoves() {
    const uint64_t moves = sim->nonzeroCommands();
    ASSERT_TRUE(enable()) << driverReasonName(drv->reason());
    ticks(50);
    EXPECT_EQ(drv->state(), DriverState::Enabled) << driverReasonName(drv->reason());
    EXPECT_GT(sim->nonzeroCommands(), moves);
    EXPECT_TRUE(sim->enabled());
  }
  double attitudeError() const { return test::maxSegmentAttitudeError(model, sim->configuration(), setpoint); }

  RobotModel model = test::prototype();
  DeviceSimOptions so;
  std::unique_ptr<DeviceSimulator> sim;
  std::unique_ptr<PtyDevice> pty;
  std::unique_ptr<MotorDriver> drv;
  std::unique_ptr<AttitudeController> ctl;
  std::unique_ptr<ControllerResult> res;
  Eigen::VectorXd setpoint;
  ControllerStatus last_status = ControllerStatus::FirstStep;
  double t = 0.0;
  uint64_t host_bytes_seen_ = 0;
};
}  // namespace

TEST_F(Hil, ClosedLoopStepConvergesOverThePty) {
  connectAndEnable();
  double t_conv = -1;
  const double t0 = t;
  for (int i = 0; i < 750; ++i) {
    tick();
    ASSERT_EQ(drv->state(), DriverState::Enabled) << driverReasonName(drv->reason());
    const double e = attitudeError();
    if (e < 0.01 && t_conv < 0) t_conv = t - t0;
    if (e >= 0.01) t_conv = -1;
  }
  std::cout << "[ info     ] over the pty: settled within 0.01 rad after " << t_conv << " s; states "
            << drv->counters().states << ", corrupt " << serial().counters().corrupt_frames << "\n";
  EXPECT_GT(t_conv, 0.0);
  EXPECT_LT(t_conv, 1.2);  // documented in the README
  EXPECT_EQ(drv->counters().comm_lost, 0u);
  EXPECT_EQ(serial().counters().corrupt_frames, 0u);
  EXPECT_LT(attitudeError(), 0.005);
}

TEST_F(Hil, CableCutMidMotionStopsHoldsAndNeedsReenable) {
  connectAndEnable();
  ticks(100);  // mid-motion
  ASSERT_GT(sim->motorSpeeds().cwiseAbs().maxCoeff(), 0.5);
  pty->hangup();
  const int n = ticksUntilSafe();
  EXPECT_LE(n, 3);
  EXPECT_EQ(drv->state(), DriverState::CommLost);
  EXPECT_EQ(drv->reason(), DriverReason::LinkError);
  // The device, cut off, stops on its own watchdog after 100 ms.
  const double cut = t;
  while (sim->enabled() && t < cut + 0.5) tick();
  EXPECT_TRUE(sim->watchdogTripped());
  EXPECT_LE(t - cut, 0.1 + 2 * T);
  // The cable comes back: the driver reconnects (with back-off) into HOLD and never resumes the old command.
  const uint64_t moves = sim->nonzeroCommands();
  pty->reopen();
  for (int i = 0; i < 1000 && drv->state() != DriverState::Hold; ++i) tick();
  ASSERT_EQ(drv->state(), DriverState::Hold);
  EXPECT_EQ(drv->reason(), DriverReason::Reconnected);
  ticks(100);
  EXPECT_EQ(drv->state(), DriverState::Hold);
  EXPECT_EQ(sim->nonzeroCommands(), moves);
  EXPECT_FALSE(sim->enabled());
  // An explicit re-enable resumes control from the measured state and converges.
  ASSERT_TRUE(enable());
  ticks(750);
  EXPECT_EQ(drv->state(), DriverState::Enabled);
  EXPECT_LT(attitudeError(), 0.01);
}

TEST_F(Hil, GarbageAndCorruptBytesAreNeverActedOn) {
  connectAndEnable();
  ticks(50);
  sim->faults.garbage_burst = 700;
  sim->faults.corrupt_byte_probability = 0.0005;
  ticks(50);
  sim->faults.corrupt_byte_probability = 0.0;
  ticks(600);
  EXPECT_GT(serial().counters().garbage_bytes, 0u);
  EXPECT_GT(serial().counters().corrupt_frames, 0u);
  EXPECT_EQ(drv->state(), DriverState::Enabled) << driverReasonName(drv->reason());
  EXPECT_FALSE(ctl->latched()) << controllerStatusName(ctl->latchedCause());
  EXPECT_LT(attitudeError(), 0.01);
}

TEST_F(Hil, DroppedBytesAreResyncedAndNeverActedOn) {
  connectAndEnable();
  ticks(50);
  sim->faults.drop_byte_probability = 0.0005;  // a shortened frame fails its CRC; the parser finds the next sync
  ticks(50);
  sim->faults.drop_byte_probability = 0.0;
  ticks(600);
  EXPECT_GT(serial().counters().corrupt_frames, 0u);
  EXPECT_EQ(drv->state(), DriverState::Enabled) << driverReasonName(drv->reason());
  EXPECT_FALSE(ctl->latched()) << controllerStatusName(ctl->latchedCause());
  EXPECT_LT(attitudeError(), 0.01);
}

TEST_F(Hil, EveryFrameCorruptIsCommLostWithinThreePeriods) {
  connectAndEnable();
  ticks(50);
  const uint64_t garbage = serial().counters().garbage_bytes;
  sim->faults.corrupt_byte_probability = 1.0;  // one bit flipped in every byte: not even a sync survives
  EXPECT_LE(ticksUntilSafe(), 3);
  EXPECT_EQ(drv->state(), DriverState::CommLost);
  EXPECT_EQ(drv->reason(), DriverReason::StateTimeout);
  EXPECT_GT(serial().counters().garbage_bytes, garbage + 300);
  expectNoMotionFor(200);  // the device is still listening: it got the stop and the disable
  EXPECT_FALSE(sim->enabled());
  sim->faults.corrupt_byte_probability = 0.0;  // the line is clean again: HOLD, never the old command
  expectReconnectHoldsUntilReenable();
}

TEST_F(Hil, LateRepliesAreCommLostWithinThreePeriods) {
  connectAndEnable();
  ticks(50);
  sim->faults.reply_latency = 0.02;
  EXPECT_LE(ticksUntilSafe(), 3);
  EXPECT_EQ(drv->state(), DriverState::CommLost);
  EXPECT_EQ(drv->reason(), DriverReason::StateTimeout);
  expectNoMotionFor(200);
  EXPECT_FALSE(sim->enabled());
  sim->faults.reply_latency = 0.0;  // prompt replies again: HOLD until re-enabled
  expectReconnectHoldsUntilReenable();
}

TEST_F(Hil, SilentDeviceIsCommLostWithinThreePeriods) {
  connectAndEnable();
  ticks(50);
  sim->faults.silent = true;
  EXPECT_LE(ticksUntilSafe(), 3);
  EXPECT_EQ(drv->state(), DriverState::CommLost);
  EXPECT_EQ(drv->reason(), DriverReason::StateTimeout);
  expectNoMotionFor(100);  // the silent device hears nothing: its own watchdog stops it
  EXPECT_FALSE(sim->enabled());
  EXPECT_TRUE(sim->watchdogTripped());
  sim->faults.silent = false;  // the device talks again: HOLD until re-enabled
  expectReconnectHoldsUntilReenable();
}

TEST_F(Hil, OneSilentImuStopsWithinThreePeriods) {
  connectAndEnable();
  ticks(50);
  sim->faults.silent_imu_mask = 1u << 1;
  EXPECT_LE(ticksUntilSafe(), 3);
  EXPECT_EQ(ctl->latchedCause(), ControllerStatus::ImuStale);
  EXPECT_EQ(ctl->latchedIndex(), 1);
  EXPECT_EQ(drv->state(), DriverState::Hold);
  expectNoMotionFor(200);
  // The IMU comes back, but only a re-enable moves the robot again.
  sim->faults.silent_imu_mask = 0;
  const uint64_t moves = sim->nonzeroCommands();
  ticks(100);
  EXPECT_EQ(drv->state(), DriverState::Hold);
  EXPECT_EQ(sim->nonzeroCommands(), moves) << "the device moved without a re-enable";
  EXPECT_EQ(sim->targets().norm(), 0.0);
  ASSERT_TRUE(enable());
  ticks(20);
  EXPECT_EQ(drv->state(), DriverState::Enabled);
  EXPECT_GT(sim->targets().norm(), 0.0);
  EXPECT_GT(sim->nonzeroCommands(), moves);
}

TEST_F(Hil, NanSetpointStopsAtOnce) {
  connectAndEnable();
  ticks(50);
  setpoint[2] = std::nan("");
  EXPECT_EQ(ticksUntilSafe(/*in_flight=*/0), 1);
  EXPECT_EQ(ctl->latchedCause(), ControllerStatus::SetpointInvalid);
  EXPECT_EQ(drv->state(), DriverState::Hold);
  expectNoMotionFor(100);
  setpoint[2] = 0.6;  // a good setpoint alone does not resume
  const uint64_t moves = sim->nonzeroCommands();
  ticks(100);
  EXPECT_EQ(drv->state(), DriverState::Hold);
  EXPECT_TRUE(ctl->latched());
  EXPECT_EQ(sim->nonzeroCommands(), moves) << "the device moved without a re-enable";
  EXPECT_EQ(sim->targets().norm(), 0.0);
  expectReenableMoves();
  EXPECT_FALSE(ctl->latched());
}

TEST_F(Hil, MotorErrorBitStopsAllTendonsTogether) {
  connectAndEnable();
  ticks(50);
  sim->faults.motor_error[7] = protocol::kMotorOvercurrent;
  EXPECT_LE(ticksUntilSafe(), 3);
  EXPECT_EQ(drv->state(), DriverState::Fault);
  EXPECT_EQ(drv->reason(), DriverReason::MotorError);
  EXPECT_TRUE(drv->lastSent().isZero(0.0));
  expectNoMotionFor(100);
  // The fault clears; reset goes to HOLD only; enable resumes.
  sim->faults.motor_error[7] = 0;
  ticks(50);  // the error bit has cleared on the device: the driver stays in FAULT without a reset
  EXPECT_EQ(drv->state(), DriverState::Fault);
  EXPECT_FALSE(enable()) << "enable must not leave FAULT";
  const uint64_t moves = sim->nonzeroCommands();
  ASSERT_TRUE(drv->reset(t));
  ticks(100);
  EXPECT_EQ(drv->state(), DriverState::Hold);
  EXPECT_FALSE(sim->enabled());
  EXPECT_EQ(sim->nonzeroCommands(), moves) << "the device moved after a reset without a re-enable";
  expectReenableMoves();
}

TEST_F(Hil, EStopInEachStateLatchesOnTheDevice) {
  // Idle and Connecting: test_motor_driver (fake link); Refused: ReplayInterlockNeverTouchesThePort.
  for (int which = 0; which < 4; ++which) {  // Hold, Enabled, CommLost (silent device), Fault
    build();
    for (int i = 0; i < 5 && drv->state() != DriverState::Hold; ++i) tick();
    ASSERT_EQ(drv->state(), DriverState::Hold);
    if (which >= 1) {
      ASSERT_TRUE(enable());
      ticks(50);
    }
    if (which == 2) {
      sim->faults.silent = true;
      ticksUntilSafe();
      ASSERT_EQ(drv->state(), DriverState::CommLost);
    }
    if (which == 3) {
      sim->faults.motor_error[0] = protocol::kMotorDriverFault;
      ticksUntilSafe();
      ASSERT_EQ(drv->state(), DriverState::Fault);
      sim->faults.motor_error[0] = 0;
    }
    const uint64_t moves = sim->nonzeroCommands();
    drv->estop(t);
    EXPECT_EQ(drv->state(), DriverState::EStop) << "case " << which;  // the host side at once
    if (which != 2) {
      // A listening device latches the e-stop (targets zero) within 3 control periods of the request.
      pump();
      int n = 0;
      while (!sim->estopLatched() && n < 20) {
        tick();
        ++n;
      }
      EXPECT_LE(n, 3) << "case " << which;
      EXPECT_TRUE(sim->estopLatched()) << "case " << which;
      EXPECT_EQ(sim->targets().norm(), 0.0) << "case " << which;
    }
    sim->faults.silent = false;  // the device can hear again: the repeated e-stop reaches it
    for (int i = 0; i < 300; ++i) {
      tick();
      ASSERT_EQ(drv->state(), DriverState::EStop) << "case " << which << ", tick " << i;
    }
    EXPECT_TRUE(sim->estopLatched()) << "case " << which;
    EXPECT_FALSE(enable()) << "case " << which << ": enable must not leave ESTOP";
    ticks(10);
    EXPECT_EQ(sim->nonzeroCommands(), moves) << "case " << which << ": motion while e-stopped";
    EXPECT_EQ(sim->targets().norm(), 0.0) << "case " << which;
    ASSERT_TRUE(drv->reset(t));
    for (int i = 0; i < 100; ++i) tick();
    EXPECT_EQ(drv->state(), DriverState::Hold) << "case " << which << ": " << driverReasonName(drv->reason());
    EXPECT_FALSE(sim->estopLatched()) << "case " << which;
    EXPECT_FALSE(sim->enabled()) << "case " << which;
    EXPECT_EQ(sim->nonzeroCommands(), moves) << "case " << which << ": reset alone resumed motion";
    expectReenableMoves();
  }
}

TEST_F(Hil, ReplayInterlockNeverTouchesThePort) {
  build(/*refuse=*/true);
  EXPECT_EQ(drv->state(), DriverState::Refused);  // from start(), before any control period
  EXPECT_EQ(drv->reason(), DriverReason::ReplayInterlock);
  ticks(100);
  EXPECT_EQ(drv->state(), DriverState::Refused);
  EXPECT_FALSE(drv->enable(t));
  // E-stop in the refused state: latched on the host (the port stays closed), reset returns to REFUSED, not HOLD.
  drv->estop(t);
  EXPECT_EQ(drv->state(), DriverState::EStop);
  ticks(10);
  EXPECT_EQ(drv->state(), DriverState::EStop);
  ASSERT_TRUE(drv->reset(t));
  ticks(10);
  EXPECT_EQ(drv->state(), DriverState::Refused);
  EXPECT_FALSE(drv->enable(t));
  EXPECT_EQ(pty->bytesReceived(), 0u);
  EXPECT_EQ(serial().counters().opens, 0u);
  EXPECT_EQ(sim->nonzeroCommands(), 0u);
}

TEST_F(Hil, CleanShutdownStopsAndCloses) {
  connectAndEnable();
  ticks(100);
  drv->shutdown(t);
  pump();
  EXPECT_EQ(drv->state(), DriverState::Shutdown);
  EXPECT_FALSE(serial().isOpen());
  EXPECT_FALSE(sim->enabled());
  EXPECT_EQ(sim->lastCommand().type, MsgType::Disable);
  EXPECT_EQ(sim->targets().norm(), 0.0);
  EXPECT_EQ(drv->reason(), DriverReason::ShutdownRequested);
  // Nothing moves afterwards: polls and commands after the shutdown neither reopen the port nor reach the device.
  const uint64_t opens = serial().counters().opens, sent = serial().counters().bytes_sent;
  for (int i = 0; i < 100; ++i) {
    t += T;
    drv->poll(t);
    drv->sendVelocities(res->command, t, t);
    pty->step(t);
  }
  EXPECT_EQ(drv->state(), DriverState::Shutdown);
  EXPECT_FALSE(enable());
  EXPECT_EQ(serial().counters().opens, opens);
  EXPECT_EQ(serial().counters().bytes_sent, sent);
  EXPECT_FALSE(sim->enabled());
  EXPECT_EQ(sim->targets().norm(), 0.0);
}
