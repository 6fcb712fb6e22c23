#pragma once
/// \file nlp_solver.h
/// \brief The solver seam of the tracker: a small nonlinear program and the interface that solves it. The NLopt
/// SLSQP implementation lives in one .cpp; tests substitute solvers that fail in every way NLopt can (NaN x,
/// exceptions, MAXTIME, "success" with a violated constraint).

#include <functional>
#include <memory>
#include <vector>

namespace continuum_avoidance {

/// \brief min f(x) s.t. c(x) <= 0 (m constraints, all at once), lower <= x <= upper.
struct NlpProblem {
  int n = 0;  ///< variables
  int m = 0;  ///< inequality constraints
  std::vector<double> lower, upper;  ///< bounds (size n)
  /// \brief f(x); fills grad (size n) when non-null.
  std::function<double(const double* x, double* grad)> objective;
  /// \brief c(x) into result (size m); fills grad (m x n, row-major) when non-null.
  std::function<void(const double* x, double* result, double* grad)> constraints;
  std::vector<double> constraint_tol;  ///< feasibility tolerance per constraint (size m)
  int max_evaluations = 100;
  double max_time = 0.002;   ///< [s]
  double xtol_abs = 1e-8;    ///< per variable
  double ftol_rel = 1e-12;
  double ftol_abs = 0.0;
};

/// \brief Result codes, numerically equal to NLopt's nlopt_result.
enum class NlpCode {
  FAILURE = -1,
  INVALID_ARGS = -2,
  OUT_OF_MEMORY = -3,
  ROUNDOFF_LIMITED = -4,
  FORCED_STOP = -5,
  SUCCESS = 1,
  STOPVAL_REACHED = 2,
  FTOL_REACHED = 3,
  XTOL_REACHED = 4,
  MAXEVAL_REACHED = 5,
  MAXTIME_REACHED = 6
};

/// \brief Solves an NlpProblem from the start point in x (overwritten with the solution). May throw.
class NlpSolver {
 public:
  virtual ~NlpSolver() = default;
  virtual NlpCode solve(const NlpProblem& problem, std::vector<double>& x, double& f) = 0;
};

/// \brief NLopt LD_SLSQP with analytic gradients (the C API; no exception escapes from NLopt itself).
std::shared_ptr<NlpSolver> makeSlsqpSolver();

}  // namespace continuum_avoidance
