#include "continuum_avoidance/core/attitude_controller.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/core/yaml_util.h"

namespace continuum_avoidance {

Eigen::Vector3d rotationVector(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in;
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // shortest rotation
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec() / std::max(q.w(), 1e-300);  // first order: 2 vec / w
  return q.vec() * (2.0 * std::atan2(s, q.w()) / s);
}

Eigen::Vector3d quaternionError(const Eigen::Quaterniond& q_desired, const Eigen::Quaterniond& q_measured) {
  // q_m^-1 = conj(q_m) / |q_m|^2; the rotation vector does not depend on the quaternion's scale.
  return rotationVector(q_desired * q_measured.conjugate());
}

bool configurationFromImus(const RobotModel& model, const ImuSample* imus, Eigen::Ref<Eigen::VectorXd> q) {
  const int n = model.numSegments();
  if (q.size() != 2 * n) return false;
  for (int k = 0; k < n; ++k)
    if (!imus[k].q.coeffs().allFinite() || imus[k].q.norm() < 1e-6) return false;
  Eigen::Quaterniond prev(model.base().R);
  for (int k = 0; k < n; ++k) {
    const Eigen::Quaterniond cur = imus[k].q.normalized();
    const Eigen::Vector3d r = rotationVector(prev.conjugate() * cur);  // PCC: (-v, u, 0)
    const double u = r.y(), v = -r.x();
    q[2 * k] = std::hypot(u, v);
    q[2 * k + 1] = q[2 * k] > 0 ? std::atan2(v, u) : 0.0;
    prev = cur;
  }
  return true;
}

const char* controllerStatusName(ControllerStatus s) {
  switch (s) {
    case ControllerStatus::Ok: return "OK";
    case ControllerStatus::FirstStep: return "FIRST_STEP";
    case ControllerStatus::DtNonPositive: return "DT_NON_POSITIVE";
    case ControllerStatus::DtTooLarge: return "DT_TOO_LARGE";
    case ControllerStatus::SetpointInvalid: return "SETPOINT_INVALID";
    case ControllerStatus::ImuInvalid: return "IMU_INVALID";
    case ControllerStatus::ImuStale: return "IMU_STALE";
    case ControllerStatus::MotorStateInvalid: return "MOTOR_STATE_INVALID";
    case ControllerStatus::Latched: return "LATCHED";
  }
  return "UNKNOWN";
}

ControllerResult::ControllerResult(int n, int m)
    : command(Eigen::VectorXd::Zero(m)),
      desired_speed(Eigen::VectorXd::Zero(m)),
      tendon_velocity(Eigen::VectorXd::Zero(m)),
      uv_rate(Eigen::VectorXd::Zero(2 * n)),
      measured_q(Eigen::VectorXd::Zero(2 * n)),
      attitude_error(Eigen::Matrix3Xd::Zero(3, n)),
      rate_reference(Eigen::Matrix3Xd::Zero(3, n)),
      measured_rate(Eigen::Matrix3Xd::Zero(3, n)) {}

// ---------------------------------------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------------------------------------
namespace {
struct Field {
  const char* section;
  const char* key;
  double AttitudeControllerOptions::*member;
  bool allow_zero;
};
const Field kFields[] = {
    {"attitude", "kp", &AttitudeControllerOptions::attitude_kp, false},
    {"attitude", "max_rate", &AttitudeControllerOptions::max_attitude_rate, false},
    {"rate", "kp", &AttitudeControllerOptions::rate_kp, true},
    {"rate", "ki", &AttitudeControllerOptions::rate_ki, true},
    {"rate", "integral_limit", &AttitudeControllerOptions::rate_integral_limit, true},
    {"rate", "max_uv_rate", &AttitudeControllerOptions::max_uv_rate, false},
    {"motor", "spool_radius", &AttitudeControllerOptions::spool_radius, false},
    {"motor", "max_speed", &AttitudeControllerOptions::max_motor_speed, false},
    {"motor", "max_accel", &AttitudeControllerOptions::max_motor_accel, false},
    {"motor", "kp", &AttitudeControllerOptions::motor_kp, true},
    {"motor", "ki", &AttitudeControllerOptions::motor_ki, true},
    {"motor", "kd", &AttitudeControllerOptions::motor_kd, true},
    {"motor", "derivative_filter", &AttitudeControllerOptions::motor_derivative_filter, false},
    {"motor", "integral_limit", &AttitudeControllerOptions::motor_integral_limit, true},
    {"motor", "max_command", &AttitudeControllerOptions::max_command, false},
    {"motor", "max_command_rate", &AttitudeControllerOptions::max_command_rate, false},
    {"pretension", "take_up", &AttitudeControllerOptions::pretension, true},
    {"pretension", "gain", &AttitudeControllerOptions::pretension_gain, true},
    {"pretension", "max_speed", &AttitudeControllerOptions::max_pretension_speed, true},
    {"guards", "imu_timeout", &AttitudeControllerOptions::imu_timeout, false},
    {"guards", "max_dt", &AttitudeControllerOptions::max_dt, false},
    {"guards", "quaternion_norm_tolerance", &AttitudeControllerOptions::quaternion_norm_tolerance, false},
    {"guards", "max_imu_rate", &AttitudeControllerOptions::max_imu_rate, false},
};
}  // namespace

void AttitudeControllerOptions::validate(ProblemList& pr) const {
  for (const Field& f : kFields) {
    const double v = this->*f.member;
    const std::string key = std::string(f.section) + "." + f.key;
    if (!std::isfinite(v)) pr.add(key, "must be finite");
    else if (f.allow_zero ? v < 0 : v <= 0)
      pr.add(key, std::string("must be ") + (f.allow_zero ? ">= 0" : "> 0") + " (got " + std::to_string(v) + ")");
  }
  if (std::isfinite(quaternion_norm_tolerance) && quaternion_norm_tolerance >= 1.0)
    pr.add("guards.quaternion_norm_tolerance", "must be < 1 (a zero quaternion must be rejected)");
  if (std::isfinite(max_command) && std::isfinite(max_motor_speed) && max_command < max_motor_speed)
    pr.add("motor.max_command", "must be >= motor.max_speed (the loop could not reach its own reference)");
  if (std::isfinite(imu_timeout) && std::isfinite(max_dt) && imu_timeout > max_dt)
    pr.add("guards.imu_timeout", "must be <= guards.max_dt");
}

AttitudeControllerOptions AttitudeControllerOptions::fromYaml(const YAML::Node& root, const std::string& source) {
  ProblemList pr;
  AttitudeControllerOptions o;
  const char* sections[] = {"attitude", "rate", "motor", "pretension", "guards"};
  yaml_util::checkKnownKeys(root, {sections, sections + 5}, "", pr);
  for (const char* sec : sections) {
    std::vector<std::string> keys;
    for (const Field& f : kFields)
      if (std::string(f.section) == sec) keys.push_back(f.key);
    const YAML::Node s = root[sec];
    if (!s.IsDefined() || s.IsNull()) {
      pr.add(sec, "missing");
      continue;
    }
    if (!s.IsMap()) {
      pr.add(sec, "must be a map");
      continue;
    }
    yaml_util::checkKnownKeys(s, keys, sec, pr);
  }
  for (const Field& f : kFields) {
    const YAML::Node s = root[f.section];
    if (!s.IsDefined() || !s.IsMap()) continue;
    if (auto v = yaml_util::getDouble(s, f.key, f.section, pr)) o.*f.member = *v;
  }
  if (pr.empty()) o.validate(pr);
  pr.throwIfAny(source);
  return o;
}

AttitudeControllerOptions AttitudeControllerOptions::fromYamlFile(const std::string& path) {
  return fromYaml(yaml_util::loadFile(path), path);
}

// ---------------------------------------------------------------------------------------------------------------
// SpeedPid
// ---------------------------------------------------------------------------------------------------------------
double SpeedPid::update(const SpeedPidGains& g, double ref, double meas, double dt, bool& saturated) {
  const double e = ref - meas;
  if (has_meas_) {
    const double alpha = dt / (g.derivative_filter + dt);
    deriv_ += alpha * (-(meas - prev_meas_) / dt - deriv_);  // on the measurement: no kick on reference steps
  }
  prev_meas_ = meas;
  has_meas_ = true;
  const double u_raw = ref + g.kp * e + integral_ + g.kd * deriv_;
  double u = std::max(-g.max_output, std::min(g.max_output, u_raw));
  const double du = g.max_output_rate * dt;
  u = std::max(u_ - du, std::min(u_ + du, u));
  saturated = u != u_raw;
  // Conditional integration: while a limit is active, integrate only an error that pulls u back inside.
  if (!saturated || e * (u_raw - u) < 0.0) {
    integral_ = std::max(-g.integral_limit, std::min(g.integral_limit, integral_ + g.ki * dt * e));
  }
  u_ = u;
  return u;
}

// ---------------------------------------------------------------------------------------------------------------
// Controller
// ---------------------------------------------------------------------------------------------------------------
Eigen::VectorXd AttitudeController::motorIntegral() const {
  Eigen::VectorXd v(m_);
  for (int i = 0; i < m_; ++i) v[i] = pid_[i].integral();
  return v;
}

AttitudeController::AttitudeController(const RobotModel& model, const AttitudeControllerOptions& options)
    : model_(model), opt_(options), tendons_(model), n_(model.numSegments()), m_(model.numTendons()) {
  ProblemList pr;
  opt_.validate(pr);
  pr.throwIfAny("attitude controller options");
  const Eigen::MatrixXd& A = tendons_.uvMatrix();
  for (int k = 0; k < n_; ++k) {
    const int i0 = model.firstTendon(k), mk = model.firstTendon(k + 1) - i0;
    const Eigen::MatrixXd B = A.block(i0, 2 * k, mk, 2);
    null_proj_.push_back(Eigen::MatrixXd::Identity(mk, mk) - B * (B.transpose() * B).inverse() * B.transpose());
  }
  imu_.assign(n_, ImuSample());
  R_world_.assign(n_ + 1, Eigen::Matrix3d::Identity());
  rate_i_ = Eigen::Matrix2Xd::Zero(2, n_);
  pid_.assign(m_, SpeedPid());
  gains_ = opt_.motorGains();
  prev_des_ = Eigen::VectorXd::Zero(m_);
  uv_m_ = Eigen::VectorXd::Zero(2 * n_);
  l_enc_ = l_geo_ = tautness_ = ldot_ = Eigen::VectorXd::Zero(m_);
  zero_ff_ = Eigen::VectorXd::Zero(2 * n_);
}

void AttitudeController::reset() {
  has_prev_ = false;
  latched_ = false;
  cause_ = ControllerStatus::Ok;
  cause_index_ = -1;
  rate_i_.setZero();
  for (SpeedPid& p : pid_) p.reset();
  prev_des_.setZero();
  for (ImuSample& s : imu_) s = ImuSample();
}

ControllerStatus AttitudeController::fail(ControllerStatus s, int index, ControllerResult& out) {
  out.command.setZero();
  out.desired_speed.setZero();
  out.tendon_velocity.setZero();
  out.uv_rate.setZero();
  out.bad_index = index;
  if (s != ControllerStatus::DtNonPositive && s != ControllerStatus::FirstStep && s != ControllerStatus::Latched) {
    latched_ = true;
    cause_ = s;
    cause_index_ = index;
    ++counters_.latches;
  }
  // No state is touched: the bad input never reaches an integrator, and reset() (the only way out of a latch)
  // clears everything so that the next run ramps from zero.
  out.status = s;
  return s;
}

ControllerStatus AttitudeController::validateImus(double now, const ImuSample* imus, int& bad) {
  const double tol = opt_.quaternion_norm_tolerance;
  for (int k = 0; k < n_; ++k) {
    const ImuSample& s = imus[k];
    bad = k;
    if (s.stamp >= 0 && std::isfinite(s.stamp)) {
      if (s.stamp > imu_[k].stamp) {
        const double qn = s.q.norm();
        if (!s.q.coeffs().allFinite() || !s.angular_velocity.allFinite() || !(qn >= 1.0 - tol && qn <= 1.0 + tol) ||
            s.angular_velocity.norm() > opt_.max_imu_rate || s.stamp > now + opt_.imu_timeout)
          return ControllerStatus::ImuInvalid;
        imu_[k] = s;
        imu_[k].q.normalize();
      } else if (s.stamp < imu_[k].stamp) {
        ++counters_.imu_out_of_order;  // ignored: the last accepted sample stays in use while it is fresh
      }
    } else if (!(s.stamp < 0)) {
      return ControllerStatus::ImuInvalid;  // NaN stamp
    }
    // Stale at imu_timeout (1e-9 s of slack for the rounding of sums of periods).
    if (imu_[k].stamp < 0 || now - imu_[k].stamp >= opt_.imu_timeout - 1e-9) return ControllerStatus::ImuStale;
  }
  bad = -1;
  return ControllerStatus::Ok;
}

ControllerStatus AttitudeController::step(double now, const Eigen::Ref<const Eigen::VectorXd>& setpoint,
                                          const ImuSample* imus,
                                          const Eigen::Ref<const Eigen::VectorXd>& motor_position,
                                          const Eigen::Ref<const Eigen::VectorXd>& motor_speed,
                                          ControllerResult& out) {
  return step(now, setpoint, zero_ff_, imus, motor_position, motor_speed, out);
}

ControllerStatus AttitudeController::step(double now, const Eigen::Ref<const Eigen::VectorXd>& setpoint,
                                          const Eigen::Ref<const Eigen::VectorXd>& setpoint_uv_rate,
                                          const ImuSample* imus,
                                          const Eigen::Ref<const Eigen::VectorXd>& motor_position,
                                          const Eigen::Ref<const Eigen::VectorXd>& motor_speed,
                                          ControllerResult& out) {
  ++counters_.steps;
  out.bad_index = -1;
  out.speed_limited = false;
  out.saturated_motors = 0;
  if (latched_) {
    fail(ControllerStatus::Latched, cause_index_, out);
    return out.status;
  }
  // --- time -----------------------------------------------------------------------------------------------
  const double dt = has_prev_ ? now - prev_time_ : 0.0;
  out.dt = dt;
  if (!std::isfinite(now) || (has_prev_ && !(dt > 0.0))) {
    ++counters_.dt_non_positive;
    if (std::isfinite(now) && has_prev_ && dt < 0.0) has_prev_ = false;  // a backward jump restarts the timing
    return fail(ControllerStatus::DtNonPositive, -1, out);
  }
  if (has_prev_ && dt > opt_.max_dt) return fail(ControllerStatus::DtTooLarge, -1, out);
  // --- inputs ---------------------------------------------------------------------------------------------
  if (setpoint.size() != 2 * n_ || !setpoint.allFinite() || setpoint_uv_rate.size() != 2 * n_ ||
      !setpoint_uv_rate.allFinite())
    return fail(ControllerStatus::SetpointInvalid, -1, out);
  if (motor_position.size() != m_ || motor_speed.size() != m_ || !motor_position.allFinite() ||
      !motor_speed.allFinite()) {
    int bad = -1;
    for (int i = 0; i < std::min<int>(m_, std::min(motor_position.size(), motor_speed.size())) && bad < 0; ++i)
      if (!std::isfinite(motor_position[i]) || !std::isfinite(motor_speed[i])) bad = i;
    return fail(ControllerStatus::MotorStateInvalid, bad, out);
  }
  int bad = -1;
  const ControllerStatus imu_status = validateImus(now, imus, bad);
  if (imu_status != ControllerStatus::Ok) return fail(imu_status, bad, out);
  const bool first = !has_prev_;
  has_prev_ = true;
  prev_time_ = now;
  if (first) return fail(ControllerStatus::FirstStep, -1, out);

  // --- attitude and rate loops, per segment ------------------------------------------------------------------
  R_world_[0] = model_.base().R;
  for (int k = 0; k < n_; ++k) R_world_[k + 1] = imu_[k].q.toRotationMatrix();
  Frame T;
  Eigen::Vector3d dp[2], w[2];
  for (int k = 0; k < n_; ++k) {
    const SegmentParams& seg = model_.segment(k);
    // Desired relative attitude from the setpoint (PCC map), theta limited to [0, theta_max].
    double ud = setpoint[2 * k] * std::cos(setpoint[2 * k + 1]);
    double vd = setpoint[2 * k] * std::sin(setpoint[2 * k + 1]);
    const double thd = std::hypot(ud, vd);
    const bool clamped = thd > seg.theta_max;
    if (clamped) {
      ud *= seg.theta_max / thd;
      vd *= seg.theta_max / thd;
      ++counters_.setpoint_clamped;
    }
    segmentLocalFrame(seg.length, 1.0, ud, vd, T, dp, w);
    const Eigen::Quaterniond qd(T.R);
    // Feed-forward: the desired end disk's angular velocity (relative to its base) of the setpoint's motion.
    const Eigen::Vector3d omega_ff =
        clamped ? Eigen::Vector3d::Zero()
                : Eigen::Vector3d(w[0] * setpoint_uv_rate[2 * k] + w[1] * setpoint_uv_rate[2 * k + 1]);
    // Measured relative attitude and rate from the IMUs of segments k-1 (or the base) and k.
    const Eigen::Matrix3d Rm = R_world_[k].transpose() * R_world_[k + 1];
    const Eigen::Quaterniond qm(Rm);
    const Eigen::Vector3d r = rotationVector(qm);  // PCC: r = (-v, u, 0); a measured twist r_z is ignored
    const double um = r.y(), vm = -r.x();
    uv_m_[2 * k] = um;
    uv_m_[2 * k + 1] = vm;
    out.measured_q[2 * k] = std::hypot(um, vm);
    out.measured_q[2 * k + 1] = out.measured_q[2 * k] > 0 ? std::atan2(vm, um) : 0.0;
    const Eigen::Vector3d w_prox = k == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(R_world_[k] * imu_[k - 1].angular_velocity);
    const Eigen::Vector3d w_rel = R_world_[k].transpose() * (R_world_[k + 1] * imu_[k].angular_velocity - w_prox);
    out.measured_rate.col(k) = w_rel;
    // Attitude loop (P).
    const Eigen::Vector3d e = quaternionError(qd, qm);
    out.attitude_error.col(k) = e;
    Eigen::Vector3d omega_ref = opt_.attitude_kp * e + omega_ff;
    const double on = omega_ref.norm();
    if (on > opt_.max_attitude_rate) omega_ref *= opt_.max_attitude_rate / on;
    out.rate_reference.col(k) = omega_ref;
    // Rate loop (PI) in the segment's actuated (u, v) subspace: W = [dR/du, dR/dv] at the measured pose.
    segmentLocalFrame(seg.length, 1.0, um, vm, T, dp, w);
    Eigen::Matrix<double, 3, 2> W;
    W.col(0) = w[0];
    W.col(1) = w[1];
    const Eigen::Matrix2d WtW = W.transpose() * W;
    const Eigen::Matrix<double, 2, 3> Wp = WtW.inverse() * W.transpose();  // full rank for theta < 2 pi
    const Eigen::Vector2d ff = Wp * omega_ref;
    const Eigen::Vector2d ew = Wp * (omega_ref - w_rel);
    Eigen::Vector2d cmd = ff + opt_.rate_kp * ew + rate_i_.col(k);
    const double cn = cmd.norm();
    const bool sat = cn > opt_.max_uv_rate;
    if (sat) cmd *= opt_.max_uv_rate / cn;
    // Anti-windup: integrate only while the output is unsaturated or the error would reduce it.
    if (!sat || ew.dot(cmd) < 0.0) {
      Eigen::Vector2d I = rate_i_.col(k) + opt_.rate_ki * dt * ew;
      const double In = I.norm();
      if (In > opt_.rate_integral_limit) I *= opt_.rate_integral_limit / In;
      rate_i_.col(k) = I;
    }
    out.uv_rate.segment<2>(2 * k) = cmd;
  }

  // --- tendons: A uvdot + the tautness loop in each segment's own-tendon null space ---------------------------
  const Eigen::MatrixXd& A = tendons_.uvMatrix();
  ldot_.noalias() = A * out.uv_rate;
  l_enc_ = -opt_.spool_radius * motor_position;
  l_geo_.noalias() = A * uv_m_;
  tautness_ = l_enc_ - l_geo_;
  tautness_.array() += opt_.pretension;  // want l_enc = l_geo - pretension in the null space
  for (int k = 0; k < n_; ++k) {
    const int i0 = model_.firstTendon(k), mk = model_.firstTendon(k + 1) - i0;
    for (int i = 0; i < mk; ++i) {
      const double c = -opt_.pretension_gain * null_proj_[k].row(i).dot(tautness_.segment(i0, mk));
      ldot_[i0 + i] += std::max(-opt_.max_pretension_speed, std::min(opt_.max_pretension_speed, c));
    }
  }
  out.tendon_velocity = ldot_;

  // --- motor speed references: spool radius, speed and acceleration limits (all motors scaled together) -------
  out.desired_speed = -ldot_ / opt_.spool_radius;
  const double vmax = out.desired_speed.cwiseAbs().maxCoeff();
  if (vmax > opt_.max_motor_speed) {
    out.desired_speed *= opt_.max_motor_speed / vmax;
    out.speed_limited = true;
  }
  const double dmax = (out.desired_speed - prev_des_).cwiseAbs().maxCoeff();
  if (dmax > opt_.max_motor_accel * dt) {
    out.desired_speed = prev_des_ + (out.desired_speed - prev_des_) * (opt_.max_motor_accel * dt / dmax);
    out.speed_limited = true;
  }
  if (out.speed_limited) ++counters_.speed_limited;
  prev_des_ = out.desired_speed;

  // --- motor speed loop (PID with feed-forward), output saturation and rate limit, anti-windup ---------------
  for (int i = 0; i < m_; ++i) {
    bool sat = false;
    out.command[i] = pid_[i].update(gains_, out.desired_speed[i], motor_speed[i], dt, sat);
    if (sat) ++out.saturated_motors;
  }
  counters_.command_saturated += out.saturated_motors;
  ++counters_.ok_steps;
  out.status = ControllerStatus::Ok;
  return out.status;
}

}  // namespace continuum_avoidance
