// Motor driver safety state machine on the in-memory FakeLink: connect, hold, enable, comm loss and back-off,
// reconnect hold, stale and NaN commands, motor error bits, e-stop in every state, replay interlock, shutdown.
#include <gtest/gtest.h>

#include "continuum_avoidance/core/motor_driver.h"
#include "continuum_avoidance/core/yaml_util.h"

using namespace continuum_avoidance;
using protocol::MsgType;

namespace {
constexpr double T = 0.002;

class DriverTest : public ::testing::Test {
 protected:
  void SetUp() override {
    opt.serial.port = "/dev/null";
    auto l = std::make_unique<FakeLink>();
    link = l.get();
    drv = std::make_unique<MotorDriver>(opt, std::move(l));
  }
  protocol::DeviceState state(uint8_t flags = 0) {
    protocol::DeviceState s;
    s.motor_count = 12;
    s.imu_count = 3;
    s.flags = flags;
    s.echo_seq = echo;
    for (int k = 0; k < 3; ++k) {
      s.imus[k].flags = protocol::kImuValid;
      s.imus[k].counter = imu_counter;
    }
    return s;
  }
  /// One period: the device answers (unless `silent`) with its flags, echoing the last command, then the driver polls.
  DriverState tick(bool silent = false) {
    t += T;
    if (!link->sent.empty()) echo = link->sent.back().seq;
    ++imu_counter;
    if (!silent && link->isOpen()) link->pushState(state(dev_flags | (device_enabled() ? protocol::kDevEnabled : 0)));
    return drv->poll(t);
  }
  /// The device is enabled if the last enable/disable/estop it saw was an enable.
  bool device_enabled() const {
    for (auto it = link->sent.rbegin(); it != link->sent.rend(); ++it) {
      if (it->type == MsgType::Enable) return true;
      if (it->type == MsgType::Disable || it->type == MsgType::EStop) return false;
    }
    return false;
  }
  void connect() {
    drv->start(t);
    ASSERT_EQ(drv->state(), DriverState::Connecting);
    ASSERT_EQ(tick(), DriverState::Hold);
  }
  void enable() {
    ASSERT_TRUE(drv->enable(t));
    ASSERT_EQ(tick(), DriverState::Enabled);
  }
  Eigen::VectorXd vel(double v = 1.0) { return Eigen::VectorXd::Constant(12, v); }
  /// True if the device was told to stop: the last velocity sent is zero and nothing non-zero followed.
  bool lastVelocityZero() const {
    for (auto it = link->sent.rbegin(); it != link->sent.rend(); ++it)
      if (it->type == MsgType::Velocity) {
        for (int i = 0; i < it->count; ++i)
          if (it->velocity[i] != 0.0) return false;
        return true;
      }
    return true;
  }
  size_t nonzeroSince(size_t from) const {
    size_t n = 0;
    for (size_t i = from; i < link->sent.size(); ++i)
      if (link->sent[i].type == MsgType::Velocity)
        for (int j = 0; j < link->sent[i].count; ++j) n += link->sent[i].velocity[j] != 0.0;
    return n;
  }

  MotorDriverOptions opt;
  FakeLink* link = nullptr;
  std::unique_ptr<MotorDriver> drv;
  double t = 100.0;
  uint8_t echo = 0, imu_counter = 0, dev_flags = 0;
};
}  // namespace

TEST_F(DriverTest, ShippedConfigLoads) {
  const MotorDriverOptions o = MotorDriverOptions::fromYamlFile(std::string(CA_PACKAGE_DIR) + "/config/motor_driver.yaml");
  EXPECT_EQ(o.transport, "serial");
  EXPECT_EQ(o.motor_count, 12);
  EXPECT_EQ(o.comm_lost_periods, 3);
  EXPECT_FALSE(o.refuse_to_open);
}

TEST_F(DriverTest, LoaderNamesEveryBadKey) {
  const std::string text = R"(
transport: serial
serial: {port: "", baud: 12345}
motor_count: 40
imu_count: 3
counts_per_rev: 4096
state_period: -0.002
comm_lost_periods: 3
command_timeout: 0.02
max_speed: 50
connect_timeout: 0.5
heartbeat_period: 0.2
reconnect_initial: 0.05
reconnect_max: 1.0
typo_key: 1
)";
  try {
    MotorDriverOptions::fromYaml(yaml_util::loadString(text, "drv.yaml"), "drv.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("typo_key"), std::string::npos) << w;
  }
  MotorDriverOptions o;
  o.serial.port = "";
  o.serial.baud = 12345;
  o.motor_count = 40;
  o.state_period = -0.002;
  o.heartbeat_period = 0.2;
  ProblemList pr;
  o.validate(pr);
  std::string all;
  for (const std::string& s : pr.items()) all += s + "\n";
  for (const char* key : {"serial.port", "serial.baud", "motor_count", "state_period", "heartbeat_period"})
    EXPECT_NE(all.find(key), std::string::npos) << key << " not reported in\n" << all;
}

TEST_F(DriverTest, ConnectHoldsAndNeedsAnExplicitEnable) {
  connect();
  EXPECT_EQ(link->sent.front().type, MsgType::Disable) << "the first frame on a new link is a disable";
  EXPECT_EQ(drv->sendVelocities(vel(), t, t), CommandResult::NotEnabled);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(tick(), DriverState::Hold);
  EXPECT_EQ(nonzeroSince(0), 0u);
  enable();
  EXPECT_EQ(drv->sendVelocities(vel(2.0), t, t), CommandResult::Sent);
  EXPECT_EQ(link->sent.back().velocity[0], 2.0);
}

TEST_F(DriverTest, CommandStampedBeforeEnableIsNeverForwarded) {
  connect();
  const double old_stamp = t;
  tick();
  enable();
  EXPECT_EQ(drv->sendVelocities(vel(), old_stamp, t), CommandResult::Stale);
  EXPECT_EQ(drv->sendVelocities(vel(), std::nan(""), t), CommandResult::Stale);
  EXPECT_EQ(nonzeroSince(0), 0u);
}

TEST_F(DriverTest, NanCommandIsRejectedAndZerosSent) {
  connect();
  enable();
  drv->sendVelocities(vel(), t, t);
  Eigen::VectorXd v = vel();
  v[4] = std::nan("");
  EXPECT_EQ(drv->sendVelocities(v, t, t), CommandResult::NonFinite);
  EXPECT_TRUE(lastVelocityZero());
  EXPECT_EQ(drv->sendVelocities(Eigen::VectorXd::Ones(5), t, t), CommandResult::BadSize);
  EXPECT_EQ(drv->counters().commands_rejected, 2u);
}

TEST_F(DriverTest, CommandsAreSaturatedAndCounted) {
  connect();
  enable();
  EXPECT_EQ(drv->sendVelocities(vel(1e3), t, t), CommandResult::Sent);
  EXPECT_DOUBLE_EQ(link->sent.back().velocity[0], opt.max_speed);
  EXPECT_EQ(drv->counters().commands_saturated, 1u);
}

TEST_F(DriverTest, HostDeadManSendsZerosWhenCommandsStop) {
  connect();
  enable();
  drv->sendVelocities(vel(), t, t);
  int ticks = 0;
  while (!lastVelocityZero() && ticks < 100) tick(), ++ticks;
  EXPECT_EQ(ticks, static_cast<int>(std::ceil(opt.command_timeout / T)) + 1);
  EXPECT_EQ(drv->state(), DriverState::Enabled);
  EXPECT_EQ(drv->counters().command_timeouts, 1u);
}

TEST_F(DriverTest, CommLostAfterThreeMissingStatePeriodsThenBackoffAndHoldAfterReconnect) {
  connect();
  enable();
  drv->sendVelocities(vel(), t, t);
  const size_t mark = link->sent.size();
  int ticks = 0;
  while (tick(true) == DriverState::Enabled && ticks < 10) ++ticks;
  EXPECT_EQ(ticks + 1, 3) << "COMM_LOST on the third period without a state frame";
  EXPECT_EQ(drv->state(), DriverState::CommLost);
  EXPECT_EQ(drv->reason(), DriverReason::StateTimeout);
  EXPECT_FALSE(link->isOpen());
  EXPECT_TRUE(lastVelocityZero());
  EXPECT_EQ(nonzeroSince(mark), 0u);
  // Reconnect attempts back off: the open fails, and the delays double up to the cap.
  link->fail_open = true;
  std::vector<double> attempts;
  uint64_t calls = link->open_calls;
  for (int i = 0; i < 2000; ++i) {
    tick(true);
    if (link->open_calls != calls) attempts.push_back(t), calls = link->open_calls;
  }
  ASSERT_GE(attempts.size(), 4u);
  for (size_t i = 2; i < attempts.size(); ++i) {
    const double d1 = attempts[i - 1] - attempts[i - 2], d2 = attempts[i] - attempts[i - 1];
    EXPECT_TRUE(d2 >= std::min(2 * d1, opt.reconnect_max) - 2 * T) << d1 << " then " << d2;
    EXPECT_LE(d2, opt.reconnect_max + 2 * T);
  }
  EXPECT_EQ(drv->state(), DriverState::CommLost);
  // The device comes back: HOLD, never the old command; enable() is needed.
  link->fail_open = false;
  for (int i = 0; i < 600 && drv->state() != DriverState::Hold; ++i) tick();
  EXPECT_EQ(drv->state(), DriverState::Hold);
  EXPECT_EQ(drv->reason(), DriverReason::Reconnected);
  EXPECT_EQ(nonzeroSince(mark), 0u);
  EXPECT_EQ(drv->sendVelocities(vel(), t, t), CommandResult::NotEnabled);
  EXPECT_GE(drv->counters().reconnects, 1u);
}

TEST_F(DriverTest, LinkErrorIsCommLostAtOnce) {
  connect();
  enable();
  link->lose_next = true;
  EXPECT_EQ(tick(), DriverState::CommLost);
  EXPECT_EQ(drv->reason(), DriverReason::LinkError);
}

TEST_F(DriverTest, MotorErrorBitStopsAllTendonsAndLatches) {
  connect();
  enable();
  drv->sendVelocities(vel(), t, t);
  const size_t mark = link->sent.size();
  protocol::DeviceState s = state(protocol::kDevEnabled);
  s.motors[5].status = protocol::kMotorOvercurrent;
  link->pushState(s);
  t += T;
  EXPECT_EQ(drv->poll(t), DriverState::Fault);
  EXPECT_EQ(drv->reason(), DriverReason::MotorError);
  EXPECT_TRUE(lastVelocityZero());
  ASSERT_GE(link->sent.size(), mark + 2);
  EXPECT_EQ(link->sent[mark].type, MsgType::Velocity);
  EXPECT_EQ(link->sent[mark].count, 12) << "every motor in one frame";
  EXPECT_EQ(link->sent[mark + 1].type, MsgType::Disable);
  EXPECT_EQ(drv->sendVelocities(vel(), t, t), CommandResult::NotEnabled);
  EXPECT_FALSE(drv->enable(t));
  // Reset clears the latch into HOLD (once the device no longer reports the bit), never into ENABLED.
  EXPECT_TRUE(drv->reset(t));
  EXPECT_EQ(link->sent.back().type, MsgType::ClearFaults);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(tick(), DriverState::Hold);
  EXPECT_EQ(nonzeroSince(mark), 0u);
  EXPECT_TRUE(drv->enable(t));
}

TEST_F(DriverTest, DeviceThatDisablesItselfDropsToHold) {
  connect();
  enable();
  drv->sendVelocities(vel(), t, t);
  // The device's watchdog trips: its states stop saying enabled (the echo has caught up with the enable).
  t += T;
  echo = link->sent.back().seq;
  link->pushState(state(protocol::kDevWatchdogTripped));
  EXPECT_EQ(drv->poll(t), DriverState::Hold);
  EXPECT_EQ(drv->reason(), DriverReason::DeviceDisabled);
}

TEST_F(DriverTest, EStopLatchesInEveryStateAndResetNeverResumes) {
  // Idle (before start), Connecting, Hold, Enabled, CommLost, Fault.
  for (int which = 0; which < 6; ++which) {
    SetUp();
    t = 100.0;
    if (which >= 1) drv->start(t);
    if (which >= 2) {
      ASSERT_EQ(tick(), DriverState::Hold);
    }
    if (which >= 3) enable(), drv->sendVelocities(vel(), t, t);
    if (which == 4)
      while (tick(true) != DriverState::CommLost) {
      }
    if (which == 5) {
      dev_flags = 0;
      protocol::DeviceState s = state(protocol::kDevEnabled);
      s.motors[0].status = protocol::kMotorDriverFault;
      link->pushState(s);
      t += T;
      ASSERT_EQ(drv->poll(t), DriverState::Fault);
    }
    const size_t mark = link->sent.size();
    drv->estop(t);
    EXPECT_EQ(drv->state(), DriverState::EStop) << "case " << which;
    if (link->isOpen()) {
      EXPECT_EQ(link->sent.back().type, MsgType::EStop) << "case " << which;
    }
    for (int i = 0; i < 30; ++i) EXPECT_EQ(tick(), DriverState::EStop) << "case " << which;
    EXPECT_EQ(drv->sendVelocities(vel(), t, t), CommandResult::NotEnabled);
    EXPECT_FALSE(drv->enable(t));
    EXPECT_TRUE(drv->reset(t));
    EXPECT_NE(drv->state(), DriverState::Enabled);
    for (int i = 0; i < 300; ++i) EXPECT_NE(tick(), DriverState::Enabled) << "case " << which;
    EXPECT_EQ(nonzeroSince(mark), 0u) << "case " << which;
  }
}

TEST_F(DriverTest, DeviceEStopButtonLatchesOnTheHost) {
  connect();
  enable();
  dev_flags = protocol::kDevEStopLatched;
  EXPECT_EQ(tick(), DriverState::EStop);
}

TEST_F(DriverTest, ReplayInterlockNeverOpensThePort) {
  opt.refuse_to_open = true;
  SetUp();
  drv->start(t);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(tick(), DriverState::Refused);
  EXPECT_EQ(link->open_calls, 0u);
  EXPECT_EQ(drv->reason(), DriverReason::ReplayInterlock);
  EXPECT_FALSE(drv->enable(t));
  EXPECT_TRUE(link->sent.empty());
}

TEST_F(DriverTest, ShutdownSendsStopAndDisableThenCloses) {
  connect();
  enable();
  drv->sendVelocities(vel(), t, t);
  drv->shutdown(t);
  EXPECT_EQ(drv->state(), DriverState::Shutdown);
  ASSERT_GE(link->sent.size(), 2u);
  EXPECT_EQ(link->sent[link->sent.size() - 2].type, MsgType::Velocity);
  EXPECT_TRUE(lastVelocityZero());
  EXPECT_EQ(link->sent.back().type, MsgType::Disable);
  EXPECT_FALSE(link->isOpen());
  EXPECT_EQ(tick(), DriverState::Shutdown);
  EXPECT_FALSE(link->isOpen());
}

TEST_F(DriverTest, WrongDeviceShapeIsRejected) {
  drv->start(t);
  protocol::DeviceState s = state();
  s.motor_count = 8;
  link->pushState(s);
  t += T;
  EXPECT_EQ(drv->poll(t), DriverState::CommLost);
  EXPECT_EQ(drv->reason(), DriverReason::BadDeviceState);
}

TEST_F(DriverTest, SilentImuKeepsItsOldStamp) {
  connect();
  const double first = drv->imu(1).stamp;
  EXPECT_GT(first, 0.0);
  // The device stops incrementing IMU 1's counter: its stamp stays, the others advance.
  ++imu_counter;
  protocol::DeviceState s = state();
  s.imus[1].counter = drv->deviceState().imus[1].counter;
  link->pushState(s);
  t += T;
  drv->poll(t);
  EXPECT_EQ(drv->imu(1).stamp, first);
  EXPECT_EQ(drv->imu(0).stamp, t);
}
