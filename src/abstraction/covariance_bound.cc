// A proven lower bound on every plan's covariance (docs/discrete_layer.md, "Covariance lower
// bound"). The MLO covariance update S' = Riccati(S, W) is monotone in S and in W, so with
// W_min <= W(m) everywhere, S_lb[k+1] = Riccati(S_lb[k], W_min), S_lb[0] = S0 satisfies
// S_lb[k] <= S_k for every plan, and h' S_k h >= min_{j >= 1} h' S_lb[j] h for k >= 1.
//
// W_min: with constant noise W itself, and S_lb[k] is then every plan's covariance exactly
// (computed by the very BeliefDynamics step the verifier uses). With state-dependent noise no
// lower bound is proven here (an interval evaluation of the expressions would give one):
// the bound is 0, i.e. no tightening. Under `closed_loop` chances (the closed-loop issue) the
// atoms see S + D with D PSD, so S + D >= S >= S_lb and the same bound stays sound.

#include <algorithm>
#include <cmath>

#include "idprtl/belief.h"
#include "idprtl/emptiness.h"

namespace idprtl {

std::vector<double> CovarianceLowerBoundSd(const Problem& problem, std::string* how) {
  std::vector<double> sd(problem.atoms.size(), 0.0);
  if (problem.system.noise.state_dependent()) {
    if (how) *how = "state-dependent noise: no lower bound on W is proven, no tightening";
    return sd;
  }
  BeliefDynamics dyn(problem);
  const int n = problem.system.n();
  std::vector<double> best(problem.atoms.size(), INFINITY);
  Eigen::MatrixXd S = problem.initial.covariance, next(n, n);
  const Eigen::VectorXd mean = problem.initial.mean;  // constant noise: the mean is irrelevant
  bool converged = false;
  constexpr int kMaxSteps = 20000;
  for (int k = 1; k <= kMaxSteps; ++k) {
    dyn.CovarianceStep(S, mean, &next);
    for (size_t i = 0; i < problem.atoms.size(); ++i) {
      const Eigen::VectorXd& h = problem.atoms[i].h;
      best[i] = std::min(best[i], h.dot(next * h));
    }
    const double scale = std::max(1e-300, next.cwiseAbs().maxCoeff());
    const double change = (next - S).cwiseAbs().maxCoeff() / scale;
    S = next;
    if (change < 1e-12) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    if (how) *how = "the covariance recursion did not converge within 20000 steps: no tightening";
    return sd;
  }
  // The recursion has converged to its fixed point (relative change < 1e-12 per step, and it
  // contracts geometrically there); the factor keeps a margin far above the drift left and
  // above the rounding of sqrt(h'Sh).
  for (size_t i = 0; i < sd.size(); ++i)
    sd[i] = std::isfinite(best[i]) && best[i] > 0 ? std::sqrt(best[i]) * (1.0 - 1e-6) : 0.0;
  if (how) *how = "constant noise: W_min = W, the covariances of every plan (exact)";
  return sd;
}

}  // namespace idprtl
