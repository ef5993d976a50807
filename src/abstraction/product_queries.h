#pragma once
// Internal to src/abstraction: the exact one-step queries of the emptiness check (cells and
// transitions of the belief abstraction over the rationals of the spec's doubles, inflated by
// the verifier's tolerances, atoms optionally tightened), its deadline and limits, and
// Tarjan's SCCs. Shared by emptiness.cc (the unbounded check) and shortest_run.cc (the
// shortest bound of the abstraction's runs).

#include <z3++.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "abstraction/exact_real.h"
#include "common/z3_interrupt.h"
#include "idprtl/belief.h"
#include "idprtl/emptiness.h"
#include "idprtl/interrupt.h"
#include "idprtl/ltl.h"

namespace idprtl {
namespace internal {

using Set = std::vector<int>;  // sorted node ids

struct TooLarge {
  std::string what;
};

// EmptinessOptions::time_budget_seconds (wall clock) and cpu_budget_seconds (CPU time of the
// calling thread, which other processes on a loaded machine do not inflate), from the start
// of the call (0: none), and the options' stop flag (Interrupted once it is raised).
inline double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
struct Deadline {
  std::chrono::steady_clock::time_point at;
  bool set = false;
  double cpu_at = 0.0;
  bool cpu_set = false;
  const std::atomic<bool>* stop = nullptr;
  void Check() const {
    ThrowIfStopRaised(stop);
    if (set && std::chrono::steady_clock::now() > at) throw TooLarge{"time budget exhausted"};
    if (cpu_set && ThreadCpuSeconds() > cpu_at) throw TooLarge{"CPU time budget exhausted"};
  }
  // Seconds left of the tighter budget (wall clock, or CPU time of this thread as a stand-in
  // for a Z3 check's wall time); +infinity without a budget.
  double Left() const {
    double left = std::numeric_limits<double>::infinity();
    if (set) left = std::min(left, std::chrono::duration<double>(at - std::chrono::steady_clock::now()).count());
    if (cpu_set) left = std::min(left, cpu_at - ThreadCpuSeconds());
    return left;
  }
  bool Expired() const { return Left() <= 0.0; }
  // Bounds the next check of `s` by the budget left (Z3's `timeout`, in ms), so that one long
  // check cannot run past it (the budget was only checked between checks).
  void Bound(z3::context& ctx, z3::solver& s) const {
    if (!set && !cpu_set) return;
    const double left = std::max(Left(), 0.001);
    z3::params p(ctx);
    p.set("timeout", static_cast<unsigned>(std::min(left * 1000.0 + 1.0, 4.0e9)));
    NoZ3CtrlC(&p);
    s.set(p);
  }
  static Deadline StopOnly(const std::atomic<bool>* stop) {
    Deadline d;
    d.stop = stop;
    return d;
  }
  static Deadline Make(double wall_seconds, double cpu_seconds, const std::atomic<bool>* stop) {
    Deadline d;
    d.stop = stop;
    if (wall_seconds > 0) {
      d.set = true;
      d.at = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                    std::chrono::duration<double>(wall_seconds));
    }
    if (cpu_seconds > 0) {
      d.cpu_set = true;
      d.cpu_at = ThreadCpuSeconds() + cpu_seconds;
    }
    return d;
  }
};

// Exact one-step queries over the rationals (as ExplicitAbstraction, with the verifier's
// tolerances and the covariance tightening on top).
class Queries {
 public:
  // `refine`: the labels also carry the DNF terms (convex pieces) of every state subformula
  // with a disjunction, as extra propositions with ids formula.size() + j.
  // `levels`: the shift (sd) of every atom, per level of the step index (Run).
  Queries(const Problem& pb, const EmptinessOptions& opt, std::vector<std::vector<double>> levels, bool refine,
          const Deadline& deadline)
      : deadline_(deadline), pb_(pb), opt_(opt), levels_(std::move(levels)), subformulas_(pb.formula.StateSubformulas()) {
    props_ = subformulas_;
    if (!refine) return;
    for (int node : subformulas_) {
      if (!opt.split_only.empty() && !std::binary_search(opt.split_only.begin(), opt.split_only.end(), node))
        continue;
      std::vector<std::vector<Literal>> dnf = RefinementPieces(pb_.formula, node);
      if (dnf.empty()) continue;
      refined_.push_back(node);
      for (auto& term : dnf) {
        props_.push_back(pb.formula.size() + static_cast<int>(terms_.size()));
        terms_.push_back(std::move(term));
        term_owner_.push_back(node);
      }
    }
  }
  const Set& refined() const { return refined_; }
  int terms() const { return static_cast<int>(terms_.size()); }
  // Term j (proposition id formula.size() + j): its literals and the subformula it splits.
  const std::vector<std::vector<Literal>>& term_literals() const { return terms_; }
  const std::vector<int>& term_owners() const { return term_owner_; }

  z3::expr PropTruth(int id, const std::vector<z3::expr>& x, double scale, int level) {
    if (id < pb_.formula.size()) return Truth(id, x, scale, level);
    z3::expr t = ctx_.bool_val(true);
    for (const Literal& lit : terms_[id - pb_.formula.size()]) t = t && LiteralTruth(lit, x, scale, level);
    return t;
  }

  z3::context& ctx() { return ctx_; }
  const Set& subformulas() const { return subformulas_; }
  // The label of position 0: the state subformulas that hold at the initial belief (with its
  // covariance; not shifted).
  Set InitialLabel() const {
    Set label;
    for (int node : subformulas_) {
      const NodeKind kind = pb_.formula.node(node).kind;
      if (kind == NodeKind::kTrue || (kind != NodeKind::kFalse && HoldsAtBelief(pb_, node, pb_.initial)))
        label.push_back(node);
    }
    return label;
  }

  std::vector<z3::expr> Vars(const std::string& name, int count) {
    std::vector<z3::expr> x;
    for (int i = 0; i < count; ++i) x.push_back(ctx_.real_const((name + std::to_string(i)).c_str()));
    return x;
  }
  z3::expr Num(double v) { return internal::ExactReal(ctx_, v); }

  // Truth of a propositional node at x (zero covariance), atoms shifted by q * sd * scale
  // with the sds of `level`.
  z3::expr Truth(int node, const std::vector<z3::expr>& x, double scale, int level) {
    const FormulaNode& n = pb_.formula.node(node);
    switch (n.kind) {
      case NodeKind::kTrue: return ctx_.bool_val(true);
      case NodeKind::kFalse: return ctx_.bool_val(false);
      case NodeKind::kLiteral: return LiteralTruth(n.literal, x, scale, level);
      case NodeKind::kAnd: return Truth(n.left, x, scale, level) && Truth(n.right, x, scale, level);
      case NodeKind::kOr: return Truth(n.left, x, scale, level) || Truth(n.right, x, scale, level);
      default: throw std::logic_error("CheckEmptiness: temporal node in a state subformula");
    }
  }

  z3::expr LiteralTruth(const Literal& lit, const std::vector<z3::expr>& x, double scale, int level) {
    const Atom& atom = pb_.atoms[lit.atom];
    z3::expr hx = ctx_.real_val(0);
    for (size_t i = 0; i < x.size(); ++i)
      if (atom.h(i) != 0) hx = hx + Num(atom.h(i)) * x[i];
    const double shift = scale * atom.q * levels_[level][lit.atom];
    // s (a - h'x) > shift: h'x < a - shift, or for a negation h'x > a + shift.
    return lit.negated ? hx > Num(atom.a + shift) : hx < Num(atom.a - shift);
  }

  double Tol(double bound) const { return opt_.verifier_tolerances ? 1e-9 * (1.0 + std::abs(bound)) : 0.0; }
  // The state bounds' own tolerance (StateBounds::Slack), doubled for the rounding of Num.
  double StateTol(size_t i, double bound) const {
    return opt_.verifier_tolerances ? 2.0 * pb_.state_bounds.Slack(static_cast<Eigen::Index>(i), bound) : 0.0;
  }

  void AddInBounds(z3::solver& s, const std::vector<z3::expr>& x) {
    for (size_t i = 0; i < x.size(); ++i) {
      const double lo = pb_.state_bounds.lower(i), hi = pb_.state_bounds.upper(i);
      if (std::isfinite(lo)) s.add(x[i] >= Num(lo - StateTol(i, lo)));
      if (std::isfinite(hi)) s.add(x[i] <= Num(hi + StateTol(i, hi)));
    }
  }

  // y' within the loop-closure tolerance of A z + B u, per state (the verifier's rule).
  void AddStep(z3::solver& s, const std::vector<z3::expr>& z, const std::vector<z3::expr>& u,
               const std::vector<z3::expr>& y, const std::string& t_name = "t_loop") {
    const InputBounds& ib = pb_.input_bounds;
    for (int r = 0; r < ib.H.rows(); ++r) {
      z3::expr hu = ctx_.real_val(0);
      for (size_t j = 0; j < u.size(); ++j)
        if (ib.H(r, j) != 0) hu = hu + Num(ib.H(r, j)) * u[j];
      s.add(hu <= Num(ib.c(r) + Tol(ib.c(r))));
    }
    const int n = pb_.system.n();
    std::vector<z3::expr> step;
    for (int i = 0; i < n; ++i) {
      z3::expr v = ctx_.real_val(0);
      for (size_t j = 0; j < z.size(); ++j)
        if (pb_.system.A(i, j) != 0) v = v + Num(pb_.system.A(i, j)) * z[j];
      for (size_t j = 0; j < u.size(); ++j)
        if (pb_.system.B(i, j) != 0) v = v + Num(pb_.system.B(i, j)) * u[j];
      step.push_back(v);
    }
    if (!opt_.verifier_tolerances) {
      for (int i = 0; i < n; ++i) s.add(y[i] == step[i]);
      return;
    }
    // The verifier's loop closure is per state (verifier.cc): |m[H]_i - m[l]_i| <= 1e-6
    // max(|m[l]_i|, width_i). Inside finite bounds, max(|lo_i|, |hi_i|) (widened by their
    // tolerance) is a sound (larger) stand-in for |y'_i|; otherwise t_i is pinned to |y'_i|.
    std::vector<z3::expr> tols;
    for (int i = 0; i < n; ++i) {
      const double lo = pb_.state_bounds.lower(i), hi = pb_.state_bounds.upper(i);
      if (std::isfinite(lo) && std::isfinite(hi)) {
        tols.push_back(Num(1e-6 * std::max({hi - lo, std::abs(lo) + StateTol(i, lo), std::abs(hi) + StateTol(i, hi)})));
        continue;
      }
      z3::expr t = ctx_.real_const((t_name + "_" + std::to_string(i)).c_str());
      s.add(t >= 1 && t >= y[i] && t >= -y[i]);
      s.add(t == 1 || t == y[i] || t == -y[i]);
      tols.push_back(Num(1e-6) * t);
    }
    for (int i = 0; i < n; ++i) s.add(step[i] - y[i] <= tols[i] && y[i] - step[i] <= tols[i]);
  }

  // Every label y can take in a model of s (all-SAT over the subformula truths).
  std::vector<Set> AllLabels(z3::solver& s, const std::vector<z3::expr>& y, int level, int* checks) {
    std::vector<z3::expr> truths;
    for (int id : props_) truths.push_back(PropTruth(id, y, 1.0, level));
    std::vector<Set> labels;
    while (true) {
      deadline_.Check();
      ++*checks;
      const z3::check_result r = Check(s);
      if (r == z3::unsat) break;
      z3::model model = s.get_model();
      Set label;
      z3::expr_vector differs(ctx_);
      for (size_t i = 0; i < props_.size(); ++i) {
        const bool holds = model.eval(truths[i], true).is_true();
        if (holds) label.push_back(props_[i]);
        differs.push_back(holds ? !truths[i] : truths[i]);
      }
      labels.push_back(label);
      if (differs.empty()) break;
      s.add(z3::mk_or(differs));
    }
    std::sort(labels.begin(), labels.end());
    return labels;
  }

  // Successor labels (at level `to`) of a cell (at level `from_level`; nullptr: the initial
  // mean exactly). `reach` >= 1: the cell's means are also reachable from the initial mean in
  // exactly `reach` steps (a chain of steps with the same tolerances, inside the bounds).
  std::vector<Set> Successors(const Set* from, int from_level, int to, int reach, int* checks) {
    z3::solver s = MakeSolver(ctx_, /*simple=*/true);
    const int n = pb_.system.n();
    std::vector<z3::expr> z = Vars("z", n), u = Vars("u", pb_.system.m()), y = Vars("y", n);
    if (from && reach >= 1) {
      std::vector<z3::expr> p = Vars("p0_", n);
      for (int i = 0; i < n; ++i) s.add(p[i] == Num(pb_.initial.mean(i)));
      for (int j = 1; j <= reach; ++j) {
        std::vector<z3::expr> next = j == reach ? z : Vars("p" + std::to_string(j) + "_", n);
        AddStep(s, p, Vars("v" + std::to_string(j) + "_", pb_.system.m()), next, "t_reach" + std::to_string(j));
        AddInBounds(s, next);
        p = std::move(next);
      }
    }
    if (from) {
      AddInBounds(s, z);
      for (int id : props_) {
        const z3::expr t = PropTruth(id, z, 1.0, from_level);
        s.add(std::binary_search(from->begin(), from->end(), id) ? t : !t);
      }
    } else {
      for (int i = 0; i < n; ++i) s.add(z[i] == Num(pb_.initial.mean(i)));
    }
    AddStep(s, z, u, y);
    AddInBounds(s, y);
    return AllLabels(s, y, to, checks);
  }

  // Is the proposition (node or term id) true at some mean in the bounds, atoms shifted by
  // `scale`?
  bool Realizable(int id, double scale, int level) {
    z3::solver s = MakeSolver(ctx_, /*simple=*/true);
    std::vector<z3::expr> x = Vars("x", pb_.system.n());
    AddInBounds(s, x);
    s.add(PropTruth(id, x, scale, level));
    const z3::check_result r = Check(s);
    return r == z3::sat;
  }
  const Set& props() const { return props_; }
  // The literals of a proposition, and a name: the subformula's, or for a term the predicate
  // all its atoms belong to (else its literals joined by &).
  std::vector<Literal> PropLiterals(int id) const {
    return id < pb_.formula.size() ? pb_.formula.LiteralsUnder(id) : terms_[id - pb_.formula.size()];
  }
  std::string PropName(int id) const {
    if (id < pb_.formula.size()) {
      const std::vector<std::string> names = CellNames(pb_, {id});
      return names.empty() ? std::to_string(id) : names[0];
    }
    const auto& term = terms_[id - pb_.formula.size()];
    int pred = term.empty() ? -1 : pb_.atoms[term[0].atom].predicate;
    bool negated = !term.empty() && term[0].negated;
    for (const Literal& l : term)
      if (pb_.atoms[l.atom].predicate != pred || l.negated != negated) pred = -1;
    if (pred >= 0 && !negated && term.size() == pb_.predicates[pred].atoms.size()) return pb_.predicates[pred].name;
    std::string out;
    for (const Literal& l : term) out += (out.empty() ? "" : " & ") + std::string(l.negated ? "!" : "") + pb_.atoms[l.atom].name;
    return out;
  }

 private:
  // A check that answered `unknown`: canceled by the stop flag (Interrupted) or a Z3 failure.
  // s.check() within the deadline: sat or unsat; a check cut by the budget ends the query as
  // TooLarge (an interrupt as Interrupted), any other `unknown` is an error. A check cut by the
  // wall-clock stand-in while CPU budget is left (a loaded machine) is asked again.
  z3::check_result Check(z3::solver& s) {
    while (true) {
      deadline_.Bound(ctx_, s);
      const z3::check_result r = s.check();
      if (r != z3::unknown) return r;
      ThrowIfStopRaised(deadline_.stop);
      if (deadline_.Expired()) throw TooLarge{"time budget exhausted (inside a Z3 check)"};
      const std::string why = s.reason_unknown();
      if (why != "timeout" && why != "canceled") Unknown(s);
    }
  }

  [[noreturn]] void Unknown(const z3::solver& s) const {
    ThrowIfStopRaised(deadline_.stop);
    throw std::runtime_error("CheckEmptiness: z3: " + s.reason_unknown());
  }

  Deadline deadline_;
  const Problem& pb_;
  const EmptinessOptions& opt_;
  std::vector<std::vector<double>> levels_;
  Set subformulas_;
  Set props_;                               // subformulas, then term ids
  std::vector<std::vector<Literal>> terms_;
  std::vector<int> term_owner_;             // the refined subformula of each term
  Set refined_;
  z3::context ctx_;
  Z3InterruptGuard interrupt_{ctx_, deadline_.stop};  // after ctx_
};

// Tarjan's SCCs, iteratively. comp[v] = component id (reverse topological order).
inline std::vector<int> Scc(const std::vector<std::vector<int>>& adj, int* count) {
  const int n = static_cast<int>(adj.size());
  std::vector<int> index(n, -1), low(n, 0), comp(n, -1), stack;
  std::vector<char> on(n, 0);
  std::vector<std::pair<int, size_t>> call;
  int next = 0, c = 0;
  for (int root = 0; root < n; ++root) {
    if (index[root] >= 0) continue;
    call.push_back({root, 0});
    index[root] = low[root] = next++;
    stack.push_back(root);
    on[root] = 1;
    while (!call.empty()) {
      auto& [v, i] = call.back();
      if (i < adj[v].size()) {
        const int w = adj[v][i++];
        if (index[w] < 0) {
          index[w] = low[w] = next++;
          stack.push_back(w);
          on[w] = 1;
          call.push_back({w, 0});
        } else if (on[w]) {
          low[v] = std::min(low[v], index[w]);
        }
      } else {
        const int done = v;
        call.pop_back();
        if (!call.empty()) low[call.back().first] = std::min(low[call.back().first], low[done]);
        if (low[done] == index[done]) {
          while (true) {
            const int w = stack.back();
            stack.pop_back();
            on[w] = 0;
            comp[w] = c;
            if (w == done) break;
          }
          ++c;
        }
      }
    }
  }
  *count = c;
  return comp;
}

}  // namespace internal
}  // namespace idprtl
