// The convex stage's MILP path (issue 23): ConvexStage::Impl::MilpProbe. A layout whose cells
// hold disjunctive subformulas (convex_stage_impl.h, CellInfo::milp) is solved with binaries
// over the fixed durations instead of the LP disjunct choice; disjunction_milp.h encodes the
// AND/OR trees, sparse_milp.h solves.

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "trajopt/convex_stage_impl.h"
#include "trajopt/disjunction_milp.h"
#include "trajopt/sparse_milp.h"

namespace idprtl {

namespace {
// Lazy rounds of one probe at most (each adds the violated conjuncts and solves one MIP).
constexpr int kMaxMilpRounds = 64;
}  // namespace

ConvexStage::Impl::ProbeOut ConvexStage::Impl::MilpProbe(const Layout& L, const Backoffs& backoffs, Eigen::VectorXd x,
                                                         std::string* fallback) {
  const std::vector<Eigen::VectorXd>& sigma = backoffs.sigma;
  ProbeOut out;
  fallback->clear();
  // The base LP: every convex row, no disjunctive one (the relaxation x solves).
  Picks none(L.positions());
  for (int k = 0; k < L.positions(); ++k) none[k].assign(cells[L.cell_of[k]].items.size(), -1);
  const SparseLp base = BuildLp(L, backoffs, none);
  // The conjuncts (position, item, tree node) encoded so far, and their encodings.
  struct Encoded {
    int k, item, node;
    internal::EncodedNode enc;
  };
  std::vector<Encoded> encoded;
  std::vector<std::vector<std::vector<char>>> done(L.positions());  // [k][item][conjunct]
  std::vector<std::vector<std::vector<int>>> conj(L.positions());
  for (int k = 0; k < L.positions(); ++k) {
    const CellInfo& cell = cells[L.cell_of[k]];
    for (const Item& it : cell.items) {
      conj[k].push_back(it.tree.Conjuncts());
      done[k].push_back(std::vector<char>(conj[k].back().size(), 0));
    }
  }
  SparseLp milp = base;
  std::vector<int> binaries;
  for (int round = 0;; ++round) {
    // The conjuncts x violates (the literal rows' slack, as the LP path checks disjuncts).
    int added = 0;
    for (int k = 0; k < L.positions(); ++k) {
      const CellInfo& cell = cells[L.cell_of[k]];
      auto slack = [&](const Literal& l) { return LiteralSlack(l, x, k, sigma[k]); };
      for (std::size_t i = 0; i < cell.items.size(); ++i) {
        const internal::DisjunctionTree& tree = cell.items[i].tree;
        for (std::size_t c = 0; c < conj[k][i].size(); ++c) {
          if (done[k][i][c] || internal::TreeHolds(tree, conj[k][i][c], slack)) continue;
          if (static_cast<int>(binaries.size()) + tree.Binaries(conj[k][i][c]) > options.max_binaries) {
            *fallback = "the MILP would exceed " + std::to_string(options.max_binaries) + " binaries (max_binaries)";
            out.x = std::move(x);
            return out;
          }
          Encoded e{k, static_cast<int>(i), conj[k][i][c], {}};
          auto row_of = [&](const Literal& l) { return LiteralRowAt(k, l, sigma[k]); };
          if (!internal::EncodeTree(tree, e.node, -1, row_of, &milp, &binaries, &e.enc)) {
            *fallback = "a disjunction of cell " + std::to_string(L.cell_of[k]) +
                        " has a literal over an unbounded state (no big-M)";
            out.x = std::move(x);
            return out;
          }
          done[k][i][c] = 1;
          encoded.push_back(std::move(e));
          ++added;
        }
      }
    }
    if (added == 0) {
      out.status = ProbeStatus::kFeasible;
      out.x = std::move(x);
      return out;
    }
    if (round >= kMaxMilpRounds) {
      out.status = ProbeStatus::kPickFailed;
      out.why = "the MILP's lazy rounds (" + std::to_string(kMaxMilpRounds) + ") did not satisfy every disjunction";
      return out;
    }
    double limit = options.milp_time_limit;
    const internal::SparseMilpResult r = RunMilp(milp, binaries, &limit);
    if (r.status == internal::SparseMilpStatus::kTimeLimit) {
      if (limit < options.milp_time_limit) throw TimeUp{};  // the stage's budget ran out inside the MIP
      out.status = ProbeStatus::kPickFailed;
      out.why = "the MILP of " + std::to_string(binaries.size()) + " binaries hit its time limit of " +
                std::to_string(options.milp_time_limit) + " s";
      return out;
    }
    if (r.status == internal::SparseMilpStatus::kInfeasible) {
      // No choice of disjuncts at these durations (a subset of the disjunctions already has
      // none): exact for these durations, as the LP without disjunctions being infeasible.
      out.status = ProbeStatus::kRelaxedInfeasible;
      out.why = "the MILP of the disjunctions (" + std::to_string(binaries.size()) + " binaries) is infeasible";
      return out;
    }
    if (r.status != internal::SparseMilpStatus::kFeasible) {
      out.status = ProbeStatus::kPickFailed;
      out.why = "the MIP solver failed on " + std::to_string(binaries.size()) + " binaries";
      return out;
    }
    // Polish: the LP of the chosen literals (exact rows, no big-M, no integrality tolerance).
    SparseLp polish = base;
    for (const Encoded& e : encoded) {
      std::vector<Literal> lits;
      internal::ChosenLiterals(cells[L.cell_of[e.k]].items[e.item].tree, e.enc, r.x, &lits);
      for (const Literal& l : lits) AddLiteralRow(&polish, e.k, l, sigma[e.k]);
    }
    internal::SparseLpResult p = RunLp(polish);
    if (p.status != SparseLpStatus::kOptimal) {
      out.status = ProbeStatus::kPickFailed;
      out.why = "the LP of the MILP's choice of disjuncts is infeasible (numerics)";
      return out;
    }
    x = std::move(p.x);
  }
}

}  // namespace idprtl
