#pragma once
// The convex stage's LP machinery (private; included by convex_stage.cc only): the layout of
// positions, the back-offs, the LP of a layout, its probes (disjunct choice) and the window of
// long horizons. convex_stage.cc has the duration search over it (ConvexStage::Solve).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "idprtl/belief.h"
#include "idprtl/emptiness.h"
#include "idprtl/interrupt.h"
#include "idprtl/trajopt.h"
#include "trajopt/chance_covariances.h"
#include "trajopt/disjunction_milp.h"
#include "trajopt/timed_unrolling.h"
#include "trajopt/sparse_lp.h"
#include "trajopt/sparse_milp.h"
#include "search/search_units.h"

namespace idprtl {
namespace convex_detail {

using Clock = std::chrono::steady_clock;
using internal::SparseLp;
using internal::SparseLpStatus;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Disjunct-choice failures in a row after which a duration's growth first stops (see Solve).
constexpr int kPickFailureLimit = 3;

// Long horizons (Solve, constant noise): once more than Options::window_after_positions (128)
// positions come before the cells a probe changes, it optimizes only a window at the end: the
// last kWindowCells cells (the one whose duration is probed included), extended back to at
// least kWindowMinPositions positions, from the state the accepted solution has there. Without
// it every probe re-solves the whole prefix: K cells, each a few LPs over up to H positions
// (r = 128 boxes in order: 258 cells, 649 LPs of up to 1,281 steps, 11.7-14.7 s).
constexpr int kWindowCells = 4;
constexpr int kWindowMinPositions = 48;

struct TimeUp {};

// A required subformula that is not a single conjunction: its disjuncts (conjunctions), and
// its AND/OR tree for the MILP (disjunction_milp.h).
struct Item {
  int node = -1;
  std::vector<std::vector<Literal>> disjuncts;  // empty where the DNF is too large (milp_only)
  internal::DisjunctionTree tree;
  bool milp_only = false;
};

struct CellInfo {
  std::vector<Literal> convex;  // conjunction of the single-conjunction subformulas
  std::vector<Item> items;
  bool unsatisfiable = false;   // a required subformula is false
  bool too_many_disjuncts = false;  // a DNF too large and no MILP (Disjunctions::kDnf)
  bool milp = false;            // the cell's items go to the MILP
  bool milp_fallback = false;   // kAuto, a DNF too large: split items; the MILP where picks fail
};

// Positions of one LP: the cell of each constrained position. Finite: positions 0..H all
// constrained. Loop: positions 0..H-1, and m[H] = m[l].
struct Layout {
  int H = 0;
  std::optional<int> loop;  // l
  std::vector<int> cell_of;
  int positions() const { return static_cast<int>(cell_of.size()); }
};

inline Layout MakeLayout(const std::vector<int>& durations, int cells, bool loop, int loop_cell) {
  Layout L;
  for (int j = 0; j < cells; ++j) {
    if (loop && j == loop_cell) L.loop = L.positions();
    for (int t = 0; t < durations[j]; ++t) L.cell_of.push_back(j);
  }
  L.H = loop ? L.positions() : L.positions() - 1;
  return L;
}

}  // namespace convex_detail

using namespace convex_detail;  // (this header is convex_stage.cc's only)

struct ConvexStage::Impl {
  Problem problem;
  BeliefDynamics dynamics;
  ChanceModel model;  // the chance covariance (S or S + D) and the executed-input back-offs
  int n = 0, m = 0;
  bool constant_noise = true;
  std::vector<std::vector<int>> atom_support;  // nonzero entries of each atom's h
  // Per atom, SearchUnits::atom_length (search/search_units.h): LiteralSlack divides by it, so
  // that the disjunct choice (the largest slack) does not depend on the units.
  std::vector<double> atom_length;

  // Per call.
  Options options;
  const std::atomic<bool>* stop = nullptr;
  Clock::time_point start;
  AbstractPath path;
  std::vector<CellInfo> cells;
  int lp_solves = 0;
  int milp_solves = 0;
  // Blocks (robots) solved before, exact: unchanged blocks are not solved again, changed ones
  // start from the basis of the same block's last solve.
  internal::SparseLpCache lp_cache;
  int last_cols = 0, last_rows = 0;
  // Reference means for state-dependent noise: the LP means of every earlier round of this
  // solve. A position's back-off is the largest along any of them, so the rounds only add
  // back-off and settle instead of trading one violated step for another. None in the first
  // round, whose covariances come from `floor_dynamics` where a noise floor is proven, else
  // from the initial mean held still.
  std::vector<std::vector<Eigen::VectorXd>> references;
  // State-dependent noise: the dynamics with W replaced by its proven floor diag(W_min)
  // (NoiseLowerBound), constant; nullopt where none is proven. Under mlo its covariances are a
  // lower bound on every plan's (the Riccati map is monotone in W), so the first round's LP
  // does not exclude a mean path for its covariances; the rounds after it use the real W.
  std::optional<BeliefDynamics> floor_dynamics;
  bool floor_tried = false;  // floor_dynamics computed (on the first need)
  bool floor_round = false;  // this round (without references) uses floor_dynamics
  // Per state, the room of the dynamics rows, |m_{k+1} - A m_k - B u_k| <= slack (empty: 0):
  // SolveHorizon's proofs, so that a lasso whose loop closes only within the verifier's
  // tolerance is a point of the MILP too (its unrolled run jumps by that much once).
  Eigen::VectorXd dynamics_slack;

  bool HasFloor() {
    if (!floor_tried && !constant_noise) {
      floor_tried = true;
      if (const std::optional<Eigen::VectorXd> floor = NoiseLowerBound(problem)) {
        LinearSystem sys = problem.system;
        sys.noise = NoiseModel(Eigen::MatrixXd(floor->asDiagonal()));
        floor_dynamics.emplace(sys);
      }
    }
    return floor_dynamics.has_value();
  }
  // Constant noise: first-pass back-offs sqrt(h' C_k h) per position and atom, and the
  // executed-input back-offs per step and input row (closed_loop; D does not depend on the means).
  std::vector<Eigen::VectorXd> first_pass_sigma, first_pass_input;

  explicit Impl(const Problem& pb) : problem(pb), dynamics(pb), model(pb) {
    n = problem.system.n();
    m = problem.system.m();
    constant_noise = !problem.system.noise.state_dependent();
    for (const Atom& a : problem.atoms) {
      std::vector<int> s;
      for (int i = 0; i < a.h.size(); ++i)
        if (a.h(i) != 0.0) s.push_back(i);
      atom_support.push_back(std::move(s));
    }
    atom_length = internal::ComputeSearchUnits(problem).atom_length;
  }

  // The counters of this call into `r`: LPs, MIPs, the last LP's size, the seconds so far.
  void Tally(Result* r) const {
    r->lp_solves = lp_solves;
    r->milp_solves = milp_solves;
    r->lp_columns = last_cols;
    r->lp_rows = last_rows;
    r->seconds = std::chrono::duration<double>(Clock::now() - start).count();
  }

  void CheckTime() const {
    if ((stop && stop->load()) ||
        std::chrono::duration<double>(Clock::now() - start).count() > options.time_budget)
      throw TimeUp{};
  }

  void Prepare(const AbstractPath& p, const Options& o, const std::atomic<bool>* s) {
    std::string why;
    if (!o.IsValid(&why)) throw std::invalid_argument("ConvexStage::Options: " + why);
    if (p.required.empty()) throw std::invalid_argument("abstract path: no cells");
    if (p.loop && (*p.loop < 0 || *p.loop >= p.size()))
      throw std::invalid_argument("abstract path: loop " + std::to_string(*p.loop) + " out of range");
    options = o;
    stop = s;
    start = Clock::now();
    path = p;
    dynamics_slack.resize(0);
    lp_solves = 0;
    milp_solves = 0;
    references.clear();
    floor_round = false;
    cells.assign(p.size(), {});
    for (int k = 0; k < p.size(); ++k) {
      for (int node : p.required[k]) {
        if (node < 0 || node >= problem.formula.size() || !problem.formula.IsPropositional(node))
          throw std::invalid_argument("abstract path: required[" + std::to_string(k) + "] holds node " +
                                      std::to_string(node) + ", not a propositional node of the formula");
        std::vector<std::vector<Literal>> dnf;
        const bool small = problem.formula.Dnf(node, o.max_disjuncts, &dnf);
        std::erase_if(dnf, Formula::IsContradictory);  // no LP point satisfies l and !l
        if (!small && o.disjunctions == Disjunctions::kDnf) {
          cells[k].too_many_disjuncts = true;
        } else if (!small && o.disjunctions == Disjunctions::kMilp) {
          cells[k].items.push_back({node, {}, internal::MakeDisjunctionTree(problem.formula, node), true});
          cells[k].milp = true;
        } else if (!small) {
          // kAuto: the node's top-level conjuncts, each an item of its own (its DNF, where small;
          // else MILP only); the LP disjunct choice first, the MILP where it fails.
          cells[k].milp_fallback = true;
          std::vector<int> conjuncts, stack{node};
          while (!stack.empty()) {
            const int c = stack.back();
            stack.pop_back();
            const FormulaNode& fn = problem.formula.node(c);
            if (fn.kind == NodeKind::kAnd) {
              stack.push_back(fn.right);
              stack.push_back(fn.left);
            } else {
              conjuncts.push_back(c);
            }
          }
          for (int c : conjuncts) {
            std::vector<std::vector<Literal>> cd;
            const bool c_small = problem.formula.Dnf(c, o.max_disjuncts, &cd);
            std::erase_if(cd, Formula::IsContradictory);
            if (!c_small) {
              cells[k].items.push_back({c, {}, internal::MakeDisjunctionTree(problem.formula, c), true});
              cells[k].milp = true;
            } else if (cd.empty()) {
              cells[k].unsatisfiable = true;
            } else if (cd.size() == 1) {
              for (const Literal& l : cd[0]) cells[k].convex.push_back(l);
            } else {
              cells[k].items.push_back({c, std::move(cd), internal::MakeDisjunctionTree(problem.formula, c), false});
            }
          }
        } else if (dnf.empty()) {
          cells[k].unsatisfiable = true;
        } else if (dnf.size() == 1) {
          for (const Literal& l : dnf[0]) cells[k].convex.push_back(l);
        } else {
          cells[k].items.push_back({node, std::move(dnf), internal::MakeDisjunctionTree(problem.formula, node), false});
          cells[k].milp = cells[k].milp || o.disjunctions == Disjunctions::kMilp;
        }
      }
      std::sort(cells[k].convex.begin(), cells[k].convex.end());
      cells[k].convex.erase(std::unique(cells[k].convex.begin(), cells[k].convex.end()), cells[k].convex.end());
    }
  }

  double Sigma2(int atom, const Eigen::MatrixXd& S) const {
    const Eigen::VectorXd& h = problem.atoms[atom].h;
    const std::vector<int>& nz = atom_support[atom];
    double v = 0.0;
    for (int i : nz)
      for (int j : nz) v += h(i) * h(j) * S(i, j);
    return std::max(0.0, v);
  }

  // Back-offs of one layout: sqrt(h' C h) per constrained position and atom, the largest over
  // every chance covariance C (S, or S + D under closed_loop) the position sees (every lap of a
  // loop), and under closed_loop the executed-input back-offs q sqrt(H_r F D F' H_r') per step
  // and input row, the largest over the laps (empty under mlo).
  struct Backoffs {
    std::vector<Eigen::VectorXd> sigma;  // positions 0..H
    std::vector<Eigen::VectorXd> input;  // steps 0..H-1 (closed_loop only)
  };

  // `from`: only positions from..H (and steps from..H-1) are returned (a window's).
  Backoffs Sigmas(const Layout& L, bool* converged, int from = 0) {
    const int A = static_cast<int>(problem.atoms.size());
    const bool closed = model.closed_loop();
    const Eigen::Index rows = problem.input_bounds.H.rows();
    *converged = true;
    if (constant_noise && !L.loop) {
      if (static_cast<int>(first_pass_sigma.size()) < L.H + 1) {
        const int want = std::max(L.H + 1, 2 * static_cast<int>(first_pass_sigma.size()));
        std::vector<Eigen::VectorXd> means(want, problem.initial.mean);
        first_pass_sigma.assign(want, Eigen::VectorXd::Zero(A));
        first_pass_input.assign(closed ? want : 0, Eigen::VectorXd::Zero(rows));
        internal::VisitChanceCovariances(dynamics, model, problem.initial, means, std::nullopt, 1, 1.0,
                                         [&](int k, const Eigen::MatrixXd& C, const Eigen::MatrixXd& D) {
                                           for (int a = 0; a < A; ++a) first_pass_sigma[k](a) = std::sqrt(Sigma2(a, C));
                                           if (closed) first_pass_input[k] = model.InputBackoff(D);
                                         });
      }
      Backoffs b;
      b.sigma.assign(first_pass_sigma.begin() + from, first_pass_sigma.begin() + L.H + 1);
      if (closed) b.input.assign(first_pass_input.begin() + from, first_pass_input.begin() + L.H);
      return b;
    }
    Backoffs b;
    b.sigma.assign(L.H + 1, Eigen::VectorXd::Zero(A));
    if (closed) b.input.assign(L.H, Eigen::VectorXd::Zero(rows));
    std::vector<Eigen::VectorXd> means(L.H + 1, problem.initial.mean);
    const bool floor = references.empty() && floor_round;
    // Under execution.noise: expected (not in the floor round) the rounds' S and D are S~, D~.
    const decltype(LapOptions::step) chance_step =
        floor || !model.expected_noise() ? nullptr : ExpectedNoiseLapStep(problem);
    for (std::size_t r = 0; r < std::max<std::size_t>(1, references.size()); ++r) {
      if (!references.empty()) {
        const std::vector<Eigen::VectorXd>& ref = references[r];
        for (int k = 0; k <= L.H; ++k) means[k] = ref[std::min<std::size_t>(k, ref.size() - 1)];
      }
      const internal::ChanceCovarianceRun run = internal::VisitChanceCovariances(
          floor ? *floor_dynamics : dynamics, model, problem.initial, means, L.loop, options.max_laps,
          options.lap_tolerance,
          [&](int k, const Eigen::MatrixXd& C, const Eigen::MatrixXd& D) {
            for (int a = 0; a < A; ++a) b.sigma[k](a) = std::max(b.sigma[k](a), std::sqrt(Sigma2(a, C)));
            if (closed && k < L.H) b.input[k] = b.input[k].cwiseMax(model.InputBackoff(D));
          },
          chance_step);
      *converged = *converged && run.converged;
    }
    // With references, the round's own plan moves its means off them, and the LP puts a
    // binding back-off exactly at the bound: a relative slack of kReferenceSlack keeps a change
    // far below the rounds' resolution (7e-7 on a back-off of 0.6 in a held-out patrol under
    // execution.noise: expected, 4 rounds in a row) from failing the verification.
    if (!references.empty()) {
      for (Eigen::VectorXd& s : b.sigma) s *= 1.0 + kReferenceSlack;
      for (Eigen::VectorXd& u : b.input) u *= 1.0 + kReferenceSlack;
    }
    if (from > 0) {
      b.sigma.erase(b.sigma.begin(), b.sigma.begin() + from);
      if (closed) b.input.erase(b.input.begin(), b.input.begin() + from);
    }
    return b;
  }
  static constexpr double kReferenceSlack = 1e-4;

  // Column indices.
  int MeanCol(int k, int i) const { return k * n + i; }
  int PosCol(const Layout& L, int k, int j) const { return (L.H + 1) * n + k * 2 * m + j; }
  int NegCol(const Layout& L, int k, int j) const { return PosCol(L, k, j) + m; }

  double Margin(double a) const { return options.margin * (1.0 + std::abs(a)); }

  void AddLiteralRow(SparseLp* lp, int k, const Literal& lit, const Eigen::VectorXd& sigma) const {
    const Atom& atom = problem.atoms[lit.atom];
    const double s = lit.negated ? -1.0 : 1.0;
    const int row = lp->AddRow(-kInf, s * atom.a - atom.q * sigma(lit.atom) - Margin(atom.a));
    for (int i : atom_support[lit.atom]) lp->Add(row, MeanCol(k, i), s * atom.h(i));
  }

  // Slack of a literal at a mean: >= 0 iff its LP row holds.
  double LiteralSlack(const Literal& lit, const Eigen::VectorXd& x, int k, const Eigen::VectorXd& sigma) const {
    const Atom& atom = problem.atoms[lit.atom];
    const double s = lit.negated ? -1.0 : 1.0;
    double hm = 0.0;
    for (int i : atom_support[lit.atom]) hm += atom.h(i) * x(MeanCol(k, i));
    // In the search's units: only its sign and its order among literals are used.
    return (s * (atom.a - hm) - atom.q * sigma(lit.atom) - Margin(atom.a)) / atom_length[lit.atom];
  }

  double DisjunctSlack(const std::vector<Literal>& conj, const Eigen::VectorXd& x, int k,
                       const Eigen::VectorXd& sigma) const {
    double v = kInf;
    for (const Literal& l : conj) v = std::min(v, LiteralSlack(l, x, k, sigma));
    return v;
  }

  // picks[k][i]: disjunct of item i of position k's cell, or -1 (the item left out).
  using Picks = std::vector<std::vector<int>>;

  SparseLp BuildLp(const Layout& L, const Backoffs& backoffs, const Picks& picks) const {
    const std::vector<Eigen::VectorXd>& sigma = backoffs.sigma;
    const bool closed = model.closed_loop();
    SparseLp lp;
    const int cols = (L.H + 1) * n + L.H * 2 * m;
    lp.objective = Eigen::VectorXd::Zero(cols);
    lp.col_lower = Eigen::VectorXd::Constant(cols, -kInf);
    lp.col_upper = Eigen::VectorXd::Constant(cols, kInf);
    const StateBounds& sb = problem.state_bounds;
    for (int k = 0; k <= L.H; ++k)
      for (int i = 0; i < n; ++i) {
        const int c = MeanCol(k, i);
        if (k == 0) {
          lp.col_lower(c) = lp.col_upper(c) = start_mean ? (*start_mean)(i) : problem.initial.mean(i);
          continue;
        }
        if (std::isfinite(sb.lower(i))) lp.col_lower(c) = sb.lower(i) + Margin(sb.lower(i));
        if (std::isfinite(sb.upper(i))) lp.col_upper(c) = sb.upper(i) - Margin(sb.upper(i));
      }
    const InputBounds& ib = problem.input_bounds;
    const LinearSystem& sys = problem.system;
    for (int k = 0; k < L.H; ++k) {
      for (int j = 0; j < m; ++j) {
        const int p = PosCol(L, k, j), q = NegCol(L, k, j);
        lp.objective(p) = lp.objective(q) = 1.0;
        lp.col_lower(p) = lp.col_lower(q) = 0.0;
        if (ib.is_box && !closed) {
          const double lo = ib.lower(j) + Margin(ib.lower(j)), hi = ib.upper(j) - Margin(ib.upper(j));
          if (lo <= 0.0 && hi >= 0.0) {
            lp.col_upper(p) = hi;
            lp.col_upper(q) = -lo;
          } else {
            const int row = lp.AddRow(lo, hi);
            lp.Add(row, p, 1.0);
            lp.Add(row, q, -1.0);
          }
        }
      }
      // General bounds H u <= c, and under closed_loop every bound (a box too) as the executed
      // input u + F e keeps it: H_r u + q sqrt(H_r F D_k F' H_r') <= c_r (D_k fixed: linear).
      if (!ib.is_box || closed)
        for (int r = 0; r < ib.H.rows(); ++r) {
          const double backoff = closed ? backoffs.input[k](r) : 0.0;
          const int row = lp.AddRow(-kInf, ib.c(r) - backoff - Margin(ib.c(r)));
          for (int j = 0; j < m; ++j) {
            lp.Add(row, PosCol(L, k, j), ib.H(r, j));
            lp.Add(row, NegCol(L, k, j), -ib.H(r, j));
          }
        }
      // m_{k+1} - A m_k - B (u+ - u-) = 0
      for (int i = 0; i < n; ++i) {
        const double room = dynamics_slack.size() ? dynamics_slack(i) : 0.0;
        const int row = room > 0 ? lp.AddRow(-room, room) : lp.AddRow(0.0, 0.0);
        lp.Add(row, MeanCol(k + 1, i), 1.0);
        for (int c = 0; c < n; ++c) lp.Add(row, MeanCol(k, c), -sys.A(i, c));
        for (int j = 0; j < m; ++j) {
          lp.Add(row, PosCol(L, k, j), -sys.B(i, j));
          lp.Add(row, NegCol(L, k, j), sys.B(i, j));
        }
      }
    }
    if (L.loop)
      for (int i = 0; i < n; ++i) {
        const int row = lp.AddRow(0.0, 0.0);
        lp.Add(row, MeanCol(L.H, i), 1.0);
        lp.Add(row, MeanCol(*L.loop, i), -1.0);
      }
    for (int k = 0; k < L.positions(); ++k) {
      const CellInfo& cell = cells[L.cell_of[k]];
      for (const Literal& lit : cell.convex) AddLiteralRow(&lp, k, lit, sigma[k]);
      for (std::size_t i = 0; i < cell.items.size(); ++i)
        if (picks[k][i] >= 0)
          for (const Literal& lit : cell.items[i].disjuncts[picks[k][i]]) AddLiteralRow(&lp, k, lit, sigma[k]);
    }
    return lp;
  }

  internal::SparseLpResult RunLp(const SparseLp& lp) {
    CheckTime();
    ++lp_solves;
    last_cols = lp.cols();
    last_rows = lp.rows();
    try {
      return internal::SolveSparseLp(lp, options.solver == LpSolver::kGlpk ? internal::SparseLpSolver::kGlpk
                                                                           : internal::SparseLpSolver::kClp,
                                     &lp_cache, stop);
    } catch (const Interrupted&) {
      throw TimeUp{};  // the stop flag, inside the simplex: kTimeout, as between the LPs
    }
  }

  // One MIP solve of the stage (first feasible point), counted, with at most `limit` seconds
  // and never past the time budget; the stop flag is a TimeUp. `limit` < 0: the time left.
  internal::SparseMilpResult RunMilp(const SparseLp& milp, const std::vector<int>& binaries, double* limit) {
    CheckTime();
    const double left = options.time_budget - std::chrono::duration<double>(Clock::now() - start).count();
    *limit = *limit < 0 ? std::max(1e-3, left) : std::min(*limit, std::max(1e-3, left));
    ++milp_solves;
    last_cols = milp.cols();
    last_rows = milp.rows();
    const internal::SparseMilpResult r = internal::SolveSparseMilp(
        milp, binaries,
        options.milp_solver == MilpSolver::kGlpk ? internal::SparseMilpSolver::kGlpk : internal::SparseMilpSolver::kCbc,
        *limit, /*first_feasible=*/true, stop);
    if (r.interrupted) throw TimeUp{};  // the stop flag: kTimeout, as for the LPs
    return r;
  }

  enum class ProbeStatus { kFeasible, kRelaxedInfeasible, kPickFailed, kBadCell };
  struct ProbeOut {
    ProbeStatus status = ProbeStatus::kPickFailed;
    Eigen::VectorXd x;
    std::string why;
  };

  // The probe of a layout (lp_probe.cc): the LP without disjunctions, then the MILP path
  // (MilpProbe) or the LP disjunct choice. kFeasible with the point; kRelaxedInfeasible when
  // the LP without disjunctions (or the MILP) is infeasible, exact for these durations;
  // kPickFailed when no choice was found; kBadCell for a cell that cannot hold or has too many
  // disjuncts.
  ProbeOut Probe(const Layout& L, const Backoffs& backoffs);

  // The MILP path of Probe (milp_stage.cc): `x` solves the LP without disjunctions. Every item
  // of the layout is encoded by its tree, lazily: the root conjuncts x violates are added (big-M,
  // binaries) and the MILP solved, its choice polished by the LP of the chosen literals, until
  // the point satisfies every item. MILP infeasible: kRelaxedInfeasible (exact for these
  // durations, as the LP's); time limit: kPickFailed. `fallback` set (and nothing decided) when
  // the model is too large or cannot be big-M encoded; out.x is then `x` again.
  ProbeOut MilpProbe(const Layout& L, const Backoffs& backoffs, Eigen::VectorXd x, std::string* fallback);

  // The LP row of a literal at position k (as AddLiteralRow).
  internal::LiteralRow LiteralRowAt(int k, const Literal& lit, const Eigen::VectorXd& sigma) const {
    const Atom& atom = problem.atoms[lit.atom];
    const double s = lit.negated ? -1.0 : 1.0;
    internal::LiteralRow r;
    r.rhs = s * atom.a - atom.q * sigma(lit.atom) - Margin(atom.a);
    for (int i : atom_support[lit.atom]) {
      r.cols.push_back(MeanCol(k, i));
      r.vals.push_back(s * atom.h(i));
    }
    return r;
  }

  // SolveHorizon's repair: the binary of every leaf, or conjunction of leaves, at a position
  // k < means.size() whose literals hold at means[k] (with the MILP's back-offs) is fixed at 1.
  void KeepReferenceLiterals(const internal::PositionDag& dag, const std::vector<int>& columns,
                             const std::vector<Eigen::VectorXd>& means, const Backoffs& backoffs,
                             SparseLp* milp) const {
    using Kind = internal::PositionDag::Kind;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(milp->cols());
    for (std::size_t k = 0; k < means.size(); ++k)
      for (int i = 0; i < n; ++i) x(MeanCol(static_cast<int>(k), i)) = means[k](i);
    const int kept = static_cast<int>(means.size());
    auto holds = [&](const internal::PositionDag::Node& leaf) {
      return leaf.position < kept && LiteralSlack(leaf.literal, x, leaf.position, backoffs.sigma[leaf.position]) >= 0;
    };
    for (std::size_t i = 0; i < dag.nodes.size(); ++i) {
      const internal::PositionDag::Node& node = dag.nodes[i];
      if (columns[i] < 0) continue;
      bool keep = false;
      if (node.kind == Kind::kLeaf) {
        keep = holds(node);
      } else if (dag.IsBox(static_cast<int>(i)) && !node.children.empty()) {
        keep = std::all_of(node.children.begin(), node.children.end(), [&](int c) { return holds(dag.nodes[c]); });
      }
      if (keep) milp->col_lower(columns[i]) = 1.0;
    }
  }

  ProbeOut ProbeLayout(const Layout& L, bool* converged) {
    const Backoffs backoffs = Sigmas(L, converged);
    return Probe(L, backoffs);
  }

  // A window of layout L (long horizons, constant noise; see Solve): positions s..H are
  // optimized, the mean at s fixed to that of `prev_x` (a solution over `prev`, whose positions
  // 0..s are those of L: the same cells, the same durations), and positions 0..s-1 keep
  // `prev_x`. The LP is L's restricted to the window (the same rows and back-offs, by absolute
  // position), so a feasible window joined to prev_x's prefix is a feasible point of L's LP;
  // its x is returned over L's columns. An infeasible window says nothing about L (the fixed
  // prefix may be what blocks it): the caller falls back to ProbeLayout.
  ProbeOut WindowProbe(const Layout& L, int s, const Layout& prev, const Eigen::VectorXd& prev_x) {
    bool converged = true;
    const Backoffs b = Sigmas(L, &converged, s);  // (positions s..H: the window's)
    Layout W;
    W.cell_of.assign(L.cell_of.begin() + s, L.cell_of.end());
    W.H = L.H - s;
    if (L.loop) W.loop = *L.loop - s;
    Eigen::VectorXd x0(n);
    for (int i = 0; i < n; ++i) x0(i) = prev_x(MeanCol(s, i));
    start_mean = &x0;
    ProbeOut o;
    try {
      o = Probe(W, b);
    } catch (...) {
      start_mean = nullptr;
      throw;
    }
    start_mean = nullptr;
    if (o.status != ProbeStatus::kFeasible) return o;
    Eigen::VectorXd x(static_cast<Eigen::Index>((L.H + 1) * n + L.H * 2 * m));
    for (int k = 0; k <= L.H; ++k)
      for (int i = 0; i < n; ++i) x(MeanCol(k, i)) = k < s ? prev_x(MeanCol(k, i)) : o.x(MeanCol(k - s, i));
    for (int k = 0; k < L.H; ++k)
      for (int j = 0; j < m; ++j) {
        x(PosCol(L, k, j)) = k < s ? prev_x(PosCol(prev, k, j)) : o.x(PosCol(W, k - s, j));
        x(NegCol(L, k, j)) = k < s ? prev_x(NegCol(prev, k, j)) : o.x(NegCol(W, k - s, j));
      }
    o.x = std::move(x);
    return o;
  }
  const Eigen::VectorXd* start_mean = nullptr;  // the mean at position 0 (else the initial one)

  Plan MakePlan(const Layout& L, const Eigen::VectorXd& x) const {
    Plan plan;
    for (int k = 0; k < L.H; ++k) {
      Eigen::VectorXd u(m);
      for (int j = 0; j < m; ++j) u(j) = x(PosCol(L, k, j)) - x(NegCol(L, k, j));
      plan.inputs.push_back(std::move(u));
    }
    plan.loop_start = L.loop;
    plan.beliefs = SimulatePlan(dynamics, problem.initial, plan.inputs);
    plan.cells = L.cell_of;
    if (L.loop) plan.cells.push_back(path.loop ? *path.loop : 0);
    return plan;
  }

  std::vector<Eigen::VectorXd> MeansOf(const Layout& L, const Eigen::VectorXd& x) const {
    std::vector<Eigen::VectorXd> means(L.H + 1, Eigen::VectorXd(n));
    for (int k = 0; k <= L.H; ++k)
      for (int i = 0; i < n; ++i) means[k](i) = x(MeanCol(k, i));
    return means;
  }

  // Growth of one duration: after this many disjunct-choice failures in a row the growth stops
  // (growth_cut) when pick_failure_limit > 0; 0: up to the limit.
  int pick_failure_limit = 0;
  bool growth_cut = false;

  // Least d in [from, limit] for which probe(d) is feasible (exponential growth, then bisection
  // when options.minimal_durations). Returns -1 if none; `relaxed_only`: every failure was an
  // infeasible relaxation.
  template <typename F>
  int LeastFeasible(int from, int limit, F&& probe, ProbeOut* best, bool* relaxed_only) {
    *relaxed_only = true;
    int last_bad = from - 1, good = -1, pick_failures = 0;
    for (int step = 1, d = from; d <= limit; d = std::min(limit, last_bad + step), step *= 2) {
      if (pick_failure_limit > 0 && pick_failures >= pick_failure_limit) {
        growth_cut = true;  // the caller tries slower arrivals first, and the full growth last
        break;
      }
      ProbeOut o = probe(d);
      pick_failures = o.status == ProbeStatus::kPickFailed ? pick_failures + 1 : 0;
      if (o.status == ProbeStatus::kFeasible) {
        good = d;
        *best = std::move(o);
        break;
      }
      if (o.status == ProbeStatus::kBadCell) {
        *best = std::move(o);
        *relaxed_only = false;
        return -1;
      }
      if (o.status != ProbeStatus::kRelaxedInfeasible) *relaxed_only = false;
      *best = std::move(o);
      last_bad = d;
      if (d == limit) break;
    }
    if (good < 0) return -1;
    while (options.minimal_durations && good - last_bad > 1) {
      const int mid = last_bad + (good - last_bad) / 2;
      ProbeOut o = probe(mid);
      if (o.status == ProbeStatus::kFeasible) {
        good = mid;
        *best = std::move(o);
      } else {
        last_bad = mid;
      }
    }
    return good;
  }
};

}  // namespace idprtl
