#pragma once
/// \file tracker.h
/// \brief The per-step IK tracker (the paper's Section III-B): NLopt SLSQP with clearance, joint-limit, step,
/// tip-speed and optional tendon-stroke constraints, a post-check of every result, and recovery.
///
/// CONTRACT used by the offline runner (cr_cli track) and the tracker node.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "continuum_avoidance/core/distance.h"
#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/core/nlp_solver.h"
#include "continuum_avoidance/core/obstacle.h"

namespace continuum_avoidance {

/// \brief Outcome of one control step.
enum class TrackStatus {
  TRACKING = 0,       ///< tip error below the tracking tolerance
  BLOCKED = 1,        ///< target infeasible because of an obstacle: nearest feasible point
  UNREACHABLE = 2,    ///< target outside the workspace or the joint limits: nearest reachable point
  LIMITED = 3,        ///< step or tip-speed limits slowed the motion; still converging
  RECOVERING = 4,     ///< the start configuration violated the margin: clearance is being increased first
  HOLD = 5,           ///< no acceptable solution: the previous configuration is kept
  INVALID_INPUT = 6   ///< NaN/infinite target, or invalid obstacle: rejected, nothing changed
};

/// \brief Upper-case name of a status ("TRACKING", ...).
const char* trackStatusName(TrackStatus s);

/// \brief Tracker options (all SI units).
struct TrackerOptions {
  double dt = 0.01;                 ///< [s] control period
  double safety_margin = 0.005;     ///< [m] minimum clearance of the body to every obstacle
  double max_step = 0.05;           ///< [rad] bound on |q - q_prev| per (u, v) coordinate per step
  double max_tip_speed = 0.5;       ///< [m/s] bound on the tip speed
  double tracking_tolerance = 1e-4; ///< [m] tip error below which a step is TRACKING
  double regularization = 1e-6;     ///< [m^2/rad^2] weight of 0.5 |q - q_prev|^2 in the objective
  int max_evaluations = 100;        ///< NLopt maxeval per step
  double max_time = 0.002;          ///< [s] NLopt maxtime per step
  double tendon_stroke = 0.0;       ///< [m] |delta_l| bound per tendon; 0 disables the constraint
  double candidate_cutoff = 0.015;  ///< [m] pairs farther than this (beyond the margin) at the start of a step are
                                    ///< left out of the NLP; the post-check of all pairs adds any that is violated
  int max_resolves = 2;             ///< re-solves with added pairs after a post-check found a left-out pair violated
  bool finite_difference_gradients = false;  ///< forward-difference gradients (as the paper); for comparison only
  DistanceOptions distance;         ///< body cover and broad phase

  /// \brief Throws std::invalid_argument naming every invalid field (non-finite, non-positive, ...).
  void validate() const;
};

/// \brief Result of one step.
struct StepResult {
  TrackStatus status = TrackStatus::HOLD;
  Eigen::VectorXd q;                 ///< configuration [theta_1, phi_1, ...] to command (= previous on HOLD)
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();  ///< [m] tip position of q in the world
  double error = 0.0;                ///< [m] |tip - target| (region mode: distance to the region)
  double min_clearance = 0.0;        ///< [m] min signed distance of the body to any obstacle at the step's time
  std::string closest_obstacle;      ///< name of the obstacle at min_clearance
  double solve_time_us = 0.0;        ///< [us] wall time of the step
  int evaluations = 0;               ///< objective evaluations
  int clearance_constraints = 0;     ///< (body piece, obstacle part) pairs that were NLP constraints this step
  int nlopt_result = 0;              ///< NLopt result code (nlopt_result), or 0 if NLopt did not run
  std::string message;               ///< why the status (HOLD and INVALID_INPUT say what was wrong)
};

/// \brief An axis-aligned box region for region mode (the paper's Sim 3).
struct Region {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< [m] world
  Eigen::Vector3d size = Eigen::Vector3d::Zero();    ///< [m] full edge lengths
};

/// \brief The tracker: holds the model, the options, the current configuration and every buffer.
class Tracker {
 public:
  /// \brief `model` must outlive the tracker. Throws std::invalid_argument on invalid options.
  Tracker(const RobotModel& model, const TrackerOptions& options);
  ~Tracker();

  /// \brief Sets the current (measured) configuration; throws std::invalid_argument on wrong size/non-finite.
  void reset(const Eigen::VectorXd& q);
  /// \brief The current configuration [theta_1, phi_1, ...].
  const Eigen::VectorXd& configuration() const;

  /// \brief One control step toward `target` [m, world]. `t` [s] is the time at which the returned configuration is
  /// in place (the end of the step): obstacles are evaluated at t, and a moving obstacle's margin grows by |v(t)| dt
  /// to cover its motion during the step.
  StepResult step(const Eigen::Vector3d& target, const std::vector<Obstacle>& obstacles, double t);
  /// \brief One control step in region mode: keep the tip in `region` with the least change.
  StepResult stepRegion(const Region& region, const std::vector<Obstacle>& obstacles, double t);

  const TrackerOptions& options() const;

  /// \brief Replaces the NLP solver (default: NLopt LD_SLSQP). For tests that make the solver fail.
  void setSolver(std::shared_ptr<NlpSolver> solver);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace continuum_avoidance
