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
#include "idprtl/covariance_tests.h"
#include "idprtl/emptiness.h"
#include "idprtl/error.h"

namespace idprtl {
namespace {

using internal::Interval;
using internal::IntervalExpression;

constexpr int kMaxSteps = 20000;   // of the recursions, at most
constexpr int kStoredSteps = 512;  // steps kept one by one (CovarianceLowerBound::at)
constexpr int kBisections = 400;   // boxes evaluated per noise expression

// The region a valid plan's means lie in: state_bounds widened by their tolerance, outward.
std::vector<Interval> MeanBox(const Problem& pb) {
  std::vector<Interval> box;
  const StateBounds& sb = pb.state_bounds;
  for (int i = 0; i < pb.system.n(); ++i) {
    const double lo = sb.lower(i), hi = sb.upper(i);
    Interval v;
    v.lo = std::isfinite(lo) ? std::nextafter(lo - 2 * sb.Slack(i, lo), -INFINITY) : -INFINITY;
    v.hi = std::isfinite(hi) ? std::nextafter(hi + 2 * sb.Slack(i, hi), INFINITY) : INFINITY;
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
    os.precision(6);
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
  const Eigen::VectorXd mean = problem.initial.mean;  // constant (lower-bound) noise: the mean is irrelevant
  auto quad = [&](const Eigen::MatrixXd& M, std::vector<double>* v) {
    v->resize(na);
    for (size_t i = 0; i < na; ++i) (*v)[i] = problem.atoms[i].h.dot(M * problem.atoms[i].h);
  };
  // Two recursions: S from S0 (every plan's S_k is above it, step by step) and Z from 0. The
  // map is monotone and Z_1 = f(0) >= 0 = Z_0, so Z_k is non-decreasing; S_0 >= Z_0 gives
  // S_j >= Z_j >= Z_K for every j >= K. Z_K is a bound on everything after step K whatever
  // the speed of convergence: no per-step convergence test is needed for soundness (a slow
  // contraction passes a 1e-12 per-step test far from its limit, and a test against the
  // largest entry lets a state of variance 1e12 hide one that still changes).
  Eigen::MatrixXd S = problem.initial.covariance, Z = Eigen::MatrixXd::Zero(n, n), next(n, n), prev_S, prev_Z;
  std::vector<double> v, tail_min(na, INFINITY), all(na, INFINITY);
  std::vector<std::vector<double>> at;
  int K = 0;
  for (int k = 1; k <= kMaxSteps; ++k) {
    prev_S = S;
    prev_Z = Z;
    dyn.CovarianceStep(S, mean, &next);
    S = next;
    dyn.CovarianceStep(Z, mean, &next);
    Z = next;
    K = k;
    quad(S, &v);
    for (size_t i = 0; i < na; ++i) {
      all[i] = std::min(all[i], v[i]);
      if (k > kStoredSteps) tail_min[i] = std::min(tail_min[i], v[i]);
    }
    if (k <= kStoredSteps) at.push_back(v);
    // Stop where Z is as good as it gets: S and Z have met (scaled, covariance_tests.h) and Z
    // has settled, or, past the stored steps, Z no longer moves. (Met alone is not enough:
    // from S0 = 0 they meet at step 1, and Z_1 is a poor bound on a covariance that still
    // grows for hundreds of steps; a 1-state filter from a known start, x2 of
    // tests/data/specs/scale/unmeasured_hides_growing.yaml alone, lost its proof that way.)
    if (ScaledChange(S, Z) < 1e-9 && ScaledChange(Z, prev_Z) < 1e-9) break;
    if (k >= kStoredSteps && ScaledChange(Z, prev_Z) < 1e-13) break;
  }
  // Bounds on sqrt(h' S_j h) for every j >= K, per atom the largest that holds:
  //  - Z_K (always);
  //  - S_K itself where the recursion is non-decreasing there, S_{K+1} >= S_K;
  //  - L, the Schur complement of S_K onto the coordinates that no longer move (zero
  //    elsewhere), when f(L) >= L: L <= S_K, so S_{K+j} >= f^j(L) >= L (a state never
  //    measured keeps its variance this way while another still falls).
  std::vector<double> tail;
  quad(Z, &tail);
  dyn.CovarianceStep(S, mean, &next);
  auto raise = [&](const Eigen::MatrixXd& L) {
    quad(L, &v);
    for (size_t i = 0; i < na; ++i) tail[i] = std::max(tail[i], v[i]);
  };
  if (PsdOrderScaled(next, S, 0.0)) raise(S);
  {
    std::vector<int> settled, moving;
    for (int i = 0; i < n; ++i) {
      const double d = std::abs(next(i, i) - S(i, i)), s = std::max(next(i, i), S(i, i));
      (d <= 1e-12 * s ? settled : moving).push_back(i);
    }
    if (!settled.empty() && !moving.empty()) {
      const int a = static_cast<int>(settled.size()), b = static_cast<int>(moving.size());
      Eigen::MatrixXd Saa(a, a), Sab(a, b), Sbb(b, b);
      for (int i = 0; i < a; ++i) {
        for (int j = 0; j < a; ++j) Saa(i, j) = S(settled[i], settled[j]);
        for (int j = 0; j < b; ++j) Sab(i, j) = S(settled[i], moving[j]);
      }
      for (int i = 0; i < b; ++i)
        for (int j = 0; j < b; ++j) Sbb(i, j) = S(moving[i], moving[j]);
      // Schur complement Saa - Sab Sbb^+ Sba (pseudo-inverse: Sbb may be singular).
      const Eigen::MatrixXd schur = Saa - Sab * Sbb.completeOrthogonalDecomposition().pseudoInverse() * Sab.transpose();
      Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
      for (int i = 0; i < a; ++i)
        for (int j = 0; j < a; ++j) L(settled[i], settled[j]) = 0.5 * (schur(i, j) + schur(j, i));
      L *= 1.0 - 1e-9;  // below S_K with room for the rounding of the complement
      Eigen::MatrixXd fL(n, n);
      dyn.CovarianceStep(L, mean, &fL);
      if (IsPositiveSemidefiniteScaled(S - L, 0.0) && PsdOrderScaled(fL, L, 0.0)) raise(L);
    }
  }
  std::vector<double> rest(na);
  for (size_t i = 0; i < na; ++i) {
    rest[i] = std::min(tail_min[i], tail[i]);
    all[i] = std::min(all[i], tail[i]);
  }
  // Every value above is a bound (no convergence is assumed); the factor keeps a margin above
  // the rounding of sqrt(h'Sh) (and, with W_min, of a recursion other than the plan's).
  auto sd = [](double x) { return std::isfinite(x) && x > 0 ? std::sqrt(x) * (1.0 - 1e-6) : 0.0; };
  for (auto& row : at)
    for (double& x : row) x = sd(x);
  for (size_t i = 0; i < na; ++i) out.rest[i] = sd(rest[i]), out.all[i] = sd(all[i]);
  out.at = std::move(at);
  out.steps = K;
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
