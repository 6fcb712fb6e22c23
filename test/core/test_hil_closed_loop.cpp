// The whole closed loop over a real pseudo-terminal on the lab experiment (config/scenarios/lab_box_circle.yaml):
//
//   Tracker (the scenario's dt, 100 Hz) -> configuration setpoint -> SetpointInterpolator (first-order hold +
//   velocity feed-forward) -> AttitudeController (500 Hz) -> MotorDriver -> SerialLink (termios) -> pty ->
//   PtyDevice/DeviceSimulator (motor lag, tendons -> configuration, IMUs with noise) -> state frames -> MotorDriver
//   -> IMU samples -> controller, and configurationFromImus(IMUs) -> the tracker's MEASURED configuration.
//
// Virtual time in lock step (as test_hil_pty.cpp: every byte crosses the kernel's pty, the harness waits for it).
// The device's TRUE configuration (DeviceSimulator::configuration(), never seen by the host) is checked at every
// control period by the independent exact-tube checker (exact_checker.h) and its tip against the target.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>

#include "continuum_avoidance/core/attitude_controller.h"
#include "continuum_avoidance/core/device_sim.h"
#include "continuum_avoidance/core/motor_driver.h"
#include "continuum_avoidance/core/scenario.h"
#include "continuum_avoidance/core/setpoint_interpolator.h"
#include "continuum_avoidance/core/tendon_map.h"
#include "continuum_avoidance/core/tracker.h"
#include "exact_checker.h"
#include "hil_util.h"

using namespace continuum_avoidance;

namespace {
constexpr double T = 0.002;        // control period [s] (500 Hz)
constexpr double kLeadIn = 1.0;    // settling time before the lap, on the lap's first target [s] (README)
constexpr double kStepTime = 0.8;  // documented convergence time of a setpoint step to 1 mm at the tip [s] (README)

std::string pkg(const std::string& rel) { return std::string(CA_PACKAGE_DIR) + "/" + rel; }

Eigen::Vector3d tipOf(const RobotModel& m, KinematicsData& d, const Eigen::VectorXd& q) {
  forwardKinematics(m, d, q, false);
  return frameAt(m, d, m.totalLength()).p;
}

/// Host side (driver + controller + interpolator) and device side (simulator on a pty) in lock step.
class ClosedLoop : public ::testing::Test {
 protected:
  void SetUp() override {
    sc = loadScenarioFile(pkg("config/scenarios/lab_box_circle.yaml"));
    model = sc.robot.get();
    DeviceSimOptions so;
    so.imu_orientation_noise = 2e-4;  // as test_hil_pty.cpp
    so.imu_rate_noise = 2e-3;
    so.seed = 11;
    sim = std::make_unique<DeviceSimulator>(*model, so);
    sim->setConfiguration(sc.initial_configuration);
    pty = std::make_unique<PtyDevice>(*sim, test::uniqueLink());
    MotorDriverOptions d = MotorDriverOptions::fromYamlFile(pkg("config/motor_driver.yaml"));
    d.serial.port = pty->linkPath();
    drv = std::make_unique<MotorDriver>(d);
    ctl = std::make_unique<AttitudeController>(*model,
                                               AttitudeControllerOptions::fromYamlFile(pkg("config/controller.yaml")));
    res = std::make_unique<ControllerResult>(ctl->makeResult());
    interp = std::make_unique<SetpointInterpolator>(model->numSegments());
    kin = std::make_unique<KinematicsData>(*model);
    sp = ff = Eigen::VectorXd::Zero(2 * model->numSegments());
    pos = speed = Eigen::VectorXd::Zero(model->numTendons());
    drv->start(t);
    pump();
  }
  const SerialLink& serial() const { return static_cast<const SerialLink&>(drv->link()); }
  void pump() {
    test::waitBytes(pty->masterFd(), serial().counters().bytes_sent - host_bytes_seen_);
    host_bytes_seen_ = serial().counters().bytes_sent;
    const size_t unread = serial().isOpen() ? test::bytesAvailable(serial().fd()) : 0;  // see test_hil_pty.cpp
    const size_t w = pty->step(t);
    if (serial().isOpen()) test::waitBytes(serial().fd(), unread + w);
  }
  /// The measured configuration from the IMUs of the last state frame.
  bool measured(Eigen::VectorXd& q) const {
    ImuSample imus[3] = {drv->imu(0), drv->imu(1), drv->imu(2)};
    return configurationFromImus(*model, imus, q);
  }
  /// One control period; `before_control` runs after the driver's poll (the tracker's slot).
  template <class F>
  void tick(F before_control) {
    t += T;
    drv->poll(t);
    before_control();
    if (drv->state() == DriverState::Enabled) {
      drv->motorPositions(pos);
      drv->motorSpeeds(speed);
      ImuSample imus[3] = {drv->imu(0), drv->imu(1), drv->imu(2)};
      if (!interp->evaluate(t, sp, ff)) ADD_FAILURE() << "no setpoint";
      if (!feed_forward) ff.setZero();
      last_status = ctl->step(t, sp, ff, imus, pos, speed, *res);
      if (last_status == ControllerStatus::Ok)
        drv->sendVelocities(res->command, t, t);
      else if (ctl->latched())
        drv->disable(t);
      else
        drv->sendVelocities(Eigen::VectorXd::Zero(model->numTendons()), t, t);
    }
    pump();
  }
  void tick() {
    tick([] {});
  }
  void connectAndEnable() {
    for (int i = 0; i < 5 && drv->state() != DriverState::Hold; ++i) tick();
    ASSERT_EQ(drv->state(), DriverState::Hold) << driverReasonName(drv->reason()) << " " << drv->lastError();
    ctl->reset();
    ASSERT_TRUE(drv->enable(t));
    pump();
    tick();  // the controller's FirstStep (zero command)
    ASSERT_EQ(last_status, ControllerStatus::FirstStep);
    ASSERT_EQ(drv->state(), DriverState::Enabled);
  }

  Scenario sc;
  const RobotModel* model = nullptr;
  std::unique_ptr<DeviceSimulator> sim;
  std::unique_ptr<PtyDevice> pty;
  std::unique_ptr<MotorDriver> drv;
  std::unique_ptr<AttitudeController> ctl;
  std::unique_ptr<ControllerResult> res;
  std::unique_ptr<SetpointInterpolator> interp;
  std::unique_ptr<KinematicsData> kin;
  Eigen::VectorXd sp, ff, pos, speed;
  ControllerStatus last_status = ControllerStatus::FirstStep;
  bool feed_forward = true;
  double t = 0.0;
  uint64_t host_bytes_seen_ = 0;
};

}  // namespace

TEST_F(ClosedLoop, LabBoxCircleStaysClearAndTracksWithinTwoMillimetres) {
  ASSERT_EQ(sc.trajectory_type, "circle");
  const double dt = sc.tracker.dt;
  const int per = static_cast<int>(std::lround(dt / T));
  ASSERT_NEAR(per * T, dt, 1e-12) << "the scenario's dt must be a multiple of the control period";
  // Virtual time: the tracker's wall-clock budget per step (max_time, 2 ms) would make the result depend on the
  // machine's speed (under ASan it truncated the solves: 2.2 mm RMS). It is lifted here; the evaluation cap stays.
  // The tracker's real-time behaviour is the tracker's own tests' and benchmark's business.
  TrackerOptions topt = sc.tracker;
  topt.max_time = 1.0;
  Tracker tracker(*model, topt);
  const int lead = static_cast<int>(std::lround(kLeadIn / dt));
  const int steps = lead + static_cast<int>(sc.targets.size());
  Eigen::VectorXd q_meas = sc.initial_configuration;
  Eigen::VectorXd q_enc = q_meas, dl(model->numTendons());
  const TendonMap tendons(*model);
  const double spool = ctl->options().spool_radius;

  interp->set(t, sc.initial_configuration, t);  // hold the start until the tracker's first setpoint
  connectAndEnable();
  Eigen::VectorXd q_true_prev = sim->configuration();
  double check_wall = 0;
  const auto wall0 = std::chrono::steady_clock::now();

  double sum_e2 = 0, max_e = 0, sum_c2 = 0, worst_clear = HUGE_VAL, worst_meas = 0, worst_enc = 0;
  int n_e = 0, clear_violations = 0, not_tracking = 0;
  Eigen::Vector3d pending_target = Eigen::Vector3d::Constant(std::nan(""));
  Eigen::Vector3d pending_setpoint_tip = pending_target;
  for (int k = 0; k < steps; ++k) {
    const Eigen::Vector3d target = sc.targets[std::max(0, k - lead)];
    for (int i = 0; i < per; ++i) {
      tick([&] {
        if (i != 0) return;
        // The tracker's step at its own rate, from the MEASURED configuration (IMUs); the result is to be in
        // place one tracker period later.
        ASSERT_TRUE(measured(q_meas));
        tracker.reset(q_meas);
        const StepResult r = tracker.step(target, sc.scene.obstacles, t + dt);
        ASSERT_NE(r.status, TrackStatus::INVALID_INPUT) << r.message;
        if (k >= lead && r.status != TrackStatus::TRACKING) ++not_tracking;
        interp->set(t, r.q, t + dt);
        pending_setpoint_tip = r.tip;
      });
      ASSERT_EQ(drv->state(), DriverState::Enabled) << driverReasonName(drv->reason()) << " at t=" << t;
      ASSERT_EQ(last_status, ControllerStatus::Ok) << controllerStatusName(last_status) << " at t=" << t;
      // The device's TRUE body, every control period, by the independent exact checker.
      const auto c0 = std::chrono::steady_clock::now();
      const double c = test::exactMinClearance(*model, sim->configuration(), sc.scene.obstacles, t);
      check_wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
      worst_clear = std::min(worst_clear, c);
      if (c < sc.tracker.safety_margin) ++clear_violations;
      // The host's measured configuration (from the state frame the device sent one period ago) against the truth
      // of that time: the IMU noise only.
      if (measured(q_meas)) worst_meas = std::max(worst_meas, test::maxSegmentAttitudeError(*model, q_meas, q_true_prev));
      drv->motorPositions(pos);
      dl = -spool * pos;
      tendons.actuatorToJoint(dl, q_enc);
      worst_enc = std::max(worst_enc, test::maxSegmentAttitudeError(*model, q_enc, q_true_prev));
      q_true_prev = sim->configuration();
    }
    // The end of tracker step k: its target was to be in place now. The lap's error, after the lead-in.
    pending_target = target;
    if (k >= lead) {
      const Eigen::Vector3d tip = tipOf(*model, *kin, sim->configuration());
      const double e = (tip - pending_target).norm();
      sum_e2 += e * e;
      sum_c2 += (tip - pending_setpoint_tip).squaredNorm();
      max_e = std::max(max_e, e);
      ++n_e;
    }
  }
  const double rms = std::sqrt(sum_e2 / n_e), rms_ctl = std::sqrt(sum_c2 / n_e);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::cout << "[ info     ] lab_box_circle over the pty: lap of " << n_e << " steps after a " << kLeadIn
            << " s lead-in: tip RMS error " << rms * 1e3 << " mm (max " << max_e * 1e3
            << " mm; true tip vs the tracker's setpoint tip: RMS " << rms_ctl * 1e3 << " mm); min exact clearance "
            << worst_clear * 1e3 << " mm; tracker steps not TRACKING on the lap " << not_tracking
            << "; measured vs true configuration, worst segment attitude: IMUs " << worst_meas
            << " rad, encoders " << worst_enc << " rad; speed-limited steps " << ctl->counters().speed_limited
            << ", saturated motor-steps " << ctl->counters().command_saturated << ", corrupt frames "
            << serial().counters().corrupt_frames << "; wall time " << wall << " s (of which the exact checker "
            << check_wall << " s) for " << steps * dt << " s of virtual time\n";
  RecordProperty("tip_rms_mm", std::to_string(rms * 1e3));
  RecordProperty("min_exact_clearance_mm", std::to_string(worst_clear * 1e3));
  EXPECT_EQ(clear_violations, 0) << "the true body came within the safety margin; worst " << worst_clear;
  EXPECT_GT(worst_clear, sc.tracker.safety_margin);
  EXPECT_LE(rms, 0.002);
  EXPECT_EQ(drv->counters().comm_lost, 0u);
  EXPECT_EQ(ctl->counters().latches, 0u);
  // The measured configuration the tracker sees is the device's, within the IMU noise.
  EXPECT_LT(worst_meas, 0.002);
  EXPECT_LT(worst_enc, 0.002);
}

TEST_F(ClosedLoop, FeedForwardRemovesTheAttitudeLoopLag) {
  // A ramp fed like the tracker feeds it (a new setpoint every 10 ms, to be in place 10 ms later), followed once
  // with the interpolator's feed-forward and once without it. Without it the lag is about |rate| / Kp_a; the lap's
  // figure above comes from the feed-forward (and this shows that the lap's bound can fail).
  const Eigen::VectorXd q0 = sc.initial_configuration;
  interp->set(t, q0, t);
  connectAndEnable();
  for (int i = 0; i < 250; ++i) tick();
  const double rate = 0.3;  // [rad/s] on every segment's theta
  double worst[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    feed_forward = pass == 0;
    const double t0 = t;
    Eigen::VectorXd q = q0;
    for (int i = 0; i < 500; ++i) {  // up for 0.5 s, down for 0.5 s
      tick([&] {
        if (i % 5 != 0) return;
        const double s = t + 0.01 - t0;
        for (int k = 0; k < 3; ++k) q[2 * k] = q0[2 * k] + rate * (s <= 0.5 ? s : 1.0 - s);
        interp->set(t, q, t + 0.01);
      });
      if ((i > 100 && i < 240) || (i > 350 && i < 490))  // away from the turns
        worst[pass] = std::max(worst[pass], test::maxSegmentAttitudeError(*model, sim->configuration(), sp));
    }
    for (int i = 0; i < 250; ++i) tick();
  }
  std::cout << "[ info     ] ramp of " << rate << " rad/s: worst attitude lag with feed-forward " << worst[0]
            << " rad, without " << worst[1] << " rad (rate / Kp_a = " << rate / ctl->options().attitude_kp
            << " rad)\n";
  EXPECT_GT(worst[1], 0.5 * rate / ctl->options().attitude_kp);
  EXPECT_LT(worst[0], 0.2 * worst[1]);
}

TEST_F(ClosedLoop, SetpointStepConvergesWithinTheDocumentedTime) {
  // From the lab's start configuration to the tracker's solution for the lap's first target (a step of the tip of
  // several cm), without the tracker: tip error below 1 mm, and staying there, within kStepTime.
  Eigen::VectorXd q_goal(6);
  q_goal << 0.55, 0.4, 0.5, -0.3, 0.45, 0.2;
  interp->set(t, sc.initial_configuration, t);
  connectAndEnable();
  for (int i = 0; i < 25; ++i) tick();
  const Eigen::Vector3d goal_tip = tipOf(*model, *kin, q_goal);
  const double step_size = (tipOf(*model, *kin, sim->configuration()) - goal_tip).norm();
  interp->set(t, q_goal, t);  // a step (no ramp, no feed-forward)
  const double t0 = t;
  double t_conv = -1, final_err = 0;
  for (int i = 0; i < 1000; ++i) {
    tick();
    ASSERT_EQ(last_status, ControllerStatus::Ok);
    final_err = (tipOf(*model, *kin, sim->configuration()) - goal_tip).norm();
    if (final_err < 1e-3 && t_conv < 0) t_conv = t - t0;
    if (final_err >= 1e-3) t_conv = -1;
  }
  std::cout << "[ info     ] setpoint step of " << step_size * 1e3 << " mm at the tip: within 1 mm after " << t_conv
            << " s (final error " << final_err * 1e3 << " mm)\n";
  EXPECT_GT(step_size, 0.05);
  EXPECT_GT(t_conv, 0.0) << "never settled within 1 mm";
  EXPECT_LE(t_conv, kStepTime);
}
