// Explicit cells and transitions of the belief abstraction, by enumeration with Z3: find a
// witness, record its label, exclude that label, repeat until unsatisfiable (all-SAT over
// the labels, never over all subsets). Deliberately simple and separate from src/bmc.

#include <z3++.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "abstraction/exact_real.h"
#include "common/z3_interrupt.h"
#include "idprtl/abstraction.h"
#include "idprtl/belief.h"

namespace idprtl {
namespace {

class Queries {
 public:
  explicit Queries(const Problem& problem) : problem_(problem) {}

  z3::context& ctx() { return ctx_; }

  std::vector<z3::expr> Point(const char* name) {
    std::vector<z3::expr> x;
    for (int i = 0; i < problem_.system.n(); ++i)
      x.push_back(ctx_.real_const((std::string(name) + std::to_string(i)).c_str()));
    return x;
  }
  std::vector<z3::expr> Input() {
    std::vector<z3::expr> u;
    for (int j = 0; j < problem_.system.m(); ++j) {
      std::string name = "u";  // (not "u" + ...: g++ 12 warns falsely with -Wrestrict)
      name += std::to_string(j);
      u.push_back(ctx_.real_const(name.c_str()));
    }
    return u;
  }
  z3::expr Num(double v) { return internal::ExactReal(ctx_, v); }

  // Truth of a propositional node at x with zero covariance: g(x) = s (a - h'x) > 0.
  z3::expr Truth(int node, const std::vector<z3::expr>& x) {
    const FormulaNode& n = problem_.formula.node(node);
    switch (n.kind) {
      case NodeKind::kTrue:
        return ctx_.bool_val(true);
      case NodeKind::kFalse:
        return ctx_.bool_val(false);
      case NodeKind::kLiteral: {
        const Atom& atom = problem_.atoms[n.literal.atom];
        z3::expr hx = ctx_.real_val(0);
        for (size_t i = 0; i < x.size(); ++i) hx = hx + Num(atom.h(i)) * x[i];
        return n.literal.negated ? hx > Num(atom.a) : hx < Num(atom.a);
      }
      case NodeKind::kAnd:
        return Truth(n.left, x) && Truth(n.right, x);
      case NodeKind::kOr:
        return Truth(n.left, x) || Truth(n.right, x);
      default:
        throw std::logic_error("ExplicitAbstraction: temporal node in a state subformula");
    }
  }

  void AddInBounds(z3::solver& s, const std::vector<z3::expr>& x) {
    for (size_t i = 0; i < x.size(); ++i) {
      if (std::isfinite(problem_.state_bounds.lower(i)))
        s.add(x[i] >= Num(problem_.state_bounds.lower(i)));
      if (std::isfinite(problem_.state_bounds.upper(i)))
        s.add(x[i] <= Num(problem_.state_bounds.upper(i)));
    }
  }

  void AddAdmissible(z3::solver& s, const std::vector<z3::expr>& u) {
    const InputBounds& ib = problem_.input_bounds;
    for (int r = 0; r < ib.H.rows(); ++r) {
      z3::expr hu = ctx_.real_val(0);
      for (size_t j = 0; j < u.size(); ++j) hu = hu + Num(ib.H(r, j)) * u[j];
      s.add(hu <= Num(ib.c(r)));
    }
  }

  // A x + B u, componentwise.
  std::vector<z3::expr> Step(const std::vector<z3::expr>& x, const std::vector<z3::expr>& u) {
    std::vector<z3::expr> y;
    for (int i = 0; i < problem_.system.n(); ++i) {
      z3::expr v = ctx_.real_val(0);
      for (size_t j = 0; j < x.size(); ++j) v = v + Num(problem_.system.A(i, j)) * x[j];
      for (size_t j = 0; j < u.size(); ++j) v = v + Num(problem_.system.B(i, j)) * u[j];
      y.push_back(v);
    }
    return y;
  }

  // Every label that `point` can take in a model of `s`: all-SAT over the subformula truths.
  std::vector<std::vector<int>> AllLabels(z3::solver& s, const std::vector<int>& subformulas,
                                          const std::vector<z3::expr>& point) {
    std::vector<z3::expr> truths;
    for (int node : subformulas) truths.push_back(Truth(node, point));
    std::vector<std::vector<int>> labels;
    while (true) {
      const z3::check_result r = s.check();
      if (r == z3::unknown)
        throw std::runtime_error("ExplicitAbstraction: z3: " + s.reason_unknown());
      if (r == z3::unsat) break;
      z3::model model = s.get_model();
      std::vector<int> label;
      z3::expr_vector differs(ctx_);
      for (size_t i = 0; i < subformulas.size(); ++i) {
        const bool holds = model.eval(truths[i], true).is_true();
        if (holds) label.push_back(subformulas[i]);
        differs.push_back(holds ? !truths[i] : truths[i]);
      }
      labels.push_back(label);
      if (differs.empty()) break;  // a single possible label
      s.add(z3::mk_or(differs));
    }
    std::sort(labels.begin(), labels.end());
    return labels;
  }

 private:
  const Problem& problem_;
  z3::context ctx_;
};

}  // namespace

ExplicitAbstraction::ExplicitAbstraction(const Problem& problem) {
  const Formula& f = problem.formula;
  subformulas_ = f.StateSubformulas();
  for (int node : subformulas_) {
    const NodeKind kind = f.node(node).kind;
    if (kind == NodeKind::kTrue ||
        (kind != NodeKind::kFalse && HoldsAtBelief(problem, node, problem.initial)))
      initial_label_.push_back(node);
  }
  try {
    Queries q(problem);
    z3::context& ctx = q.ctx();
    {
      z3::solver s = internal::MakeSolver(ctx, /*simple=*/false);
      std::vector<z3::expr> m = q.Point("m");
      q.AddInBounds(s, m);
      cells_ = q.AllLabels(s, subformulas_, m);
    }
    auto index_of = [&](const std::vector<int>& label) {
      auto it = std::lower_bound(cells_.begin(), cells_.end(), label);
      if (it == cells_.end() || *it != label)
        throw std::logic_error("ExplicitAbstraction: a successor label is not a cell");
      return static_cast<int>(it - cells_.begin());
    };
    auto successors_of = [&](const std::vector<int>* from) {
      z3::solver s = internal::MakeSolver(ctx, /*simple=*/false);
      std::vector<z3::expr> z = q.Point("z");
      std::vector<z3::expr> u = q.Input();
      if (from) {
        q.AddInBounds(s, z);
        for (int node : subformulas_) {
          const bool in = std::binary_search(from->begin(), from->end(), node);
          s.add(in ? q.Truth(node, z) : !q.Truth(node, z));
        }
      } else {
        for (size_t i = 0; i < z.size(); ++i) s.add(z[i] == q.Num(problem.initial.mean(i)));
      }
      q.AddAdmissible(s, u);
      std::vector<z3::expr> y = q.Step(z, u);
      q.AddInBounds(s, y);
      std::vector<int> out;
      for (const auto& label : q.AllLabels(s, subformulas_, y)) out.push_back(index_of(label));
      std::sort(out.begin(), out.end());
      return out;
    };
    for (const auto& cell : cells_) successors_.push_back(successors_of(&cell));
    initial_successors_ = successors_of(nullptr);
  } catch (const z3::exception& e) {
    throw std::runtime_error(std::string("ExplicitAbstraction: z3 error: ") + e.msg());
  }
}

}  // namespace idprtl
