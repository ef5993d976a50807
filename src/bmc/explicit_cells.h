#pragma once
// The geometry of the explicit first-path search (private to the library; bmc/explicit_first_path.h,
// docs/discrete_layer.md "Explicit first path"): the state subformulas as conjunctions of small
// DNFs ("levels"), and small branch-and-bound searches over GLPK programs that decide whether a
// cell (a label) is realizable, whether a transition c -> c' exists, and which labels one step
// from a cell can reach. Shared by the two searches of explicit_first_path.cc (labels as
// bit masks) and explicit_chain_search.cc (cells found from their predecessors).

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bmc/explicit_first_path.h"
#include "common/lp.h"
#include "idprtl/belief.h"
#include "idprtl/formula.h"
#include "idprtl/problem.h"

namespace idprtl::internal {

constexpr double kMargin = 1e-9;  // strict atoms must hold by this much (state-space distance)

// A limit was reached: the search ends without an answer.
struct LimitReached {
  std::string what;
};

class CellGeometry {
 public:
  // h'x < a (strict) or h'x <= a over the state, with |h| = 1.
  struct StateRow {
    Eigen::VectorXd h;
    double a = 0.0;
    bool strict = false;
  };
  using Term = std::vector<StateRow>;  // a conjunction
  using Dnf = std::vector<Term>;       // a disjunction of conjunctions

  // `nodes`: the non-constant state subformulas; bit j of a label is nodes[j]. LP counts go
  // to out->lps (at most max_lps), re-checked points to out->rechecked/rejected_points.
  CellGeometry(const Problem& problem, const std::vector<int>& nodes, const ExplicitPathLimits& limits,
               int max_lps, ExplicitPathSearch* out)
      : problem_(problem), formula_(problem.formula), nodes_(nodes), limits_(limits), max_lps_(max_lps),
        out_(out), n_(problem.system.n()), m_(problem.system.m()) {}

  // The levels of every subformula and its negation; false when a disjunction has more than
  // limits.max_terms DNF terms.
  bool Prepare() {
    for (int node : nodes_) {
      std::optional<std::vector<Dnf>> yes = LevelsOf(node, true), no = LevelsOf(node, false);
      if (!yes || !no) return false;
      levels_true_.push_back(std::move(*yes));
      levels_false_.push_back(std::move(*no));
    }
    return true;
  }

  // The bits of the subformulas true at the mean x, or nullopt if x is outside the state
  // bounds or within kMargin of an atom's boundary (then the point decides nothing).
  std::optional<std::vector<char>> LabelAt(const Eigen::VectorXd& x) const {
    // Exactly inside (StateBounds::Contains allows a tolerance; the abstraction does not).
    const StateBounds& b = problem_.state_bounds;
    for (int i = 0; i < n_; ++i)
      if (x(i) < b.lower(i) || x(i) > b.upper(i)) return std::nullopt;
    for (const Atom& atom : problem_.atoms) {
      const double norm = atom.h.norm();
      if (norm > 0.0 && std::abs(atom.a - atom.h.dot(x)) <= kMargin * norm) return std::nullopt;
    }
    std::vector<char> bits(nodes_.size());
    for (size_t j = 0; j < nodes_.size(); ++j) bits[j] = HoldsAtMean(problem_, nodes_[j], x);
    return bits;
  }

  // A mean with exactly this label, or nullopt if its region is empty.
  std::optional<Eigen::VectorXd> CellWitness(const std::vector<char>& bits) {
    Program p = StateProgram();
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n_, n_);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n_);
    std::vector<Level> levels;
    AddLevels(bits, &I, &zero, &levels);
    Eigen::VectorXd witness(n_);
    OrderLevels(&levels);
    if (!Branch(&p, levels, 0, &witness, false)) return std::nullopt;
    return witness;
  }

  // Whether some z in R(from) (from == nullptr: z = the initial mean) and admissible u give
  // A z + B u in R(to) and inside the state bounds.
  bool EdgeExists(const std::vector<char>* from, const std::vector<char>& to) {
    Transition t(*this, from);
    std::vector<Level> levels = t.from_levels;
    AddLevels(to, &t.My, &t.dy, &levels);
    Eigen::VectorXd witness(t.p.lower.size());
    OrderLevels(&levels);
    return Branch(&t.p, levels, 0, &witness, false);
  }

  // Every label that one step from R(from) (nullptr: the initial mean) reaches inside the
  // state bounds, each with a mean of that label (the step's end point), in the order of the
  // bits (false before true, bit 0 first). Complete up to the LPs: a depth-first search over
  // the bits, each prefix of decisions kept only if a point realizes it; the polarity the
  // current point already has is tried first and needs no program.
  std::vector<std::pair<std::vector<char>, Eigen::VectorXd>> Successors(const std::vector<char>* from) {
    std::vector<std::pair<std::vector<char>, Eigen::VectorXd>> out;
    Transition t(*this, from);
    std::vector<Level> levels = t.from_levels;
    Eigen::VectorXd x(t.p.lower.size());
    {
      std::vector<Level> ordered = levels;
      OrderLevels(&ordered);
      Program p = t.p;
      if (!Branch(&p, ordered, 0, &x, false)) return out;
    }
    std::vector<char> bits(nodes_.size());
    EnumerateSuccessors(t, &levels, 0, x, &bits, &out);
    return out;
  }

  bool admissible_zero() const { return (problem_.input_bounds.c.array() >= 0.0).all(); }

 private:
  struct Program {
    Eigen::VectorXd lower, upper;  // bounds of x
    std::vector<Eigen::VectorXd> g;  // rows g'x (<|<=) rhs
    std::vector<double> rhs;
    std::vector<char> strict;
    void Add(const Eigen::VectorXd& row, double b, bool is_strict) {
      g.push_back(row);
      rhs.push_back(b);
      strict.push_back(is_strict);
    }
    void Truncate(size_t size) {
      g.resize(size);
      rhs.resize(size);
      strict.resize(size);
    }
  };
  struct Level {  // one disjunction: pick a term, its rows mapped by (M, d)
    const Dnf* dnf;
    const Eigen::MatrixXd* M;
    const Eigen::VectorXd* d;
  };

  Program StateProgram() const {
    Program p;
    p.lower = problem_.state_bounds.lower;
    p.upper = problem_.state_bounds.upper;
    return p;
  }

  // The program of a step: x = u (from the initial mean) or x = (z, u) with z in R(from);
  // y = My x + dy inside the state bounds, H u <= c.
  struct Transition {
    Program p;
    Eigen::MatrixXd Mz, My;
    Eigen::VectorXd dz, dy;
    std::vector<Level> from_levels;
    Transition(const CellGeometry& g, const std::vector<char>* from) {
      const int n = g.n_, m = g.m_;
      const LinearSystem& sys = g.problem_.system;
      const InputBounds& ib = g.problem_.input_bounds;
      dz = Eigen::VectorXd::Zero(n);
      int u0 = 0;  // offset of u in x
      if (!from) {  // x = u, y = A m0 + B u
        p.lower = Eigen::VectorXd::Constant(m, -std::numeric_limits<double>::infinity());
        p.upper = Eigen::VectorXd::Constant(m, std::numeric_limits<double>::infinity());
        My = sys.B;
        dy = sys.A * g.problem_.initial.mean;
      } else {  // x = (z, u), y = A z + B u
        u0 = n;
        p.lower = Eigen::VectorXd::Constant(n + m, -std::numeric_limits<double>::infinity());
        p.upper = Eigen::VectorXd::Constant(n + m, std::numeric_limits<double>::infinity());
        p.lower.head(n) = g.problem_.state_bounds.lower;
        p.upper.head(n) = g.problem_.state_bounds.upper;
        Mz = Eigen::MatrixXd::Zero(n, n + m);
        Mz.leftCols(n).setIdentity();
        My.resize(n, n + m);
        My << sys.A, sys.B;
        dy = Eigen::VectorXd::Zero(n);
      }
      for (int r = 0; r < ib.H.rows(); ++r) {
        Eigen::VectorXd row = Eigen::VectorXd::Zero(p.lower.size());
        row.segment(u0, m) = ib.H.row(r).transpose();
        p.Add(row, ib.c(r), false);
      }
      g.AddStateBounds(My, dy, &p);
      // (After the rows above: Mz and dz must not move, the levels point at them. The
      // Transition is not copied.)
      if (from) g.AddLevels(*from, &Mz, &dz, &from_levels);
    }
    Transition(const Transition&) = delete;
    Transition& operator=(const Transition&) = delete;
  };

  // Subformula j's polarity at the point y = My x + dy, if every atom under it is decided
  // there by more than kMargin.
  std::optional<bool> PolarityAt(size_t j, const Eigen::VectorXd& y) const {
    for (const Literal& lit : formula_.LiteralsUnder(nodes_[j])) {
      const Atom& atom = problem_.atoms[lit.atom];
      const double norm = atom.h.norm();
      if (norm > 0.0 && std::abs(atom.a - atom.h.dot(y)) <= kMargin * norm) return std::nullopt;
    }
    return HoldsAtMean(problem_, nodes_[j], y);
  }

  // Some term of every level in [from, levels.size()) holds at x (no program needed).
  bool LevelsHoldAt(const std::vector<Level>& levels, size_t from, const Eigen::VectorXd& x) const {
    for (size_t i = from; i < levels.size(); ++i) {
      const Level& level = levels[i];
      const Eigen::VectorXd s = *level.M * x + *level.d;
      bool some = false;
      for (const Term& term : *level.dnf) {
        bool all = true;
        for (const StateRow& row : term) {
          const double v = row.h.dot(s);
          if (row.strict ? !(v < row.a - kMargin) : !(v <= row.a)) {
            all = false;
            break;
          }
        }
        if (all) {
          some = true;
          break;
        }
      }
      if (!some) return false;
    }
    return true;
  }

  void EnumerateSuccessors(const Transition& t, std::vector<Level>* levels, size_t j, const Eigen::VectorXd& x,
                           std::vector<char>* bits,
                           std::vector<std::pair<std::vector<char>, Eigen::VectorXd>>* out) {
    if (j == nodes_.size()) {
      out->emplace_back(*bits, t.My * x + t.dy);
      return;
    }
    const std::optional<bool> here = PolarityAt(j, t.My * x + t.dy);
    for (const bool value : {false, true}) {
      const size_t mark = levels->size();
      AddLevelsOf(j, value, &t.My, &t.dy, levels);
      Eigen::VectorXd y = x;
      bool feasible = false;
      if (here && *here == value && LevelsHoldAt(*levels, mark, x)) {
        feasible = true;
      } else {
        // x satisfies the step's own rows (bounds, inputs): a hint for every level it also
        // satisfies, so that mostly the levels of bit j need a program.
        std::vector<Level> ordered = *levels;
        OrderLevels(&ordered);
        Program p = t.p;
        feasible = Branch(&p, ordered, 0, &y, true);
      }
      if (feasible) {
        (*bits)[j] = value;
        EnumerateSuccessors(t, levels, j + 1, y, bits, out);
      }
      levels->resize(mark);
    }
  }

  // The node (or its negation) as a conjunction of disjunctions ("levels"): a conjunction
  // keeps its operands' levels apart, only a disjunction is multiplied out into one DNF.
  std::optional<std::vector<Dnf>> LevelsOf(int node, bool positive) {
    const FormulaNode& n = formula_.node(node);
    const bool binary = n.kind == NodeKind::kAnd || n.kind == NodeKind::kOr;
    if (binary && (n.kind == NodeKind::kAnd) == positive) {
      std::optional<std::vector<Dnf>> l = LevelsOf(n.left, positive), r = LevelsOf(n.right, positive);
      if (!l || !r) return std::nullopt;
      l->insert(l->end(), r->begin(), r->end());
      return l;
    }
    std::optional<Dnf> dnf = ToDnf(node, positive);
    if (!dnf) return std::nullopt;
    return std::vector<Dnf>{std::move(*dnf)};
  }

  std::optional<Dnf> ToDnf(int node, bool positive) {
    const FormulaNode& n = formula_.node(node);
    switch (n.kind) {
      case NodeKind::kTrue: return positive ? Dnf{Term{}} : Dnf{};
      case NodeKind::kFalse: return positive ? Dnf{} : Dnf{Term{}};
      case NodeKind::kLiteral: {
        const Atom& atom = problem_.atoms[n.literal.atom];
        // The literal holds at x iff a - h'x > 0 (negated: < 0); its negation non-strictly.
        const bool holds_below = !n.literal.negated;  // h'x < a
        const bool below = positive ? holds_below : !holds_below;
        StateRow row;
        const double norm = atom.h.norm();
        row.strict = positive;
        if (norm == 0.0) {
          const double margin = atom.a;  // a - h'x = a everywhere
          const bool holds = positive ? (n.literal.negated ? margin < 0 : margin > 0)
                                      : (n.literal.negated ? margin >= 0 : margin <= 0);
          return holds ? Dnf{Term{}} : Dnf{};
        }
        row.h = (below ? 1.0 : -1.0) * atom.h / norm;
        row.a = (below ? 1.0 : -1.0) * atom.a / norm;
        return Dnf{Term{row}};
      }
      case NodeKind::kAnd:
      case NodeKind::kOr: {
        std::optional<Dnf> l = ToDnf(n.left, positive), r = ToDnf(n.right, positive);
        if (!l || !r) return std::nullopt;
        const bool conjunction = (n.kind == NodeKind::kAnd) == positive;
        Dnf out;
        if (conjunction) {
          if (l->size() * r->size() > static_cast<size_t>(limits_.max_terms)) return std::nullopt;
          for (const Term& x : *l)
            for (const Term& y : *r) {
              Term t = x;
              t.insert(t.end(), y.begin(), y.end());
              out.push_back(std::move(t));
            }
        } else {
          out = *l;
          out.insert(out.end(), r->begin(), r->end());
          if (out.size() > static_cast<size_t>(limits_.max_terms)) return std::nullopt;
        }
        return out;
      }
      default:
        return std::nullopt;  // not propositional: cannot happen for a state subformula
    }
  }

  // The box of x given by the variable bounds and the rows in one variable (closed: an
  // over-approximation of the feasible set).
  void Box(const Program& p, Eigen::VectorXd* lo, Eigen::VectorXd* hi) const {
    *lo = p.lower;
    *hi = p.upper;
    for (size_t r = 0; r < p.g.size(); ++r) {
      int var = -1, count = 0;
      for (int j = 0; j < p.g[r].size(); ++j)
        if (p.g[r](j) != 0.0) var = j, ++count;
      if (count != 1) continue;
      const double bound = p.rhs[r] / p.g[r](var);
      if (p.g[r](var) > 0)
        (*hi)(var) = std::min((*hi)(var), bound);
      else
        (*lo)(var) = std::max((*lo)(var), bound);
    }
  }
  // True when interval arithmetic over Box() shows that some row cannot hold: no LP needed.
  bool IntervalInfeasible(const Program& p, const Eigen::VectorXd& lo,
                          const Eigen::VectorXd& hi) const {
    for (int j = 0; j < lo.size(); ++j)
      if (lo(j) > hi(j)) return true;
    for (size_t r = 0; r < p.g.size(); ++r) {
      double least = 0.0;  // min of g'x over the box
      for (int j = 0; j < p.g[r].size(); ++j) {
        const double g = p.g[r](j);
        if (g == 0.0) continue;
        least += g > 0 ? g * lo(j) : g * hi(j);
      }
      if (std::isnan(least)) continue;  // inf - inf: says nothing
      if (p.strict[r] ? least >= p.rhs[r] - kMargin : least > p.rhs[r]) return true;
    }
    return false;
  }

  // A point of the program's feasible set with every strict row holding by kMargin, or nullopt.
  // Interval arithmetic and the box's centre settle most programs here without an LP.
  std::optional<Eigen::VectorXd> SolveProgram(const Program& p) {
    if (++out_->programs > static_cast<long long>(limits_.programs_per_lp) * max_lps_)
      throw LimitReached{"more than " + std::to_string(static_cast<long long>(limits_.programs_per_lp) * max_lps_) +
                         " programs of the cells' branch and bound"};
    if ((out_->programs & 1023) == 0 && limits_.stop && limits_.stop->load()) throw LimitReached{"stopped"};
    Eigen::VectorXd lo, hi;
    Box(p, &lo, &hi);
    if (IntervalInfeasible(p, lo, hi)) return std::nullopt;
    Eigen::VectorXd centre(lo.size());
    for (int j = 0; j < lo.size(); ++j) {
      const bool l = std::isfinite(lo(j)), h = std::isfinite(hi(j));
      centre(j) = l && h ? 0.5 * (lo(j) + hi(j)) : l ? lo(j) + 1.0 : h ? hi(j) - 1.0 : 0.0;
    }
    if (RowsHoldAt(p, 0, centre)) return centre;
    if (++out_->lps > max_lps_) throw LimitReached{"more than " + std::to_string(max_lps_) + " linear programs"};
    const int nx = static_cast<int>(p.lower.size());
    const int rows = static_cast<int>(p.g.size());
    Eigen::VectorXd c = Eigen::VectorXd::Zero(nx + 1);
    c(nx) = -1.0;  // maximize the margin t of the strict rows
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, nx + 1);
    Eigen::VectorXd b(rows);
    for (int r = 0; r < rows; ++r) {
      A.row(r).head(nx) = p.g[r].transpose();
      A(r, nx) = p.strict[r] ? 1.0 : 0.0;
      b(r) = p.rhs[r];
    }
    Eigen::VectorXd lower(nx + 1), upper(nx + 1);
    lower << p.lower, -1.0;
    upper << p.upper, 1.0;
    // GLPK's point holds within GLPK's own tolerances (about 1e-7 on rows and bounds), not
    // ours: it is re-checked (bounds exactly, non-strict rows exactly, strict rows by
    // kMargin) before it is trusted. A point that fails is solved again once with every row
    // and bound pulled in by a relative 1e-6 (a point of a slightly smaller set), and dropped
    // if that fails too: the search then misses this branch, which it may (it proves nothing).
    for (int attempt = 0; attempt < 2; ++attempt) {
      if (attempt == 1) {
        for (int r = 0; r < rows; ++r) b(r) -= 1e-6 * std::max(1.0, std::abs(b(r)));
        for (int j = 0; j < nx; ++j) {
          const double lo = p.lower(j), hi = p.upper(j);
          const double d = 1e-6 * std::max(1.0, std::max(std::abs(lo), std::abs(hi)));
          if (std::isfinite(lo) && std::isfinite(hi) && hi - lo <= 2 * d) continue;
          if (std::isfinite(lo)) lower(j) = lo + d;
          if (std::isfinite(hi)) upper(j) = hi - d;
        }
      }
      const LpResult result = SolveLp(c, A, b, lower, upper, /*presolve=*/false);
      if (result.status != LpStatus::kOptimal || !(result.x(nx) > kMargin)) return std::nullopt;
      Eigen::VectorXd x = result.x.head(nx);
      ++out_->rechecked_points;
      if (PointHolds(p, x)) return x;
      ++out_->rejected_points;
    }
    return std::nullopt;
  }
  bool PointHolds(const Program& p, const Eigen::VectorXd& x) const {
    for (int j = 0; j < x.size(); ++j)
      if (!(x(j) >= p.lower(j) && x(j) <= p.upper(j))) return false;
    return RowsHoldAt(p, 0, x);
  }
  bool RowsHoldAt(const Program& p, size_t from, const Eigen::VectorXd& x) const {
    for (size_t r = from; r < p.g.size(); ++r) {
      const double v = p.g[r].dot(x);
      if (p.strict[r] ? !(v < p.rhs[r] - kMargin) : !(v <= p.rhs[r])) return false;
    }
    return true;
  }
  // Levels with fewer terms first: the unconditional constraints (conjunctions) narrow the box
  // before any choice, so that interval arithmetic refutes most dead branches early.
  static void OrderLevels(std::vector<Level>* levels) {
    std::stable_sort(levels->begin(), levels->end(), [](const Level& x, const Level& y) {
      return x.dnf->size() < y.dnf->size();
    });
  }
  // Branch and bound over one term per level; on success `witness` is a feasible point.
  bool Branch(Program* p, const std::vector<Level>& levels, size_t i, Eigen::VectorXd* witness,
              bool have_witness) {
    if (i == levels.size()) {
      if (have_witness) return true;
      std::optional<Eigen::VectorXd> x = SolveProgram(*p);
      if (!x) return false;
      *witness = *x;
      return true;
    }
    const Level& level = levels[i];
    for (const Term& term : *level.dnf) {
      const size_t mark = p->g.size();
      for (const StateRow& row : term)
        p->Add(level.M->transpose() * row.h, row.a - row.h.dot(*level.d), row.strict);
      Eigen::VectorXd x = *witness;
      bool ok = false;
      if (have_witness && RowsHoldAt(*p, mark, x)) {
        ok = Branch(p, levels, i + 1, &x, true);
      } else if (std::optional<Eigen::VectorXd> y = SolveProgram(*p)) {
        x = *y;
        ok = Branch(p, levels, i + 1, &x, true);
      }
      p->Truncate(mark);
      if (ok) {
        *witness = x;
        return true;
      }
    }
    return false;
  }
  void AddLevels(const std::vector<char>& bits, const Eigen::MatrixXd* M, const Eigen::VectorXd* d,
                 std::vector<Level>* levels) const {
    for (size_t j = 0; j < nodes_.size(); ++j) AddLevelsOf(j, bits[j] != 0, M, d, levels);
  }
  void AddLevelsOf(size_t j, bool value, const Eigen::MatrixXd* M, const Eigen::VectorXd* d,
                   std::vector<Level>* levels) const {
    for (const Dnf& dnf : value ? levels_true_[j] : levels_false_[j]) levels->push_back({&dnf, M, d});
  }
  void AddStateBounds(const Eigen::MatrixXd& M, const Eigen::VectorXd& d, Program* p) const {
    const StateBounds& b = problem_.state_bounds;
    for (int i = 0; i < n_; ++i) {
      if (std::isfinite(b.upper(i))) p->Add(M.row(i).transpose(), b.upper(i) - d(i), false);
      if (std::isfinite(b.lower(i))) p->Add(-M.row(i).transpose(), d(i) - b.lower(i), false);
    }
  }


  const Problem& problem_;
  const Formula& formula_;
  std::vector<int> nodes_;
  const ExplicitPathLimits& limits_;
  int max_lps_;
  ExplicitPathSearch* out_;
  int n_ = 0, m_ = 0;
  std::vector<std::vector<Dnf>> levels_true_, levels_false_;  // per subformula and polarity
};

}  // namespace idprtl::internal
