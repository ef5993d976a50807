// A proven lower bound on every plan's covariance (docs/discrete_layer.md, "Covariance lower
// bound"). The MLO covariance update S' = Riccati(S, W) is monotone in S and in W (more
// measurement noise, more covariance), so with W_min <= W(m) at every mean a plan can measure
// at, S_lb[k+1] = Riccati(S_lb[k], W_min), S_lb[0] = S0 satisfies S_lb[k] <= S_k for every
// plan and every k: h' S_k h >= h' S_lb[k] h.
//
// W_min: with constant noise W itself, and S_lb[k] is then every plan's covariance exactly
// (computed by the very BeliefDynamics step the verifier uses). With state-dependent noise
// (a diagonal of expressions, evaluated at the predicted mean m[k+1], which a valid plan keeps
// inside state_bounds up to their tolerance) each entry is bounded from below by interval
// evaluation of its expression over the state bounds (interval_expr.h), refined by bisecting
// the box; an entry without a positive proven bound (an unsupported function, an unbounded
// expression) leaves the whole bound at 0, i.e. no tightening. Under `closed_loop` chances
// the atoms see S + D with D PSD, so S + D >= S >= S_lb and the same bound stays sound.

#include <algorithm>
#include <cmath>
#include <queue>
#include <random>
#include <sstream>

#include "abstraction/interval_expr.h"
#include "idprtl/belief.h"
#include "idprtl/emptiness.h"
#include "idprtl/error.h"

namespace idprtl {
namespace {

using internal::Interval;
using internal::IntervalExpression;

constexpr int kMaxSteps = 20000;   // of the recursion, until it converges
constexpr int kStoredSteps = 512;  // steps kept one by one (CovarianceLowerBound::at)
constexpr int kBisections = 400;   // boxes evaluated per noise expression

// The region a valid plan's means lie in: state_bounds widened by their tolerance, outward.
std::vector<Interval> MeanBox(const Problem& pb) {
  std::vector<Interval> box;
  const double tol = StateBounds::kTolerance;
  for (int i = 0; i < pb.system.n(); ++i) {
    const double lo = pb.state_bounds.lower(i), hi = pb.state_bounds.upper(i);
    Interval v;
    v.lo = std::isfinite(lo) ? std::nextafter(lo - 2 * tol * (1 + std::abs(lo)), -INFINITY) : -INFINITY;
    v.hi = std::isfinite(hi) ? std::nextafter(hi + 2 * tol * (1 + std::abs(hi)), INFINITY) : INFINITY;
    box.push_back(v);
  }
  return box;
}

// The smallest value of `e` over `box`, from below: best-first bisection of the widest bounded
// coordinate the expression uses, each box bounded by interval evaluation.
double LowerBoundOver(const IntervalExpression& e, const std::vector<Interval>& box) {
  using Entry = std::pair<double, std::vector<Interval>>;
  auto cmp = [](const Entry& a, const Entry& b) { return a.first > b.first; };
  std::priority_queue<Entry, std::vector<Entry>, decltype(cmp)> open(cmp);
  auto push = [&](std::vector<Interval> b) {
    const Interval v = e.Evaluate(b);
    open.push({v.lo > v.hi ? INFINITY : v.lo, std::move(b)});  // empty: only NaN there
  };
  push(box);
  for (int evaluations = 1; evaluations + 2 <= kBisections;) {
    Entry top = open.top();
    int widest = -1;
    double width = 0.0;
    for (int v : e.variables()) {
      const double w = top.second[v].hi - top.second[v].lo;
      if (std::isfinite(w) && w > width) widest = v, width = w;
    }
    if (widest < 0 || !std::isfinite(top.first)) break;
    open.pop();
    const double mid = 0.5 * (top.second[widest].lo + top.second[widest].hi);
    std::vector<Interval> left = top.second, right = top.second;
    left[widest].hi = mid;
    right[widest].lo = mid;
    push(std::move(left));
    push(std::move(right));
    evaluations += 2;
  }
  return open.top().first;
}

}  // namespace

std::optional<Eigen::VectorXd> NoiseLowerBound(const Problem& pb, std::string* how) {
  const NoiseModel& noise = pb.system.noise;
  if (!noise.state_dependent()) {
    Eigen::MatrixXd W;
    noise.Evaluate(pb.initial.mean, &W);
    if (how) *how = "constant noise";
    return W.diagonal();
  }
  const std::vector<std::string>& ex = noise.expressions();
  const std::vector<Interval> box = MeanBox(pb);
  std::vector<IntervalExpression> parsed;
  for (size_t i = 0; i < ex.size(); ++i) {
    std::string why;
    auto e = IntervalExpression::Parse(ex[i], pb.system.state_names, &why);
    if (!e) {
      if (how) *how = "noise entry " + std::to_string(i) + " '" + ex[i] + "': " + why;
      return std::nullopt;
    }
    parsed.push_back(std::move(*e));
  }
  // The parse must be muParser's: compare both at points of the box (a guard against any
  // difference of grammar; the values agree to rounding).
  std::mt19937_64 rng(12345);
  const int n = pb.system.n();
  Eigen::VectorXd x(n);
  Eigen::MatrixXd W;
  for (int sample = 0; sample < 64; ++sample) {
    std::vector<double> xs(n);
    for (int j = 0; j < n; ++j) {
      const double lo = pb.state_bounds.lower(j), hi = pb.state_bounds.upper(j);
      const double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
      if (std::isfinite(lo) && std::isfinite(hi)) xs[j] = lo + u * (hi - lo);
      else if (std::isfinite(lo)) xs[j] = lo + 10 * u;
      else if (std::isfinite(hi)) xs[j] = hi - 10 * u;
      else xs[j] = 20 * u - 10;
      x(j) = xs[j];
    }
    try {
      noise.Evaluate(x, &W);
    } catch (const SpecError&) {
      continue;  // a variance that is not positive there: no plan measures at x
    }
    for (size_t i = 0; i < parsed.size(); ++i) {
      const double mine = parsed[i].EvaluatePoint(xs), theirs = W(i, i);
      if (!(std::abs(mine - theirs) <= 1e-12 * (1 + std::abs(theirs)))) {
        if (how) *how = "noise entry " + std::to_string(i) + " '" + ex[i] + "': the interval parser differs from muParser";
        return std::nullopt;
      }
    }
  }
  Eigen::VectorXd lb(ex.size());
  for (size_t i = 0; i < parsed.size(); ++i) {
    lb(i) = LowerBoundOver(parsed[i], box);
    if (!(lb(i) > 0) || !std::isfinite(lb(i))) {
      if (how) *how = "noise entry " + std::to_string(i) + " '" + ex[i] + "': no positive lower bound over the state bounds";
      return std::nullopt;
    }
  }
  if (how) {
    std::ostringstream os;
    os.precision(4);
    os << "state-dependent noise: W >= diag(";
    for (Eigen::Index i = 0; i < lb.size(); ++i) os << (i ? ", " : "") << lb(i);
    os << ") over the state bounds, by interval evaluation";
    *how = os.str();
  }
  return lb;
}

CovarianceLowerBound ComputeCovarianceLowerBound(const Problem& problem) {
  CovarianceLowerBound out;
  const size_t na = problem.atoms.size();
  out.rest.assign(na, 0.0);
  out.all.assign(na, 0.0);
  std::string why;
  const std::optional<Eigen::VectorXd> wmin = NoiseLowerBound(problem, &why);
  if (!wmin) {
    out.how = why + ": no lower bound on W, no tightening";
    return out;
  }
  LinearSystem sys = problem.system;
  if (problem.system.noise.state_dependent()) sys.noise = NoiseModel(Eigen::MatrixXd(wmin->asDiagonal()));
  BeliefDynamics dyn(sys);
  const int n = problem.system.n();
  Eigen::MatrixXd S = problem.initial.covariance, next(n, n);
  const Eigen::VectorXd mean = problem.initial.mean;  // constant (lower-bound) noise: the mean is irrelevant
  std::vector<double> rest(na, INFINITY), all(na, INFINITY);
  std::vector<std::vector<double>> at;
  bool converged = false;
  for (int k = 1; k <= kMaxSteps; ++k) {
    dyn.CovarianceStep(S, mean, &next);
    std::vector<double> v(na);
    for (size_t i = 0; i < na; ++i) {
      const Eigen::VectorXd& h = problem.atoms[i].h;
      v[i] = h.dot(next * h);
      all[i] = std::min(all[i], v[i]);
      if (k > kStoredSteps) rest[i] = std::min(rest[i], v[i]);
    }
    if (k <= kStoredSteps) at.push_back(v);
    const double scale = std::max(1e-300, next.cwiseAbs().maxCoeff());
    const double change = (next - S).cwiseAbs().maxCoeff() / scale;
    S = next;
    if (change < 1e-12) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    out.how = "the covariance recursion did not converge within 20000 steps: no tightening";
    return out;
  }
  // The recursion has converged to its fixed point (relative change < 1e-12 per step, and it
  // contracts geometrically there); the factor keeps a margin far above the drift left and
  // above the rounding of sqrt(h'Sh) (and, with W_min, of a recursion other than the plan's).
  auto sd = [](double v) { return std::isfinite(v) && v > 0 ? std::sqrt(v) * (1.0 - 1e-6) : 0.0; };
  if (static_cast<int>(at.size()) < kStoredSteps) rest = at.back();  // converged there
  for (auto& v : at)
    for (double& x : v) x = sd(x);
  for (size_t i = 0; i < na; ++i) out.rest[i] = sd(rest[i]), out.all[i] = sd(all[i]);
  out.at = std::move(at);
  out.how = problem.system.noise.state_dependent()
                ? why + "; S_lb[k] = Riccati(S_lb[k-1], W_min)"
                : "constant noise: W_min = W, the covariances of every plan (exact)";
  return out;
}

std::vector<double> CovarianceLowerBoundSd(const Problem& problem, std::string* how) {
  CovarianceLowerBound b = ComputeCovarianceLowerBound(problem);
  if (how) *how = b.how;
  return b.all;
}

}  // namespace idprtl
