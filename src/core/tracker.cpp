#include "continuum_avoidance/core/tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "continuum_avoidance/core/piece_motion.h"
#include "continuum_avoidance/core/tendon_map.h"

namespace continuum_avoidance {

const char* trackStatusName(TrackStatus s) {
  switch (s) {
    case TrackStatus::TRACKING: return "TRACKING";
    case TrackStatus::BLOCKED: return "BLOCKED";
    case TrackStatus::UNREACHABLE: return "UNREACHABLE";
    case TrackStatus::LIMITED: return "LIMITED";
    case TrackStatus::RECOVERING: return "RECOVERING";
    case TrackStatus::HOLD: return "HOLD";
    case TrackStatus::INVALID_INPUT: return "INVALID_INPUT";
  }
  return "UNKNOWN";
}

void TrackerOptions::validate() const {
  std::vector<std::string> bad;
  auto pos = [&](double v, const char* name) {
    if (!std::isfinite(v) || v <= 0.0) bad.push_back(std::string(name) + " must be > 0 (got " + std::to_string(v) + ")");
  };
  auto nonneg = [&](double v, const char* name) {
    if (!std::isfinite(v) || v < 0.0) bad.push_back(std::string(name) + " must be >= 0 (got " + std::to_string(v) + ")");
  };
  pos(dt, "dt");
  nonneg(safety_margin, "safety_margin");
  pos(max_step, "max_step");
  pos(max_tip_speed, "max_tip_speed");
  pos(tracking_tolerance, "tracking_tolerance");
  nonneg(regularization, "regularization");
  pos(max_time, "max_time");
  nonneg(tendon_stroke, "tendon_stroke");
  nonneg(candidate_cutoff, "candidate_cutoff");
  if (max_evaluations < 1) bad.push_back("max_evaluations must be >= 1");
  if (max_resolves < 0) bad.push_back("max_resolves must be >= 0");
  if (distance.pieces_per_segment < 1) bad.push_back("distance.pieces_per_segment must be >= 1");
  if (!bad.empty()) {
    std::string msg = "invalid tracker options:";
    for (const auto& b : bad) msg += "\n  " + b;
    throw std::invalid_argument(msg);
  }
}

namespace {

using Clock = std::chrono::steady_clock;

/// Length scale of the NLP [m]: objective and clearance constraints are expressed in units of it, so that the
/// solver's tolerances and quasi-Newton model see numbers of order one.
constexpr double kScale = 0.01;
/// Length scale of the objective [m]: about the tip displacement per radian, so that the objective's Hessian in
/// (u, v) is of order one and SLSQP's identity start for its quasi-Newton model is close to it.
constexpr double kObjectiveScale = 0.3;
/// Extra clearance [m] the NLP asks for beyond the margin, so that a solution at the solver's feasibility
/// tolerance still passes the post-check, which uses the margin itself.
constexpr double kMarginBuffer = 2e-6;
/// Tolerance [m] by which a pair that starts inside its (grown) margin may end below its start distance.
constexpr double kSoftTol = 1e-8;
/// [m] subtracted from a lower bound carried from the start (GJK's value exceeds the hull distance by up to its
/// tolerance; lower bounds are carried over several steps).
constexpr double kBoundSlack = 1e-7;
/// Region mode, tip outside the region: it is brought in toward the region shrunk by this much [m] on every side.
constexpr double kRegionInset = 1e-3;
/// Weight of the clearance deficit (pairs starting inside their grown margin) relative to the task objective.
constexpr double kRecoveryWeight = 100.0;
/// Weight of the task objective during a recovery (start inside the plain safety margin): clearance first.
constexpr double kRecoveryTaskWeight = 1e-6;
/// Region mode: weight of the configuration change, in scaled units per rad^2.
constexpr double kRegionConfigWeight = 1e-2;

/// Cheap per-step validation of obstacles (the full one runs when they are parsed or received).
std::string quickObstacleCheck(const std::vector<Obstacle>& obstacles, double t) {
  for (const Obstacle& o : obstacles) {
    if (o.parts.empty()) return "obstacle '" + o.name + "' has no parts";
    const Frame F = o.poseAt(t);
    if (!F.p.allFinite() || !F.R.allFinite()) return "obstacle '" + o.name + "' has a non-finite pose at t";
    if (!o.velocityAt(t).allFinite()) return "obstacle '" + o.name + "' has a non-finite velocity";
    for (const ConvexPart& p : o.parts) {
      bool ok = std::isfinite(p.bounding_radius) && p.bounding_radius > 0.0 && p.pose.p.allFinite() && p.pose.R.allFinite();
      switch (p.type) {
        case ShapeType::Sphere: ok = ok && std::isfinite(p.radius) && p.radius > 0; break;
        case ShapeType::Box: ok = ok && p.size.allFinite() && (p.size.array() > 0).all(); break;
        case ShapeType::Cylinder:
        case ShapeType::Capsule:
          ok = ok && std::isfinite(p.radius) && p.radius > 0 && std::isfinite(p.height) && p.height > 0;
          break;
        case ShapeType::Convex:
          ok = ok && p.vertices.size() >= 4;
          for (const auto& v : p.vertices) ok = ok && v.allFinite();
          break;
      }
      if (!ok) return "obstacle '" + o.name + "' has an invalid part (non-finite or non-positive size)";
    }
  }
  return "";
}

/// Squared distance from p to an axis-aligned box and its gradient direction (p - closest point).
double boxDistance(const Region& r, const Eigen::Vector3d& p, Eigen::Vector3d& diff) {
  const Eigen::Vector3d lo = r.center - 0.5 * r.size, hi = r.center + 0.5 * r.size;
  diff = p - p.cwiseMax(lo).cwiseMin(hi);
  return diff.norm();
}

/// True if two obstacle lists have the same geometry at their times (same parts, sizes and world poses).
bool sameGeometry(const std::vector<Obstacle>& a, double ta, const std::vector<Obstacle>& b, double tb) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    const Obstacle &x = a[i], &y = b[i];
    if (x.parts.size() != y.parts.size()) return false;
    const Frame fx = x.poseAt(ta), fy = y.poseAt(tb);
    if (fx.p != fy.p || fx.R != fy.R) return false;
    for (size_t k = 0; k < x.parts.size(); ++k) {
      const ConvexPart &p = x.parts[k], &q = y.parts[k];
      if (p.type != q.type || p.radius != q.radius || p.size != q.size || p.height != q.height ||
          p.pose.p != q.pose.p || p.pose.R != q.pose.R || p.vertices != q.vertices ||
          p.bounding_radius != q.bounding_radius)
        return false;
    }
  }
  return true;
}

/// Upper bound [m] on how far obstacle `o` moves during [t, t + dt] (translation only: orientations are fixed), from
/// its motion model; the grown margin is the safety margin plus this. |v(t)| dt is not a bound when the speed changes
/// within the period (a waypoint leg starting, an oscillation accelerating toward the body).
double motionOverPeriod(const Obstacle& o, double t, double dt) {
  const MotionModel& m = o.motion;
  switch (m.type) {
    case MotionModel::Type::None: return 0.0;
    case MotionModel::Type::Linear: return m.velocity.norm() * dt;
    case MotionModel::Type::Oscillate: {
      // |A| max over x in [0, w dt] of |sin(a + x) - sin(a)|: at x = w dt or where cos(a + x) = 0.
      const double w = 2.0 * M_PI * m.frequency, a = w * t + m.phase, span = std::abs(w) * dt;
      if (span >= 2.0 * M_PI) return 2.0 * m.amplitude.norm();
      const double s = w >= 0.0 ? 1.0 : -1.0;  // x runs from a toward a + s span
      double best = std::abs(std::sin(a + s * span) - std::sin(a));
      const double k0 = std::ceil((s > 0 ? a : a - span) / M_PI - 0.5);
      for (double k = k0; k <= k0 + 3.0; k += 1.0) {
        const double xk = M_PI * (k + 0.5);
        if (xk >= std::min(a, a + s * span) && xk <= std::max(a, a + s * span))
          best = std::max(best, std::abs(std::sin(xk) - std::sin(a)));
      }
      return m.amplitude.norm() * std::min(2.0, best) * (1.0 + 1e-12);
    }
    case MotionModel::Type::Waypoints: {
      // Piecewise linear: |p(s) - p(t)| is convex on each leg, so its maximum is at t + dt or a waypoint inside.
      const Eigen::Vector3d p0 = m.positionAt(o.pose.p, t);
      double best = (m.positionAt(o.pose.p, t + dt) - p0).norm();
      for (double tk : m.times)
        if (tk > t && tk < t + dt) best = std::max(best, (m.positionAt(o.pose.p, tk) - p0).norm());
      return best * (1.0 + 1e-12);
    }
  }
  return o.velocityAt(t).norm() * dt;
}

/// The tracker's distance evaluator culls at the candidate cutoff beyond the margin: a culled pair reports a lower
/// bound above it, which is all the tracker needs (it is neither a candidate nor a violation).
DistanceOptions trackerDistanceOptions(const TrackerOptions& o) {
  o.validate();  // before any member is built from the options
  DistanceOptions d = o.distance;
  d.broad_phase_cutoff = std::min(d.broad_phase_cutoff, o.safety_margin + o.candidate_cutoff + 0.005);
  return d;
}

}  // namespace

struct Tracker::Impl {
  /// One clearance constraint of the NLP: a (body piece, obstacle part) pair and its required clearance.
  ///
  /// A pair that starts with at least its grown margin (safety margin + |v| dt) must keep it. A pair that starts
  /// below (an obstacle moved toward the body) may not get worse than at the start, and its deficit is pushed out
  /// by the objective; below the plain safety margin the step is a recovery.
  struct Candidate {
    int piece, obstacle, part;
    int pair;         ///< index of the pair in `all.pairs`
    double required;  ///< [m] distance the NLP requires of the pair
    double accept;    ///< [m] distance the post-check requires (requiredForPair()); <= required
    bool deficit;     ///< starts inside its grown margin: pushed out by the objective
    double margin;    ///< [m] grown margin of its obstacle
  };

  const RobotModel& model;
  TrackerOptions opt;
  KinematicsData data;
  DistanceEvaluator dist;
  TendonMap tendons;
  std::shared_ptr<NlpSolver> solver;
  int nx;

  Eigen::VectorXd q, x_prev;  // current configuration (theta, phi) and its (u, v)

  // Per-step problem state.
  enum class Mode { Point, Region };
  Mode mode = Mode::Point;
  const std::vector<Obstacle>* obstacles = nullptr;
  double t = 0.0;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  Eigen::Vector3d aim = Eigen::Vector3d::Zero();  // target clipped to the tip-speed ball (what the objective uses)
  bool clipped = false;
  Region region;
  Eigen::Vector3d tip_prev = Eigen::Vector3d::Zero();
  std::vector<Candidate> cands;
  std::vector<double> obstacle_margin;  // per obstacle: margin + |v| dt
  NlpProblem problem;
  int n_joint = 0, n_stroke = 0, n_region = 0;
  std::vector<int> joint_rows;  // segments whose bending limit is an NLP constraint this step

  // Evaluation cache (shared by the objective and constraint callbacks at the same x).
  std::vector<double> cache_x;
  bool cache_valid = false, cache_grad = false;
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, Eigen::Dynamic> J;
  Eigen::VectorXd d;      // candidate distances
  Eigen::MatrixXd dgrad;  // candidate distance gradients (rows)
  std::vector<char> dtrusted, dtrusted0;  // candidate results trusted (GJK/EPA converged), at cache_x; scratch
  std::vector<PairDistance> cpd;     // one result per candidate, kept across evaluations (warm-starts GJK)
  int evaluations = 0;

  // Best feasible iterate seen by the constraint callback.
  std::vector<double> best_x;
  double best_f = HUGE_VAL;
  bool have_best = false;

  // The all-pairs result of the last accepted step's post-check, reused as the next step's start when neither the
  // configuration nor the obstacles' geometry changed (static scenes: half of the per-step distance work).
  bool reuse_valid = false;
  std::vector<Obstacle> reuse_obstacles;
  double reuse_time = 0.0;

  // Where `data` (FK) and the distance evaluator's body cover currently are, so that no evaluation or check redoes
  // FK or rebuilds the cover at the configuration they already hold.
  std::vector<double> data_x;
  bool data_valid = false, data_derivatives = false, cover_valid = false;

  std::vector<BodyPiece> start_pieces;  // the cover's pieces at x_prev (the step's start), for the displacement bounds
  std::vector<double> piece_motion;  // [m] bound on how far any point of each piece moved from x_prev
  std::vector<int> cand_of_pair;     // candidate index of each pair of `all`, -1 if not a candidate

  // Scratch.
  std::vector<double> start_distance;
  std::vector<char> start_untrusted;
  DistanceResult all;
  std::vector<double> cvals;
  Eigen::VectorXd xe, uvq, gbuf;
  bool any_deficit = false;
  bool recovering = false;

  Impl(const RobotModel& m, const TrackerOptions& o)
      : model(m), opt(o), data(m), dist(m, trackerDistanceOptions(o)), tendons(m), solver(makeSlsqpSolver()),
        nx(m.numJoints()) {
    opt.validate();
    q = Eigen::VectorXd::Zero(nx);
    x_prev = Eigen::VectorXd::Zero(nx);
    J.resize(3, nx);
    cache_x.assign(nx, 0.0);
    xe.resize(nx);
    uvq.resize(nx);
    gbuf.resize(nx);
    data_x.assign(nx, 0.0);
    start_pieces.resize(dist.numPieces());
    piece_motion.resize(dist.numPieces());
  }

  /// FK (with derivatives if asked) at x into `data`, and the body cover if `cover`; nothing that is already there.
  void placeBody(const double* x, bool derivatives, bool cover) {
    const bool same = data_valid && std::memcmp(x, data_x.data(), sizeof(double) * nx) == 0;
    if (!same || (derivatives && !data_derivatives)) {
      Eigen::Map<const Eigen::VectorXd> xv(x, nx);
      forwardKinematicsUV(model, data, xv, derivatives);
      std::memcpy(data_x.data(), x, sizeof(double) * nx);
      data_valid = true;
      data_derivatives = derivatives;
      cover_valid = false;
    }
    if (cover && !cover_valid) {
      dist.setConfiguration(model, data);
      cover_valid = true;
    }
  }

  /// The candidates' per-pair results start from the pairs' results at x_prev (GJK warm start). Only the fields
  /// the warm start reads are copied (no gradient vector: no allocation).
  void seedCandidateResult(size_t i, const PairDistance& from) {
    if (cpd.size() <= i) cpd.resize(i + 1);
    PairDistance& to = cpd[i];
    to.piece = from.piece;
    to.obstacle = from.obstacle;
    to.part = from.part;
    to.culled = from.culled;
    to.trusted = from.trusted;
    to.distance = from.distance;
    to.normal = from.normal;
  }

  // ----------------------------------------------------------------------------------------------------------------
  // Evaluation
  // ----------------------------------------------------------------------------------------------------------------

  /// FK, tip, and the candidate distances at x (values only), into tip / d.
  /// The body cover is built only if there are candidate pairs (it is needed for nothing else).
  void evaluateValues(const double* x) {
    placeBody(x, false, !cands.empty());
    tip = data.tip().p;
    for (size_t i = 0; i < cands.size(); ++i) {
      const Candidate& c = cands[i];
      dist.pairDistance(model, data, c.piece, *obstacles, c.obstacle, c.part, t, false, Chart::UV, cpd[i]);
      d[i] = cpd[i].distance;
      dtrusted[i] = cpd[i].trusted;
    }
  }

  void evaluate(const double* x, bool need_grad) {
    if (cache_valid && (cache_grad || !need_grad) && std::memcmp(x, cache_x.data(), sizeof(double) * nx) == 0) return;
    ++evaluations;
    std::memcpy(cache_x.data(), x, sizeof(double) * nx);
    cache_valid = true;
    cache_grad = need_grad;
    const int nc = static_cast<int>(cands.size());
    if (!need_grad) {
      evaluateValues(x);
      return;
    }
    if (opt.finite_difference_gradients) {
      // Forward differences of the tip and of every candidate distance (2n + 1 evaluations).
      const double h = 1e-7;
      evaluateValues(x);
      const Eigen::Vector3d tip0 = tip;
      const Eigen::VectorXd d0 = d.head(nc);
      dtrusted0 = dtrusted;  // no allocation once grown
      std::memcpy(xe.data(), x, sizeof(double) * nx);
      for (int j = 0; j < nx; ++j) {
        xe[j] += h;
        evaluateValues(xe.data());
        J.col(j) = (tip - tip0) / h;
        for (int i = 0; i < nc; ++i) dgrad(i, j) = (d[i] - d0[i]) / h;
        xe[j] = x[j];
      }
      tip = tip0;
      d.head(nc) = d0;
      dtrusted.swap(dtrusted0);
      return;
    }
    placeBody(x, true, nc > 0);
    tip = data.tip().p;
    tipJacobian(model, data, Chart::UV, &J, nullptr);
    for (int i = 0; i < nc; ++i) {
      const Candidate& c = cands[i];
      dist.pairDistance(model, data, c.piece, *obstacles, c.obstacle, c.part, t, true, Chart::UV, cpd[i]);
      d[i] = cpd[i].distance;
      dtrusted[i] = cpd[i].trusted;
      dgrad.row(i) = cpd[i].gradient.transpose();
    }
  }

  /// Objective at the cached evaluation; gradient into grad if non-null.
  double objectiveFromCache(const double* x, double* grad) {
    Eigen::Map<const Eigen::VectorXd> xv(x, nx);
    const double inv_s2 = 1.0 / (kObjectiveScale * kObjectiveScale);
    double f = 0.0;
    if (mode == Mode::Region) {
      // Least change of configuration and tip position; the region itself is a hard constraint.
      const Eigen::Vector3d dp = tip - tip_prev;
      f = 0.5 * kRegionConfigWeight * (xv - x_prev).squaredNorm() + 0.5 * inv_s2 * dp.squaredNorm();
      if (grad) gbuf.noalias() = kRegionConfigWeight * (xv - x_prev) + inv_s2 * J.transpose() * dp;
    } else {
      const Eigen::Vector3d e = tip - aim;
      const double w = opt.regularization * inv_s2;
      f = 0.5 * inv_s2 * e.squaredNorm() + 0.5 * w * (xv - x_prev).squaredNorm();
      if (grad) gbuf.noalias() = inv_s2 * J.transpose() * e + w * (xv - x_prev);
    }
    if (any_deficit) {
      // Clearance first: the deficit of every pair that started inside its grown margin dominates the task; in a
      // recovery (inside the plain safety margin) the task is all but dropped.
      const double w_task = recovering ? kRecoveryTaskWeight : 1.0 / kRecoveryWeight;
      f *= w_task;
      if (grad) gbuf *= w_task;
      for (size_t i = 0; i < cands.size(); ++i) {
        if (!cands[i].deficit) continue;
        const double def = cands[i].margin + kMarginBuffer - d[i];
        if (def <= 0.0) continue;
        f += 0.5 * inv_s2 * def * def;
        if (grad) gbuf.noalias() -= inv_s2 * def * dgrad.row(i).transpose();
      }
    }
    if (grad) Eigen::Map<Eigen::VectorXd>(grad, nx) = gbuf;
    return f;
  }

  /// Constraint values (scaled) at the cached evaluation; Jacobian rows into grad if non-null.
  void constraintsFromCache(const double* x, double* c, double* grad) {
    const int nc = static_cast<int>(cands.size());
    Eigen::Map<const Eigen::VectorXd> xv(x, nx);
    if (grad) std::fill(grad, grad + static_cast<size_t>(problem.m) * nx, 0.0);
    int row = 0;
    for (int i = 0; i < nc; ++i, ++row) {
      c[row] = (cands[i].required - d[i]) / kScale;
      if (grad)
        for (int j = 0; j < nx; ++j) grad[row * nx + j] = -dgrad(i, j) / kScale;
    }
    for (int k : joint_rows) {
      const double u = x[2 * k], v = x[2 * k + 1], tm = model.segment(k).theta_max;
      c[row] = u * u + v * v - tm * tm;
      if (grad) {
        grad[row * nx + 2 * k] = 2 * u;
        grad[row * nx + 2 * k + 1] = 2 * v;
      }
      ++row;
    }
    {
      const Eigen::Vector3d dp = tip - tip_prev;
      const double lim = opt.max_tip_speed * opt.dt;
      c[row] = (dp.squaredNorm() - lim * lim) / (kScale * kScale);
      if (grad) {
        gbuf.noalias() = 2.0 / (kScale * kScale) * (J.transpose() * dp);
        for (int j = 0; j < nx; ++j) grad[row * nx + j] = gbuf[j];
      }
      ++row;
    }
    if (n_region > 0) {
      const Eigen::Vector3d lo = region.center - 0.5 * region.size, hi = region.center + 0.5 * region.size;
      for (int a = 0; a < 3; ++a) {
        c[row] = (tip[a] - hi[a]) / kScale;
        c[row + 1] = (lo[a] - tip[a]) / kScale;
        if (grad)
          for (int j = 0; j < nx; ++j) {
            grad[row * nx + j] = J(a, j) / kScale;
            grad[(row + 1) * nx + j] = -J(a, j) / kScale;
          }
        row += 2;
      }
    }
    if (n_stroke > 0) {
      const Eigen::MatrixXd& A = tendons.uvMatrix();
      for (int i = 0; i < tendons.numTendons(); ++i) {
        const double l = A.row(i).dot(xv);
        c[row] = (l - opt.tendon_stroke) / kScale;
        c[row + 1] = (-l - opt.tendon_stroke) / kScale;
        if (grad)
          for (int j = 0; j < nx; ++j) {
            grad[row * nx + j] = A(i, j) / kScale;
            grad[(row + 1) * nx + j] = -A(i, j) / kScale;
          }
        row += 2;
      }
    }
  }

  // ----------------------------------------------------------------------------------------------------------------
  // The step
  // ----------------------------------------------------------------------------------------------------------------

  /// Builds the NLP for the current candidates and mode.
  void buildProblem() {
    const int n = model.numSegments();
    const int nc = static_cast<int>(cands.size());
    n_stroke = opt.tendon_stroke > 0.0 ? 2 * tendons.numTendons() : 0;
    problem.n = nx;
    n_region = mode == Mode::Region ? 6 : 0;
    problem.lower.resize(nx);
    problem.upper.resize(nx);
    for (int k = 0; k < n; ++k)
      for (int c = 0; c < 2; ++c) {
        const int j = 2 * k + c;
        const double tm = model.segment(k).theta_max;
        problem.lower[j] = std::max(x_prev[j] - opt.max_step, -tm);
        problem.upper[j] = std::min(x_prev[j] + opt.max_step, tm);
      }
    // A bending limit u^2 + v^2 <= theta_max^2 that holds at every corner of the step box holds on all of it (the
    // box is convex, the function convex and separable): it cannot be active, and is left out of the NLP (each row
    // costs SLSQP's subproblem about as much as a clearance pair). The post-check still checks every limit.
    joint_rows.clear();
    for (int k = 0; k < n; ++k) {
      const double lu = problem.lower[2 * k], hu = problem.upper[2 * k];
      const double lv = problem.lower[2 * k + 1], hv = problem.upper[2 * k + 1];
      const double tm = model.segment(k).theta_max;
      if (std::max(lu * lu, hu * hu) + std::max(lv * lv, hv * hv) >= tm * tm * (1.0 - 1e-12)) joint_rows.push_back(k);
    }
    n_joint = static_cast<int>(joint_rows.size());
    problem.m = nc + n_joint + 1 + n_region + n_stroke;
    problem.constraint_tol.assign(problem.m, 1e-9);
    problem.max_evaluations = opt.max_evaluations;
    problem.max_time = opt.max_time;
    // Stopping: 1e-7 rad moves the tip by < 0.1 um; the scaled objective is 0.5 (error / 1 cm)^2.
    problem.xtol_abs = 1e-7;
    problem.ftol_rel = 1e-8;
    problem.ftol_abs = 1e-12;
    d.resize(nc);
    dtrusted.resize(nc);
    dgrad.resize(nc, nx);
    cvals.resize(problem.m);
    cache_valid = false;
    problem.objective = [this](const double* x, double* grad) {
      evaluate(x, grad != nullptr);
      return objectiveFromCache(x, grad);
    };
    problem.constraints = [this](const double* x, double* c, double* grad) {
      evaluate(x, grad != nullptr);
      constraintsFromCache(x, c, grad);
      // Track the best feasible iterate (the solver's last word is not trusted blindly).
      // Feasible in the post-check's sense: a deficit pair counts against what the post-check accepts of it.
      double viol = -HUGE_VAL;
      const int nc = static_cast<int>(cands.size());
      for (int i = 0; i < nc; ++i) viol = std::max(viol, (cands[i].accept + 0.5 * kSoftTol - d[i]) / kScale);
      for (int i = nc; i < problem.m; ++i) viol = std::max(viol, c[i]);
      bool in_bounds = true;
      for (int j = 0; j < nx; ++j) in_bounds = in_bounds && x[j] >= problem.lower[j] && x[j] <= problem.upper[j];
      if (viol <= 0.0 && in_bounds) {
        const double f = objectiveFromCache(x, nullptr);
        if (f < best_f) {
          best_f = f;
          best_x.assign(x, x + nx);
          have_best = true;
        }
      }
    };
  }

  /// Distance [m] the post-check requires of pair i, from its start distance and its obstacle's grown margin.
  double requiredForPair(double start_d, double margin) const {
    if (start_d >= margin) return margin;
    if (start_d >= opt.safety_margin) return std::max(opt.safety_margin, start_d - kSoftTol);
    return start_d - kSoftTol;  // recovery: no pair may get worse
  }

  /// Candidate for pair i of `all` (computed at x_prev).
  Candidate makeCandidate(int pair, double start_d) {
    const PairDistance& p = all.pairs[pair];
    const double margin = obstacle_margin[p.obstacle];
    Candidate c{p.piece, p.obstacle, p.part, pair, margin + kMarginBuffer, margin, false, margin};
    seedCandidateResult(cands.size(), p);
    if (start_d < margin + kMarginBuffer) {
      c.deficit = true;
      c.accept = requiredForPair(start_d, margin);
      // Between the safety margin and the grown margin (an obstacle moved toward the body), the NLP still asks for
      // the grown margin as a hard constraint (from an infeasible start; SLSQP's subproblem handles that), so that
      // the obstacle's motion during the next period cannot bring it inside the safety margin; the post-check
      // accepts, and the best-iterate fallback keeps, anything not worse than the start. In a recovery (start
      // inside the safety margin) the NLP only asks for no pair to get worse.
      c.required = start_d >= opt.safety_margin ? margin + kMarginBuffer : c.accept + 0.5 * kSoftTol;
    }
    return c;
  }

  /// Selects the candidate pairs at x_prev from `all` (computed at x_prev).
  void selectCandidates(const std::vector<double>& start_distance) {
    cands.clear();
    any_deficit = false;
    for (size_t i = 0; i < all.pairs.size(); ++i) {
      const PairDistance& p = all.pairs[i];
      if (start_distance[i] - obstacle_margin[p.obstacle] > opt.candidate_cutoff) continue;
      cands.push_back(makeCandidate(static_cast<int>(i), start_distance[i]));
      any_deficit = any_deficit || cands.back().deficit;
    }
  }

  struct Check {
    bool ok = false;
    std::string why;
    double min_clearance = HUGE_VAL;
    int closest = -1;
    std::vector<int> missing;  // indices into `all.pairs` of violated pairs that are not candidates
  };

  /// Snapshot of the cover's pieces (the cover must be at x_prev).
  void snapshotStartPieces() {
    const BodyCover& cv = dist.cover();
    for (int i = 0; i < cv.numPieces(); ++i) start_pieces[i] = cv.piece(i);
  }

  /// Bound [m] on how far any point of each piece moved from x_prev to the configuration of the current cover
  /// (pieceDisplacementBound()).
  void computePieceMotion() {
    const BodyCover& cv = dist.cover();
    for (int i = 0; i < cv.numPieces(); ++i) piece_motion[i] = pieceDisplacementBound(start_pieces[i], cv.piece(i));
  }

  /// Independent post-check of a configuration: finite, bounds, limits, tip speed, region, stroke, and the clearance of
  /// every pair against requiredForPair(). Clearance, pair by pair (all pairs, obstacles at t):
  /// - a candidate whose distance the solver's last evaluation computed at exactly x: that value (the same query);
  /// - a pair proved clear without a query: its start distance (a lower bound) minus the bound on how far its piece
  ///   moved since x_prev is at least its obstacle's grown margin plus the candidate cutoff, so it is clear now and
  ///   stays out of the next step's candidates; that lower bound is kept as its distance;
  /// - every other pair: the exact narrow-phase query.
  /// Within a step the obstacles are fixed at their pose at t (the start is evaluated there too), so only the body
  /// moves between the start and x.
  Check postCheck(const std::vector<double>& x, const std::vector<double>& start_distance,
                  const std::vector<char>& start_untrusted) {
    Check ck;
    for (int j = 0; j < nx; ++j)
      if (!std::isfinite(x[j])) {
        ck.why = "solver returned a non-finite configuration";
        return ck;
      }
    const double eps = 1e-9;
    for (int j = 0; j < nx; ++j)
      if (x[j] < problem.lower[j] - eps || x[j] > problem.upper[j] + eps) {
        ck.why = "step bound violated";
        return ck;
      }
    for (int k = 0; k < model.numSegments(); ++k)
      if (std::hypot(x[2 * k], x[2 * k + 1]) > model.segment(k).theta_max + eps) {
        ck.why = "bending limit of segment " + std::to_string(k + 1) + " violated";
        return ck;
      }
    Eigen::Map<const Eigen::VectorXd> xv(x.data(), nx);
    placeBody(x.data(), false, false);
    const Eigen::Vector3d p = data.tip().p;
    if ((p - tip_prev).norm() > opt.max_tip_speed * opt.dt * (1.0 + 1e-6) + 1e-9) {
      ck.why = "tip speed limit violated";
      return ck;
    }
    if (mode == Mode::Region) {
      // The region is a hard constraint of the NLP (the tip starts in it: else the step runs in point mode).
      Eigen::Vector3d diff;
      if (boxDistance(region, p, diff) > 1e-9) {
        ck.why = "tip outside the region";
        return ck;
      }
    }
    if (opt.tendon_stroke > 0.0) {
      const Eigen::VectorXd l = tendons.uvMatrix() * xv;
      if (l.cwiseAbs().maxCoeff() > opt.tendon_stroke + 1e-9) {
        ck.why = "tendon stroke limit violated";
        return ck;
      }
    }
    placeBody(x.data(), false, true);
    computePieceMotion();
    const bool at_cache = cache_valid && std::memcmp(x.data(), cache_x.data(), sizeof(double) * nx) == 0;
    cand_of_pair.assign(all.pairs.size(), -1);
    for (size_t c = 0; c < cands.size(); ++c) cand_of_pair[cands[c].pair] = static_cast<int>(c);
    bool clear = true;
    for (size_t i = 0; i < all.pairs.size(); ++i) {
      PairDistance& pr = all.pairs[i];
      const int ci = cand_of_pair[i];
      const double far = obstacle_margin[pr.obstacle] + opt.candidate_cutoff;
      const double lower = start_distance[i] - piece_motion[pr.piece] - kBoundSlack;
      if (ci >= 0 && at_cache) {
        pr.distance = d[ci];
        pr.trusted = dtrusted[ci];
        pr.culled = false;
      } else if (ci < 0 && lower >= far) {
        pr.distance = lower;
        pr.trusted = true;
        pr.culled = true;  // a lower bound, not a narrow-phase result
      } else {
        dist.pairDistance(model, data, pr.piece, *obstacles, pr.obstacle, pr.part, t, false, Chart::UV, pr);
      }
      if (pr.distance < ck.min_clearance) ck.min_clearance = pr.distance, ck.closest = pr.obstacle;
      const double required = requiredForPair(start_distance[i], obstacle_margin[pr.obstacle]);
      const bool ok = pr.distance >= required && (pr.trusted || start_untrusted[i]);
      if (!ok) {
        clear = false;
        if (ci < 0) ck.missing.push_back(static_cast<int>(i));
      }
    }
    if (!clear) {
      ck.why = "clearance below the safety margin";
      return ck;
    }
    ck.ok = true;
    return ck;
  }

  StepResult finish(StepResult& r, const Clock::time_point& t0) {
    r.solve_time_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    r.evaluations = evaluations;
    r.clearance_constraints = static_cast<int>(cands.size());
    return r;
  }

  StepResult stepImpl(const std::vector<Obstacle>& obs, double time) {
    const Clock::time_point t0 = Clock::now();
    StepResult r;
    r.q = q;
    evaluations = 0;
    cands.clear();
    obstacles = &obs;
    t = time;
    // Inputs.
    if (!std::isfinite(time)) {
      r.status = TrackStatus::INVALID_INPUT;
      r.message = "non-finite time";
    } else if (mode != Mode::Region && !target.allFinite()) {
      r.status = TrackStatus::INVALID_INPUT;
      r.message = "target is not finite";
    } else if (mode == Mode::Region &&
               (!region.center.allFinite() || !region.size.allFinite() || (region.size.array() <= 0).any())) {
      r.status = TrackStatus::INVALID_INPUT;
      r.message = "region must have a finite centre and positive finite size";
    } else {
      const std::string bad = quickObstacleCheck(obs, time);
      if (!bad.empty()) {
        r.status = TrackStatus::INVALID_INPUT;
        r.message = bad;
      }
    }
    placeBody(x_prev.data(), false, false);
    tip_prev = data.tip().p;
    r.tip = tip_prev;
    if (r.status == TrackStatus::INVALID_INPUT) {
      r.error = mode == Mode::Region ? 0.0 : (target.allFinite() ? (tip_prev - target).norm() : HUGE_VAL);
      r.min_clearance = HUGE_VAL;
      return finish(r, t0);
    }

    // Region mode with the tip outside the region: bring it in like a point target (the nearest point of the region
    // shrunk by kRegionInset), so that the region constraints never start infeasible.
    const bool region_task = mode == Mode::Region;
    if (region_task) {
      Eigen::Vector3d diff;
      if (boxDistance(region, tip_prev, diff) > 0.0) {
        const Eigen::Vector3d half = (0.5 * region.size.array() - kRegionInset).max(0.0).matrix();
        target = tip_prev.cwiseMax(region.center - half).cwiseMin(region.center + half);
        mode = Mode::Point;
      }
    }
    // A target beyond the tip-speed limit is approached along the straight line: the objective aims at the point
    // max_tip_speed * dt toward it (the speed constraint stays), which keeps the NLP well conditioned.
    aim = target;
    clipped = false;
    if (mode == Mode::Point) {
      const double reach = 0.999 * opt.max_tip_speed * opt.dt;
      const Eigen::Vector3d to = target - tip_prev;
      if (to.norm() > reach) {
        aim = tip_prev + to * (reach / to.norm());
        clipped = true;
      }
    }

    // Start: every pair at the previous configuration, obstacles at t.
    obstacle_margin.resize(obs.size());
    for (size_t o = 0; o < obs.size(); ++o)
      obstacle_margin[o] = opt.safety_margin + motionOverPeriod(obs[o], time, opt.dt);
    placeBody(x_prev.data(), false, true);
    if (!(reuse_valid && sameGeometry(obs, time, reuse_obstacles, reuse_time)))
      dist.allPairs(model, data, obs, time, false, Chart::UV, all);
    snapshotStartPieces();
    reuse_valid = false;
    start_distance.resize(all.pairs.size());
    start_untrusted.resize(all.pairs.size());
    double start_min = HUGE_VAL;
    for (size_t i = 0; i < all.pairs.size(); ++i) {
      start_distance[i] = all.pairs[i].distance;
      start_untrusted[i] = !all.pairs[i].trusted;
      start_min = std::min(start_min, all.pairs[i].distance);
    }
    const bool recovery = start_min < opt.safety_margin;
    recovering = recovery;
    selectCandidates(start_distance);

    // Solve, post-check, and re-solve with left-out pairs that the post-check found violated.
    std::vector<double> x(x_prev.data(), x_prev.data() + nx), x_acc;
    have_best = false;
    best_f = HUGE_VAL;
    NlpCode code = NlpCode::FAILURE;
    bool accepted = false;
    std::string why;
    Check ck;
    for (int attempt = 0; attempt <= opt.max_resolves && !accepted; ++attempt) {
      // One time budget for the whole step: re-solves get what the earlier attempts left.
      const double left = opt.max_time - std::chrono::duration<double>(Clock::now() - t0).count();
      if (attempt > 0 && left <= 0.0) {
        why = "time budget used up" + (why.empty() ? "" : "; " + why);
        break;
      }
      buildProblem();
      problem.max_time = std::max(left, 1e-5);
      std::vector<double> xs = attempt == 0 || !have_best ? std::vector<double>(x_prev.data(), x_prev.data() + nx) : best_x;
      have_best = false;
      best_f = HUGE_VAL;
      double f = 0.0;
      bool failed = false;
      try {
        code = solver->solve(problem, xs, f);
        // Hard failures say nothing about x (it may be the untouched start): only the best feasible iterate counts.
        failed = code == NlpCode::FAILURE || code == NlpCode::INVALID_ARGS || code == NlpCode::OUT_OF_MEMORY ||
                 code == NlpCode::FORCED_STOP;
        if (failed) why = "solver failed with NLopt code " + std::to_string(static_cast<int>(code));
      } catch (const std::exception& e) {
        code = NlpCode::FAILURE;
        failed = true;
        why = std::string("solver threw: ") + e.what();
      } catch (...) {
        code = NlpCode::FAILURE;
        failed = true;
        why = "solver threw an unknown exception";
      }
      if (failed) {
        ck = Check();
        ck.why = why;
        why.clear();
      } else {
        ck = postCheck(xs, start_distance, start_untrusted);
      }
      if (ck.ok) {
        x_acc = xs;
        accepted = true;
        break;
      }
      why = ck.why + (why.empty() ? "" : "; " + why);
      // The solver's answer failed: try the best feasible iterate it visited.
      if (have_best) {
        const std::vector<double> xb = best_x;
        Check cb = postCheck(xb, start_distance, start_untrusted);
        if (cb.ok) {
          x_acc = xb;
          ck = cb;
          accepted = true;
          why = "solver result rejected (" + why + "): best feasible iterate used";
          break;
        }
        if (!cb.missing.empty()) ck.missing.insert(ck.missing.end(), cb.missing.begin(), cb.missing.end());
      }
      if (ck.missing.empty()) break;  // nothing to add: re-solving would not change the problem
      for (int i : ck.missing) {
        const PairDistance& pr = all.pairs[i];
        bool dup = false;
        for (const Candidate& c : cands) dup = dup || (c.piece == pr.piece && c.obstacle == pr.obstacle && c.part == pr.part);
        if (dup) continue;
        cands.push_back(makeCandidate(i, start_distance[i]));
        any_deficit = any_deficit || cands.back().deficit;
      }
    }
    r.nlopt_result = static_cast<int>(code);

    if (!accepted) {
      // Hold the previous configuration; report its clearance.
      placeBody(x_prev.data(), false, true);
      dist.allPairs(model, data, obs, time, false, Chart::UV, all);
      r.status = TrackStatus::HOLD;
      r.message = "no acceptable solution (" + why + "): previous configuration kept";
      r.min_clearance = all.min_pair >= 0 ? all.min_distance : HUGE_VAL;
      if (all.min_pair >= 0) r.closest_obstacle = obs[all.pairs[all.min_pair].obstacle].name;
      r.error = region_task ? [&] { Eigen::Vector3d df; return boxDistance(region, tip_prev, df); }()
                                          : (tip_prev - target).norm();
      return finish(r, t0);
    }

    // Accept. `all` now holds every pair at x_acc, obstacles at `time`: the next step may start from it.
    reuse_valid = true;
    if (!sameGeometry(obs, time, reuse_obstacles, reuse_time)) reuse_obstacles = obs;
    reuse_time = time;
    Eigen::Map<const Eigen::VectorXd> xa(x_acc.data(), nx);
    placeBody(x_acc.data(), false, false);
    r.tip = data.tip().p;
    x_prev = xa;
    uvToThetaPhi(x_prev, q);
    r.q = q;
    r.min_clearance = ck.closest >= 0 ? ck.min_clearance : HUGE_VAL;
    if (ck.closest >= 0) r.closest_obstacle = obs[ck.closest].name;
    Eigen::Vector3d diff;
    r.error = region_task ? boxDistance(region, r.tip, diff) : (r.tip - target).norm();
    r.status = classify(x_acc, r, code, recovery);
    if (!why.empty()) r.message = r.message.empty() ? why : r.message + "; " + why;
    return finish(r, t0);
  }

  /// Status of an accepted solution from the constraints active at it.
  TrackStatus classify(const std::vector<double>& x, StepResult& r, NlpCode code, bool was_recovery) {
    if (was_recovery) {
      r.message = "start configuration inside the safety margin: increasing clearance first";
      return TrackStatus::RECOVERING;
    }
    if (r.error <= opt.tracking_tolerance) return TrackStatus::TRACKING;
    // Active constraints at x.
    bool clearance_active = false;
    for (const PairDistance& p : all.pairs)
      clearance_active = clearance_active || p.distance <= obstacle_margin[p.obstacle] + 1e-4;
    bool step_active = false;
    for (int j = 0; j < nx; ++j) {
      const int k = j / 2;
      const double tm = model.segment(k).theta_max;
      const bool at_lower = x[j] <= problem.lower[j] + 1e-7 && problem.lower[j] > -tm;
      const bool at_upper = x[j] >= problem.upper[j] - 1e-7 && problem.upper[j] < tm;
      step_active = step_active || at_lower || at_upper;
    }
    const bool speed_active = (r.tip - tip_prev).norm() >= opt.max_tip_speed * opt.dt * (1.0 - 1e-3);
    const bool budget = code == NlpCode::MAXEVAL_REACHED || code == NlpCode::MAXTIME_REACHED;
    if (clearance_active) {
      r.message = "target not reachable without entering an obstacle's margin: nearest feasible point";
      return TrackStatus::BLOCKED;
    }
    const bool moving = (r.tip - tip_prev).norm() > 0.1 * opt.max_tip_speed * opt.dt;
    if (step_active || speed_active || (clipped && moving)) {
      r.message = step_active ? "step bound active" : "tip speed limit active";
      return TrackStatus::LIMITED;
    }
    if (budget) {
      r.message = "evaluation or time budget reached before convergence";
      return TrackStatus::LIMITED;
    }
    r.message = "target outside the workspace or the bending limits: nearest reachable point";
    return TrackStatus::UNREACHABLE;
  }
};

Tracker::Tracker(const RobotModel& model, const TrackerOptions& options)
    : impl_(std::make_unique<Impl>(model, options)) {}

Tracker::~Tracker() = default;

void Tracker::reset(const Eigen::VectorXd& q) {
  if (q.size() == impl_->nx && q == impl_->q) return;  // the configuration the tracker already holds (bit for bit)
  if (q.size() != impl_->nx)
    throw std::invalid_argument("Tracker::reset: configuration has " + std::to_string(q.size()) + " entries, expected " +
                                std::to_string(impl_->nx));
  if (!q.allFinite()) throw std::invalid_argument("Tracker::reset: configuration is not finite");
  Eigen::VectorXd uv(q.size());
  thetaPhiToUV(q, uv);
  for (int k = 0; k < impl_->model.numSegments(); ++k) {
    const double th = std::hypot(uv[2 * k], uv[2 * k + 1]);
    if (th > impl_->model.segment(k).theta_max + 1e-9)
      throw std::invalid_argument("Tracker::reset: theta_" + std::to_string(k + 1) + " = " + std::to_string(th) +
                                  " rad exceeds theta_max");
  }
  impl_->x_prev = uv;
  impl_->q = q;  // exactly as given: a step that changes nothing returns it unchanged
  impl_->reuse_valid = false;
}

const Eigen::VectorXd& Tracker::configuration() const { return impl_->q; }

StepResult Tracker::step(const Eigen::Vector3d& target, const std::vector<Obstacle>& obstacles, double t) {
  impl_->mode = Impl::Mode::Point;
  impl_->target = target;
  return impl_->stepImpl(obstacles, t);
}

StepResult Tracker::stepRegion(const Region& region, const std::vector<Obstacle>& obstacles, double t) {
  impl_->mode = Impl::Mode::Region;
  impl_->region = region;
  impl_->target = region.center;
  return impl_->stepImpl(obstacles, t);
}

const TrackerOptions& Tracker::options() const { return impl_->opt; }

void Tracker::setSolver(std::shared_ptr<NlpSolver> solver) {
  if (!solver) throw std::invalid_argument("Tracker::setSolver: null solver");
  impl_->solver = std::move(solver);
}

}  // namespace continuum_avoidance
