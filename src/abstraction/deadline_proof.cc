// Proofs of a missed deadline (deadline_proof.h, docs/time_bounds.md): what the formula forces
// at position 0, as windows of steps in which propositional subformulas must hold, refuted by
// mean reachability (MeanReachability) with sd 0 or with the covariance lower bound.

#include "idprtl/deadline_proof.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <tuple>

#include "idprtl/emptiness.h"
#include "idprtl/interrupt.h"

namespace idprtl {
namespace {

using Clock = std::chrono::steady_clock;
using Step = long long;
constexpr Step kInf = kInfiniteBound;

Step Add(Step a, Step b) { return a >= kInf || b >= kInf ? kInf : std::min(kInf, a + b); }

struct OutOfBudget {};

// One needed propositional subformula that no plan can satisfy in its window.
struct Leaf {
  int op = -1;    // the innermost time-bounded operator on the way from the root (named in the detail)
  int node = -1;  // propositional
  Step lo = 0, hi = 0;
  bool covariance = false;   // refuted only with the covariance lower bound
  int fewest = -1;           // sd 0: the first step at which the mean can reach it (> hi), -1 none found
  int scanned = 0;           // ... up to this step
  std::vector<double> sd;    // covariance: the sds of the relaxation
};
using Refutation = std::vector<Leaf>;  // every leaf is needed (an Or refuted on both sides)

class Refuter {
 public:
  Refuter(const Problem& pb, const DeadlineProofOptions& opt)
      : pb_(pb), f_(pb.formula), opt_(opt), reach_(pb, opt.stop), start_(Clock::now()) {
    const int na = static_cast<int>(pb.atoms.size());
    initial_sd_.resize(na);
    for (int i = 0; i < na; ++i) {
      const Eigen::VectorXd& h = pb.atoms[i].h;
      initial_sd_[i] = std::sqrt(std::max(0.0, h.dot(pb.initial.covariance * h)));
    }
    // Under execution.noise: expected the atoms see the expected-noise covariances, which this
    // bound does not cover: sd 0 only (the mean relaxation holds in every mode).
    if (!pb.execution.expected_noise()) bound_ = ComputeCovarianceLowerBound(pb);
  }

  std::optional<Refutation> Refute(int node, Step lo, Step hi, int op) {
    const auto key = std::make_tuple(node, lo, hi, op);
    auto it = memo_.find(key);
    if (it != memo_.end()) return it->second;
    std::optional<Refutation> r = RefuteUncached(node, lo, hi, op);
    memo_[key] = r;
    return r;
  }

  int lp_solves() const { return reach_.lp_solves(); }
  bool Expired() const {
    return opt_.time_budget_seconds > 0 &&
           std::chrono::duration<double>(Clock::now() - start_).count() > opt_.time_budget_seconds;
  }

 private:
  std::optional<Refutation> RefuteUncached(int node, Step lo, Step hi, int op) {
    const FormulaNode& n = f_.node(node);
    if (n.kind == NodeKind::kFalse) return Refutation{};
    if (n.kind == NodeKind::kTrue) return std::nullopt;
    if (f_.IsPropositional(node)) {
      std::optional<Leaf> leaf = CheckLeaf(node, lo, hi, op);
      if (!leaf) return std::nullopt;
      return Refutation{*leaf};
    }
    switch (n.kind) {
      case NodeKind::kAnd: {  // both hold at some t in the window: refuting either suffices
        if (auto r = Refute(n.left, lo, hi, op)) return r;
        return Refute(n.right, lo, hi, op);
      }
      case NodeKind::kOr: {  // either holds: both must be refuted
        auto l = Refute(n.left, lo, hi, op);
        if (!l) return std::nullopt;
        auto r = Refute(n.right, lo, hi, op);
        if (!r) return std::nullopt;
        l->insert(l->end(), r->begin(), r->end());
        return l;
      }
      case NodeKind::kUntil: {
        // f U[a,b] g at t: g at some t + j, a <= j <= b, and f at t + i for every i < j; with
        // a > 0 in particular f at t and at t + a - 1.
        const int o = n.timed() ? node : op;
        if (auto r = Refute(n.right, Add(lo, n.lo), Add(hi, n.hi), o)) return r;
        if (n.lo > 0) {
          if (auto r = Refute(n.left, lo, hi, o)) return r;
          if (n.lo > 1)
            if (auto r = Refute(n.left, Add(lo, n.lo - 1), Add(hi, n.lo - 1), o)) return r;
        }
        return std::nullopt;
      }
      case NodeKind::kRelease: {
        // f R[a,b] g at t: for every j in [a, b], g at t + j or f at some t + i, i < j (the
        // positions a bounded R needs exist: without a loop it holds only if they are <= H).
        // Refuted by one j: here a, and b.
        const int o = n.timed() ? node : op;
        std::vector<Step> js{n.lo};
        if (n.hi != n.lo && n.hi < kInf) js.push_back(n.hi);
        for (Step j : js) {
          auto g = Refute(n.right, Add(lo, j), Add(hi, j), o);
          if (!g) continue;
          if (j == 0) return g;
          auto fr = Refute(n.left, lo, Add(hi, j - 1), o);
          if (!fr) continue;
          g->insert(g->end(), fr->begin(), fr->end());
          return g;
        }
        return std::nullopt;
      }
      default:
        return std::nullopt;
    }
  }

  // The smallest sd (per atom) that a belief of any position in [lo, hi] can have.
  std::vector<double> MinSd(Step lo, Step hi) const {
    const int na = static_cast<int>(pb_.atoms.size());
    std::vector<double> sd(na, INFINITY);
    if (!bound_) return std::vector<double>(na, 0.0);
    const Step stored = static_cast<Step>(bound_->at.size());
    for (Step t = lo; t <= hi; ++t) {
      if (t > stored) {
        for (int i = 0; i < na; ++i) sd[i] = std::min(sd[i], bound_->rest[i]);
        break;
      }
      const std::vector<double>& v = t == 0 ? initial_sd_ : bound_->at[t - 1];
      for (int i = 0; i < na; ++i) sd[i] = std::min(sd[i], v[i]);
    }
    for (double& v : sd)
      if (!std::isfinite(v) || v < 0) v = 0.0;
    return sd;
  }

  MeanReachability::Answer Ask(int steps, int node, const std::vector<double>* sd) {
    if (Expired()) throw OutOfBudget{};
    return sd ? reach_.Reachable(pb_.initial.mean, steps, node, *sd) : reach_.Reachable(pb_.initial.mean, steps, node);
  }

  // p (propositional) at some position in [lo, hi]: the mean of such a position is the mean
  // of a step s <= hi (a loop's later laps repeat earlier steps' means), so every s in [0, hi]
  // is refuted.
  std::optional<Leaf> CheckLeaf(int node, Step lo, Step hi, int op) {
    if (op < 0 || hi >= kInf || hi > opt_.max_steps) return std::nullopt;
    const auto key = std::make_tuple(node, lo, hi);
    auto it = leaves_.find(key);
    if (it != leaves_.end()) {
      if (!it->second) return std::nullopt;
      Leaf l = *it->second;
      l.op = op;
      return l;
    }
    std::optional<Leaf>& out = leaves_[key];
    using A = MeanReachability::Answer;
    int first = -1;  // the first step the mean alone reaches
    for (int s = 0; s <= hi; ++s) {
      const A a = Ask(s, node, nullptr);
      if (a == A::kUnknown) return std::nullopt;
      if (a == A::kReachable) {
        first = s;
        break;
      }
    }
    Leaf leaf;
    leaf.op = op;
    leaf.node = node;
    leaf.lo = lo;
    leaf.hi = hi;
    if (first < 0) {
      // Minimum time; the fewest steps for the detail, as far as the budget allows.
      const int last = static_cast<int>(std::min<Step>(opt_.max_steps, std::max<Step>(2 * hi, hi + 20)));
      leaf.scanned = static_cast<int>(hi);
      try {
        for (int s = static_cast<int>(hi) + 1; s <= last; ++s) {
          const A a = Ask(s, node, nullptr);
          if (a == A::kUnknown) break;
          leaf.scanned = s;
          if (a == A::kReachable) {
            leaf.fewest = s;
            break;
          }
        }
      } catch (const OutOfBudget&) {
        // The proof stands; only the fewest steps are not known.
      }
      out = leaf;
      return out;
    }
    std::vector<double> sd = MinSd(lo, hi);
    if (std::none_of(sd.begin(), sd.end(), [](double v) { return v > 0; })) return std::nullopt;
    for (int s = first; s <= hi; ++s)  // (below `first` even the mean alone cannot)
      if (Ask(s, node, &sd) != A::kUnreachable) return std::nullopt;
    leaf.covariance = true;
    leaf.fewest = first;
    leaf.sd = std::move(sd);
    out = leaf;
    return out;
  }

  const Problem& pb_;
  const Formula& f_;
  DeadlineProofOptions opt_;
  MeanReachability reach_;
  Clock::time_point start_;
  std::vector<double> initial_sd_;
  std::optional<CovarianceLowerBound> bound_;
  std::map<std::tuple<int, Step, Step, int>, std::optional<Refutation>> memo_;
  std::map<std::tuple<int, Step, Step>, std::optional<Leaf>> leaves_;
};

std::string Window(Step lo, Step hi) {
  return lo == hi ? "step " + std::to_string(lo) : "a step in [" + std::to_string(lo) + "," + std::to_string(hi) + "]";
}

std::string LeafText(const Problem& pb, const Leaf& l) {
  std::ostringstream d;
  d.precision(6);
  const std::string p = "`" + pb.NodeString(l.node) + "`";
  d << pb.NodeString(l.op) << ": ";
  if (!l.covariance) {
    if (l.fewest >= 0)
      d << p << " cannot be reached before step " << l.fewest << " (fewest steps " << l.fewest << " > " << l.hi
        << "; needed at " << Window(l.lo, l.hi) << ")";
    else
      d << p << " is reached by no mean within " << l.scanned << " steps (needed at " << Window(l.lo, l.hi) << ")";
    return d.str();
  }
  d << p << " cannot hold at " << Window(l.lo, l.hi) << ": with the covariance lower bound of "
    << (l.lo == l.hi ? "that step" : "those steps") << " (";
  bool first = true;
  for (const Literal& lit : pb.formula.LiteralsUnder(l.node)) {
    if (l.sd[lit.atom] <= 0) continue;
    d << (first ? "" : ", ") << "sd of " << pb.atoms[lit.atom].name << " >= " << l.sd[lit.atom];
    first = false;
  }
  d << ") no mean reachable within " << l.hi << " steps satisfies it (the mean alone reaches it at step " << l.fewest
    << ")";
  return d.str();
}

}  // namespace

DeadlineProof ProveMissedDeadline(const Problem& pb, const DeadlineProofOptions& opt) {
  const Clock::time_point start = Clock::now();
  DeadlineProof out;
  Refuter refuter(pb, opt);
  std::optional<Refutation> r;
  try {
    r = refuter.Refute(pb.formula.root(), 0, 0, -1);
  } catch (const OutOfBudget&) {
    out.message = "the time budget of the deadline proof ran out";
  }
  out.lp_solves = refuter.lp_solves();
  out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (!r || r->empty()) {
    if (out.message.empty())
      out.message = "no deadline forced at step 0 is missed by mean reachability (" + std::to_string(out.lp_solves) +
                    " LPs)";
    return out;
  }
  out.proved = true;
  const bool covariance = std::any_of(r->begin(), r->end(), [](const Leaf& l) { return l.covariance; });
  out.proof = covariance ? "covariance-lower-bound" : "minimum-time";
  std::string detail;
  for (const Leaf& l : *r) detail += (detail.empty() ? "" : "; ") + LeafText(pb, l);
  if (r->size() > 1) detail = "every alternative misses its deadline: " + detail;
  out.proof_detail = detail + " (mean-reachability LPs over the input and state bounds from the initial mean, " +
                     std::to_string(out.lp_solves) + " LPs, docs/time_bounds.md)";
  out.message = covariance ? "no belief of any plan can meet a deadline of the formula (covariance lower bound)"
                           : "no plan can meet a deadline of the formula (minimum time)";
  return out;
}

}  // namespace idprtl
