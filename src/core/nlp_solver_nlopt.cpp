// The only file that talks to NLopt.
#include <nlopt.h>

#include <cmath>
#include <stdexcept>

#include "continuum_avoidance/core/nlp_solver.h"

namespace continuum_avoidance {
namespace {

struct Callbacks {
  const NlpProblem* p;
};

double objectiveThunk(unsigned n, const double* x, double* grad, void* data) {
  (void)n;
  const auto* cb = static_cast<const Callbacks*>(data);
  return cb->p->objective(x, grad);
}

void constraintThunk(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  (void)m;
  (void)n;
  const auto* cb = static_cast<const Callbacks*>(data);
  cb->p->constraints(x, result, grad);
}

class SlsqpSolver : public NlpSolver {
 public:
  NlpCode solve(const NlpProblem& p, std::vector<double>& x, double& f) override {
    nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(p.n));
    if (!opt) return NlpCode::OUT_OF_MEMORY;
    Callbacks cb{&p};
    nlopt_set_min_objective(opt, objectiveThunk, &cb);
    nlopt_set_lower_bounds(opt, p.lower.data());
    nlopt_set_upper_bounds(opt, p.upper.data());
    if (p.m > 0) nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(p.m), constraintThunk, &cb, p.constraint_tol.data());
    nlopt_set_maxeval(opt, p.max_evaluations);
    nlopt_set_maxtime(opt, p.max_time);
    nlopt_set_xtol_abs1(opt, p.xtol_abs);
    nlopt_set_ftol_rel(opt, p.ftol_rel);
    if (p.ftol_abs > 0) nlopt_set_ftol_abs(opt, p.ftol_abs);
    double fval = HUGE_VAL;
    const nlopt_result r = nlopt_optimize(opt, x.data(), &fval);
    nlopt_destroy(opt);
    f = fval;
    return static_cast<NlpCode>(r);
  }
};

}  // namespace

std::shared_ptr<NlpSolver> makeSlsqpSolver() { return std::make_shared<SlsqpSolver>(); }

}  // namespace continuum_avoidance
