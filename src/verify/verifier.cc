// The plan verifier (contract: spec-format.md, "Semantics").
//
// The run of a plan with a loop is: positions 0..l-1, then laps of positions l..H-1 whose
// means repeat exactly and whose covariances follow the Riccati recursion lap after lap (W
// at the periodic means). Laps are unrolled until the lap-start covariance has converged
// (relative change below 1e-13); the last lap is then taken as repeating forever, and the
// formula is evaluated on that lasso by the LTL evaluator.

#include <cmath>
#include <sstream>

#include "idprtl/belief.h"
#include "idprtl/control.h"
#include "idprtl/covariance_tests.h"
#include "idprtl/error.h"
#include "idprtl/ltl.h"
#include "idprtl/verify.h"

namespace idprtl {
namespace {

std::string Num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

std::string VecStr(const Eigen::VectorXd& v, const std::vector<std::string>& names) {
  std::ostringstream os;
  os.precision(6);
  os << "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double x = std::abs(v(i)) < 1e-12 ? 0.0 : v(i);  // print round-off as 0
    os << (i ? ", " : "") << (i < (Eigen::Index)names.size() ? names[i] + "=" : "") << x;
  }
  os << ")";
  return os.str();
}

double RelDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

// The run's positions and their literal truth (on the chance covariance: S under mlo, S + D
// under closed_loop); beliefs are recomputed on demand from the lap starts. The laps come from
// UnrollLaps (control.h), the code the search's loop check uses too.
class Run {
 public:
  struct InputFailure {
    int step = -1, lap = 0, row = 0;
    double violation = 0.0;
  };

  Run(const Problem& pb, const Plan& plan, const std::vector<Belief>& beliefs,
      const std::vector<Eigen::MatrixXd>& estimates, const ChanceModel& chance,
      const VerifyOptions& opt, bool use_lap_rule, decltype(LapOptions::step) step)
      : pb_(pb), plan_(plan), beliefs_(beliefs), estimates_(estimates), chance_(chance),
        dyn_(pb), H_(plan.steps()), step_(std::move(step)) {
    nlits_ = 2 * static_cast<int>(pb.atoms.size());
    Eigen::MatrixXd sum;
    if (!plan.loop_start) {
      for (int k = 0; k <= H_; ++k) {
        chance_.Covariance(beliefs[k].covariance, Estimate(k), &sum);
        Record(beliefs[k].mean, sum);
      }
      length_ = H_ + 1;
      return;
    }
    l_ = *plan.loop_start;
    period_ = H_ - l_;
    for (int k = 0; k < l_; ++k) {
      chance_.Covariance(beliefs[k].covariance, Estimate(k), &sum);
      Record(beliefs[k].mean, sum);
    }
    rule_applicable_ = use_lap_rule && !step_ && LapStartsNoLessCertain(beliefs[l_].covariance,
                                                              beliefs[H_].covariance);
    LapOptions lo;
    lo.max_laps = opt.max_laps;
    lo.convergence_tolerance = opt.convergence_tolerance;
    lo.use_lap_rule = use_lap_rule;
    lo.step = step_;
    unrolling_ = UnrollLaps(chance_, dyn_, beliefs, estimates, l_, lo, [&](const LapPosition& at) {
      if (at.step == l_) lap_starts_.push_back({*at.covariance, *at.estimate, at.bound});
      // The executed input's back-off on the laps after the first (the first is the plan's
      // own steps, checked with the inputs).
      if (at.lap >= 2 && chance_.closed_loop()) {
        int row = 0;
        double v = 0.0;
        if (!chance_.InputsHold(plan_.inputs[at.step], *at.estimate, &row, &v)) {
          input_failure_ = InputFailure{at.step, at.lap, row, v};
          return false;
        }
      }
      Record(*at.mean, *at.chance);
      return true;
    });
    laps_ = unrolling_.laps;
    length_ = l_ + laps_ * period_;
  }

  int length() const { return length_; }
  std::optional<int> loop() const {
    if (!plan_.loop_start) return std::nullopt;
    return l_ + (unrolling_.repeating_lap - 1) * period_;
  }
  bool converged() const { return !plan_.loop_start || unrolling_.complete(); }
  const std::optional<InputFailure>& input_failure() const { return input_failure_; }
  LapUnrolling::Rule rule() const { return unrolling_.rule; }
  // The lap rule was applied (S[H] <= S[l]): then a failure here decides nothing.
  bool ruled() const { return plan_.loop_start && rule_applicable_; }
  int laps() const { return laps_; }
  bool Lit(const Literal& lit, int pos) const {
    return truth_[static_cast<size_t>(pos) * nlits_ + 2 * lit.atom + (lit.negated ? 1 : 0)];
  }

  // Plan step and lap of a run position.
  std::pair<int, int> StepOf(int pos) const {
    if (!plan_.loop_start || pos < l_) return {pos, 0};
    return {l_ + (pos - l_) % period_, 1 + (pos - l_) / period_};
  }

  // The belief at a run position, with the chance covariance as its covariance.
  Belief BeliefAt(int pos) const {
    auto [step, lap] = StepOf(pos);
    if (lap <= 0) return {beliefs_[step].mean, chance_.Covariance(beliefs_[step].covariance, Estimate(step))};
    const LapStart& start = lap_starts_[lap - 1];
    Eigen::MatrixXd S = start.S, D = start.D, S2, D2;
    const Eigen::MatrixXd& Acl = chance_.closed_loop_matrix();
    for (int k = l_; k < step; ++k) {
      if (start.bound) {  // as UnrollLaps' bound laps: S of lap 1, D by BoundedCorrections
        if (bounds_.empty()) bounds_ = BoundedCorrections(dyn_, beliefs_, l_);
        S2 = beliefs_[k + 1].covariance;
        D2 = Acl * D * Acl.transpose() + bounds_[k];
        D2 = (0.5 * (D2 + D2.transpose())).eval();
      } else if (step_) {
        step_(S, D, beliefs_[k + 1].mean, &S2, &D2);
      } else {
        dyn_.CovarianceStep(S, beliefs_[k + 1].mean, &S2);
        if (chance_.closed_loop()) chance_.EstimateStep(D, S, S2, &D2);
        else D2 = D;
      }
      S.swap(S2);
      D.swap(D2);
    }
    return {beliefs_[step].mean, chance_.Covariance(S, D)};
  }

  std::string Where(int pos) const {
    if (pos >= length_) return "after the last step";
    auto [step, lap] = StepOf(pos);
    std::string s = "step " + std::to_string(step);
    if (lap >= 1 && laps_ > 1) s += " (lap " + std::to_string(lap) + " of the loop)";
    return s;
  }

 private:
  struct LapStart {
    Eigen::MatrixXd S, D;
    bool bound = false;
  };
  const Eigen::MatrixXd& Estimate(int k) const {
    if (estimates_.empty()) {
      if (zero_.size() == 0) zero_ = Eigen::MatrixXd::Zero(pb_.system.n(), pb_.system.n());
      return zero_;
    }
    return estimates_[k];
  }
  void Record(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance) {
    for (size_t a = 0; a < pb_.atoms.size(); ++a) {
      truth_.push_back(LiteralHolds(pb_.atoms[a], false, mean, covariance));
      truth_.push_back(LiteralHolds(pb_.atoms[a], true, mean, covariance));
    }
  }

  const Problem& pb_;
  const Plan& plan_;
  const std::vector<Belief>& beliefs_;
  const std::vector<Eigen::MatrixXd>& estimates_;
  const ChanceModel& chance_;
  BeliefDynamics dyn_;
  int H_, l_ = 0, period_ = 0, laps_ = 0, nlits_ = 0, length_ = 0;
  bool rule_applicable_ = false;
  LapUnrolling unrolling_;
  std::optional<InputFailure> input_failure_;
  std::vector<char> truth_;
  std::vector<LapStart> lap_starts_;
  mutable Eigen::MatrixXd zero_;
  mutable std::vector<Eigen::MatrixXd> bounds_;
  decltype(LapOptions::step) step_;  // the laps' recursion (empty: the contract's)
};

// Explains why `node` is false at `pos`, in words, filling the violation.
class Explainer {
 public:
  Explainer(const Problem& pb, const Run& run, const LassoEvaluation& ev)
      : pb_(pb), run_(run), ev_(ev), names_(pb.AtomNames()) {}

  std::string Explain(int node, int pos, Violation* v) {
    const Formula& f = pb_.formula;
    const FormulaNode& n = f.node(node);
    const int P = ev_.length();
    auto holds = [&](int id, int p) { return ev_.Holds(id, p); };
    if (pos >= P) {
      v->position = -1;
      return "the plan has no loop and ends before '" + pb_.NodeString(node) +
             "' is settled (a plan without loop must satisfy the formula for every continuation)";
    }
    if (f.IsPropositional(node)) return ExplainState(node, pos, v);
    if ((n.kind == NodeKind::kUntil || n.kind == NodeKind::kRelease) && n.timed()) return ExplainTimed(node, pos, v);
    switch (n.kind) {
      case NodeKind::kAnd:
        return Explain(holds(n.left, pos) ? n.right : n.left, pos, v);
      case NodeKind::kOr: {
        std::string a = Explain(n.left, pos, v);
        return "neither side of '" + pb_.NodeString(node) + "' holds at " + run_.Where(pos) +
               "; first: " + a;
      }
      case NodeKind::kUntil: {
        const bool eventually = f.node(n.left).kind == NodeKind::kTrue;
        std::vector<char> seen(P + 1, 0);
        int p = pos;
        while (!seen[p]) {
          seen[p] = 1;
          if (p >= P) {
            std::string what = eventually ? "'" + pb_.NodeString(n.right) + "' never holds"
                                          : "'" + pb_.NodeString(node) + "' is unfulfilled";
            v->position = -1;
            return what + " by the end of the plan (from " + run_.Where(pos) +
                   " on; a plan without loop must fulfil U / F within its steps)";
          }
          if (!holds(n.left, p)) {
            return "'" + pb_.NodeString(node) + "' fails: '" + pb_.NodeString(n.left) +
                   "' stops holding at " + run_.Where(p) + " before '" + pb_.NodeString(n.right) +
                   "' holds: " + Explain(n.left, p, v);
          }
          p = ev_.Next(p);
        }
        // Went round the loop without the right side holding.
        std::string s = "'" + pb_.NodeString(n.right) + "' never holds from " + run_.Where(pos) +
                        " on, through the loop forever";
        // The propositional part of the right side (all of it, or the propositional
        // conjuncts of a conjunction such as `pole1 & F pole2`).
        int core = -1;
        if (f.IsPropositional(n.right)) {
          core = n.right;
        } else {
          std::vector<int> stack{n.right};
          while (!stack.empty()) {
            int c = stack.back();
            stack.pop_back();
            const FormulaNode& cn = f.node(c);
            if (f.IsPropositional(c)) core = core < 0 ? c : pb_.formula.node(core).kind == NodeKind::kTrue ? c : core;
            else if (cn.kind == NodeKind::kAnd) stack.insert(stack.end(), {cn.right, cn.left});
            if (core >= 0) break;
          }
        }
        bool core_ever = false;
        for (int q = 0; core >= 0 && q < P && !core_ever; ++q) core_ever = ev_.Holds(core, q);
        if (core >= 0 && !core_ever) {
          // Closest approach: the position where the propositional part misses by the least.
          int best = -1;
          double best_margin = -1e300;
          for (int q = 0; q < P; ++q) {
            double mgn = BestMargin(core, q);
            if (mgn > best_margin) best_margin = mgn, best = q;
          }
          if (best >= 0) {
            if (core != n.right) s += "; '" + pb_.NodeString(core) + "' never holds";
            s += "; closest: " + ExplainState(core, best, v);
          }
        } else if (ev_.loop_start()) {
          // It fails in particular where the repeating lap starts: say why there.
          s += "; for instance " + Explain(n.right, *ev_.loop_start(), v);
        }
        return s;
      }
      case NodeKind::kRelease: {
        std::vector<char> seen(P + 1, 0);
        int p = pos;
        while (!seen[p]) {
          seen[p] = 1;
          if (p >= P) break;
          if (!holds(n.right, p)) {
            const bool always = f.node(n.left).kind == NodeKind::kFalse;
            std::string head = always ? "'" + pb_.NodeString(node) + "' fails at " + run_.Where(p)
                                      : "'" + pb_.NodeString(node) + "' fails: '" +
                                            pb_.NodeString(n.right) + "' breaks at " +
                                            run_.Where(p) + " before release";
            return head + ": " + Explain(n.right, p, v);
          }
          if (holds(n.left, p)) break;  // released (cannot happen when false)
          p = ev_.Next(p);
        }
        v->position = -1;
        return "'" + pb_.NodeString(node) +
               "' is not released by the end of the plan (a plan without loop must satisfy G / R "
               "for every continuation: add a loop)";
      }
      default: return "'" + pb_.NodeString(node) + "' fails at " + run_.Where(pos);
    }
  }

 private:
  // A timed U / R (spec v1.2) false at `pos`: its window walked along the run's positions.
  std::string ExplainTimed(int node, int pos, Violation* v) {
    const Formula& f = pb_.formula;
    const FormulaNode& n = f.node(node);
    const int P = ev_.length();
    const bool until = n.kind == NodeKind::kUntil;
    std::string head = "'";
    head += pb_.NodeString(node);
    head += "' fails at ";
    head += run_.Where(pos);
    // Past a loop every position repeats: two laps' worth past the window's start decide.
    const long long last = std::min<long long>(n.hi, static_cast<long long>(n.lo) + 2LL * P + 2);
    int p = pos;
    std::vector<char> in_window(P, 0);  // the window's positions walked (U: up to where f fails)
    for (long long j = 0; j <= last; ++j, p = ev_.Next(p)) {
      if (p >= P) {
        v->position = -1;
        return head + ": its window [" + std::to_string(n.lo) + "," +
               (n.hi == kInfiniteBound ? std::string("inf") : std::to_string(n.hi)) +
               "] reaches past the end of the plan (a plan without loop must settle a time bound within its steps)";
      }
      if (j >= n.lo) in_window[p] = 1;
      if (until) {
        if (j >= n.lo && ev_.Holds(n.right, p)) break;  // (cannot happen: the node is false)
        if (!ev_.Holds(n.left, p))
          return head + ": '" + pb_.NodeString(n.left) + "' stops holding at " + run_.Where(p) + " before '" +
                 pb_.NodeString(n.right) + "' holds in its window: " + Explain(n.left, p, v);
      } else {
        if (j >= n.lo && !ev_.Holds(n.right, p))
          return head + ": '" + pb_.NodeString(n.right) + "' breaks at " + run_.Where(p) + ", inside its window" +
                 (f.node(n.left).kind == NodeKind::kFalse ? "" : " before release") + ": " + Explain(n.right, p, v);
        if (ev_.Holds(n.left, p)) break;  // released (cannot happen: the node is false)
      }
    }
    std::string s = head + ": '" + pb_.NodeString(n.right) + "' holds at none of the steps of its window";
    // The closest approach in the window (a propositional right side), else its first step.
    int shown = -1;
    double best = -1e300;
    for (int q = 0; q < P; ++q) {
      if (!in_window[q]) continue;
      const double m = f.IsPropositional(n.right) ? BestMargin(n.right, q) : 0.0;
      if (shown < 0 || m > best) shown = q, best = m;
    }
    if (shown >= 0) s += "; closest: " + Explain(n.right, shown, v);
    return s;
  }

  double BestMargin(int node, int pos) const { return RobustnessAtBelief(pb_, node, run_.BeliefAt(pos)); }

  // Why a propositional node is false at a position: descend to the literal that decides
  // (the worst conjunct, the best disjunct) and give its numbers.
  std::string ExplainState(int node, int pos, Violation* v) {
    const Formula& f = pb_.formula;
    Belief b = run_.BeliefAt(pos);
    std::string prefix;
    int cur = node;
    for (;;) {
      const FormulaNode& n = f.node(cur);
      if (n.kind == NodeKind::kAnd) {
        cur = RobustnessAtBelief(pb_, n.left, b) <= RobustnessAtBelief(pb_, n.right, b) ? n.left : n.right;
      } else if (n.kind == NodeKind::kOr) {
        if (prefix.empty())
          prefix.append("'").append(pb_.NodeString(cur)).append("' is false; closest: ");
        cur = RobustnessAtBelief(pb_, n.left, b) >= RobustnessAtBelief(pb_, n.right, b) ? n.left : n.right;
      } else {
        break;
      }
    }
    auto [step, lap] = run_.StepOf(pos);
    v->position = step;
    v->lap = lap;
    const FormulaNode& n = f.node(cur);
    if (n.kind != NodeKind::kLiteral) return prefix + "'" + pb_.NodeString(cur) + "' is false at " + run_.Where(pos);
    const Literal best = n.literal;
    const Atom& a = pb_.atoms[best.atom];
    const double margin = LiteralMargin(a, best.negated, b.mean, b.covariance);
    const double hm = a.h.dot(b.mean);
    const double sd = std::sqrt(std::max(0.0, a.h.dot(b.covariance * a.h)));
    std::string lit = (best.negated ? "!" : "") + a.name;
    v->atom = lit;
    v->amount = margin;
    std::ostringstream os;
    os.precision(6);
    os << "at " << run_.Where(pos) << " atom '" << lit << "' is false by " << -margin << " (";
    // A box face (h = +-e_i) reads best in terms of its state.
    Eigen::Index axis = -1;
    const bool unit = a.h.cwiseAbs().maxCoeff(&axis) == 1.0 && a.h.cwiseAbs().sum() == 1.0;
    if (unit) {
      const std::string& x = pb_.system.state_names[axis];
      const double sign = a.h(axis);  // +1: x < a; -1: x > -a
      const bool upper = (sign > 0) != best.negated;  // the literal asks x < bound
      const double bound = sign > 0 ? a.a : -a.a;
      const double xm = b.mean(axis);
      if (upper)
        os << x << " + q*sd = " << xm << " + " << a.q << "*" << sd << " = " << xm + a.q * sd
           << " must be < " << bound;
      else
        os << x << " - q*sd = " << xm << " - " << a.q << "*" << sd << " = " << xm - a.q * sd
           << " must be > " << bound;
    } else if (!best.negated) {
      os << "h'm + q*sd = " << hm << " + " << a.q << "*" << sd << " = " << hm + a.q * sd
         << " must be < " << a.a;
    } else {
      os << "h'm - q*sd = " << hm << " - " << a.q << "*" << sd << " = " << hm - a.q * sd
         << " must be > " << a.a;
    }
    os << "; mean " << VecStr(b.mean, pb_.system.state_names) << ")";
    return prefix + os.str();
  }

  const Problem& pb_;
  const Run& run_;
  const LassoEvaluation& ev_;
  std::vector<std::string> names_;
};

VerifyResult Fail(Violation::Kind kind, int position, std::string message, double amount = 0.0) {
  VerifyResult r;
  r.valid = false;
  r.violation.kind = kind;
  r.violation.position = position;
  r.violation.amount = amount;
  r.message = std::move(message);
  return r;
}

// The input bound check of one step (lap 0: the plan's steps; >= 1: a later lap of the loop).
// With `D` (closed_loop) the executed input's back-off counts; `row`/`violation` given: report
// that failure.
std::optional<VerifyResult> InputFailure(const Problem& pb, const ChanceModel& chance,
                                         const Eigen::VectorXd& u, const Eigen::MatrixXd* D,
                                         int k, int lap, int row = -1, double violation = 0.0) {
  if (row < 0) {
    if (pb.input_bounds.Contains(u) && (!D || chance.InputsHold(u, *D))) return std::nullopt;
    if (!pb.input_bounds.Contains(u)) {
      violation = pb.input_bounds.Violation(u, &row);
      D = nullptr;
    } else {
      chance.InputsHold(u, *D, &row, &violation);
    }
  }
  const bool backoff = D != nullptr || lap >= 1;
  std::string what;
  if (pb.input_bounds.is_box) {
    const int i = row / 2;
    what = "input '" + pb.system.input_names[i] + "' = " + Num(u(i)) +
           (backoff ? " with its closed-loop back-off" : "") + " is outside [" +
           Num(pb.input_bounds.lower(i)) + ", " + Num(pb.input_bounds.upper(i)) + "] by " +
           Num(violation);
  } else {
    what = "row " + std::to_string(row) + " of H u <= c" +
           (backoff ? " (with the closed-loop back-off q sqrt(H_r F D F' H_r'))" : "") +
           " is violated by " + Num(violation);
  }
  std::string where = "step " + std::to_string(k);
  if (lap >= 1) where += " (lap " + std::to_string(lap) + " of the loop)";
  VerifyResult r = Fail(Violation::Kind::kInputBounds, k, where + ": " + what, violation);
  r.violation.lap = lap;
  return r;
}

}  // namespace

VerifyResult VerifyPlan(const Problem& pb, const Plan& plan, const VerifyOptions& opt) {
  const int H = plan.steps();
  const int n = pb.system.n(), m = pb.system.m();
  using K = Violation::Kind;
  // Shapes.
  for (int k = 0; k < H; ++k) {
    if (plan.inputs[k].size() != m)
      return Fail(K::kMalformed, k, "input " + std::to_string(k) + " has " +
                                        std::to_string(plan.inputs[k].size()) + " entries, the system has " +
                                        std::to_string(m) + " inputs");
    if (!plan.inputs[k].allFinite())
      return Fail(K::kMalformed, k, "input " + std::to_string(k) + " is not finite");
  }
  if (plan.loop_start && (*plan.loop_start < 0 || *plan.loop_start >= H))
    return Fail(K::kMalformed, -1, "loop_start " + std::to_string(*plan.loop_start) +
                                       " is out of range (the plan has " + std::to_string(H) + " steps)");
  if (!plan.beliefs.empty() && static_cast<int>(plan.beliefs.size()) != H + 1)
    return Fail(K::kMalformed, -1, "the plan states " + std::to_string(plan.beliefs.size()) +
                                       " beliefs, expected steps + 1 = " + std::to_string(H + 1));
  // Beliefs.
  std::vector<Belief> beliefs;
  try {
    beliefs = SimulatePlan(pb, plan.inputs);
  } catch (const SpecError& e) {
    return Fail(K::kMalformed, -1, std::string("the belief dynamics fail along the plan: ") + e.what());
  }
  if (!plan.beliefs.empty()) {
    for (int k = 0; k <= H; ++k) {
      if (plan.beliefs[k].mean.size() != n)
        return Fail(K::kMalformed, k, "stated mean " + std::to_string(k) + " has the wrong size");
      double dm = RelDiff(plan.beliefs[k].mean, beliefs[k].mean);
      // Covariances scale-free (covariance_tests.h): a small state's entry against its own scale.
      double dS = ScaledChange(plan.beliefs[k].covariance, beliefs[k].covariance);
      if (dm > opt.belief_tolerance || dS > opt.belief_tolerance)
        return Fail(K::kBeliefMismatch, k,
                    "step " + std::to_string(k) + ": the stated " + (dm > opt.belief_tolerance ? "mean" : "covariance") +
                        " differs from the one recomputed from the inputs (relative " +
                        Num(std::max(dm, dS)) + " > " + Num(opt.belief_tolerance) + ")",
                    std::max(dm, dS));
    }
  }
  // Input bounds: the nominal inputs, and under closed_loop the executed input u + F e,
  // e ~ N(0, D[k]), with its chance back-off (spec-format.md, "Execution").
  // Under execution.noise: expected the chance state is (S~, D~) of the expected noise
  // (control.h, ExpectedNoiseCovariances): the atoms and back-offs, lap after lap, are on it.
  const ChanceModel chance(pb);
  std::vector<Eigen::MatrixXd> estimates;
  decltype(LapOptions::step) step;
  if (chance.expected_noise()) {
    try {
      ExpectedNoiseCovariances expected = ComputeExpectedNoiseCovariances(pb, beliefs);
      for (int k = 0; k <= H; ++k) beliefs[k].covariance = std::move(expected.S[k]);
      estimates = std::move(expected.D);
      step = ExpectedNoiseLapStep(pb);
    } catch (const SpecError& e) {
      return Fail(K::kMalformed, -1, std::string("the expected-noise covariances fail along the plan: ") + e.what());
    }
  } else if (chance.closed_loop()) {
    estimates = chance.EstimateCovariances(beliefs);
  }
  for (int k = 0; k < H; ++k) {
    if (auto fail = InputFailure(pb, chance, plan.inputs[k], estimates.empty() ? nullptr : &estimates[k], k, 0))
      return *fail;
  }
  // State bounds.
  for (int k = 0; k <= H; ++k) {
    int i = -1;
    if (!pb.state_bounds.Contains(beliefs[k].mean, &i)) {
      const double x = beliefs[k].mean(i);
      const double excess = x > pb.state_bounds.upper(i) ? x - pb.state_bounds.upper(i)
                                                          : pb.state_bounds.lower(i) - x;
      return Fail(K::kStateBounds, k,
                  "step " + std::to_string(k) + ": mean of '" + pb.system.state_names[i] + "' = " +
                      Num(x) + " leaves state_bounds [" + Num(pb.state_bounds.lower(i)) + ", " +
                      Num(pb.state_bounds.upper(i)) + "] by " + Num(excess),
                  excess);
    }
  }
  // Loop closure.
  if (plan.loop_start) {
    const Eigen::VectorXd& ml = beliefs[*plan.loop_start].mean;
    // Per state, against its own scale (a change of units must not change the verdict): the
    // larger of |m[l]_i| and the width of the state's bounds (a finite box, spec-format.md).
    double gap = 0.0;
    bool open = false;
    for (int i = 0; i < n; ++i) {
      const double d = std::abs(beliefs[H].mean(i) - ml(i));
      const double width = pb.state_bounds.upper(i) - pb.state_bounds.lower(i);
      const double scale = std::max(std::abs(ml(i)), std::isfinite(width) ? width : 1.0);
      gap = std::max(gap, d);
      if (!(d <= opt.loop_tolerance * scale)) open = true;
    }
    if (open)
      return Fail(K::kLoopNotClosed, H,
                  "the loop does not close: mean at step " + std::to_string(H) + " " +
                      VecStr(beliefs[H].mean, pb.system.state_names) + " differs from the mean at loop start " +
                      std::to_string(*plan.loop_start) + " " + VecStr(ml, pb.system.state_names) + " by " + Num(gap),
                  gap);
  }
  // The formula over the infinite run: with the lap rule first (S[H] <= S[l]: the first lap,
  // or under closed_loop the bounded laps, decide if the formula holds there), else, and when
  // it fails there, the exact laps until S (and D) converge.
  VerifyResult res;
  try {
    for (int attempt = 0; attempt < 2; ++attempt) {
      const bool use_rule = attempt == 0;
      Run run(pb, plan, beliefs, estimates, chance, opt, use_rule, step);
      const bool last = !use_rule || !run.ruled();  // not ruled: these were the exact laps
      res.laps = run.laps();
      res.lap_rule = run.rule();
      if (const auto& f = run.input_failure()) {
        if (!last) continue;  // a bound lap may be too cautious: check the exact laps
        VerifyResult r = *InputFailure(pb, chance, plan.inputs[f->step], nullptr, f->step, f->lap,
                                       f->row, f->violation);
        r.laps = run.laps();
        return r;
      }
      if (!run.converged()) {
        if (!last) continue;
        return Fail(K::kNotConverged, -1,
                    std::string("the covariance") + (chance.closed_loop() ? "s S and D" : "") +
                        " over the loop do" + (chance.closed_loop() ? "" : "es") +
                        " not converge within " + std::to_string(opt.max_laps) +
                        " laps, so the infinite run cannot be checked");
      }
      LassoEvaluation ev(pb.formula, run.length(), run.loop(), LeafLevel::kLiterals,
                         [&](int node, int pos) { return run.Lit(pb.formula.node(node).literal, pos); });
      if (ev.Holds()) break;
      if (!last) continue;  // the lap rule only proves validity: check the exact laps
      Explainer ex(pb, run, ev);
      Violation v;
      v.kind = K::kFormula;
      std::string why = ex.Explain(pb.formula.root(), 0, &v);
      res.valid = false;
      res.violation = v;
      res.message = "formula fails: " + why;
      return res;
    }
  } catch (const SpecError& e) {
    return Fail(K::kMalformed, -1, std::string("the belief dynamics fail along the loop: ") + e.what());
  }
  res.valid = true;
  std::ostringstream os;
  os << "valid: " << H << " steps";
  if (plan.loop_start) {
    os << ", loop from step " << *plan.loop_start << " (";
    switch (res.lap_rule) {
      case LapUnrolling::Rule::kFirstLap:
        os << "the first lap decides: S[H] <= S[l]";
        break;
      case LapUnrolling::Rule::kBoundedLaps:
        os << "S[H] <= S[l]; D bounded over " << res.laps << " laps";
        break;
      default:
        os << res.laps << (res.laps == 1 ? " lap" : " laps") << " to converge";
    }
    os << ")";
  } else {
    os << ", no loop";
  }
  if (chance.expected_noise()) os << ", closed-loop chances on the expected noise (S~ + D~)";
  else if (chance.closed_loop()) os << ", closed-loop chances (S + D)";
  res.message = os.str();
  return res;
}

}  // namespace idprtl
