// The convex stage's probe of one layout (ConvexStage::Impl::Probe), over fixed durations: the
// LP without disjunctions first (infeasible: exact for these durations); then, where a cell's
// subformulas take the MILP path, MilpProbe (milp_stage.cc); else the LP disjunct choice: every
// item of a cell (a subformula's DNF, convex_stage_impl.h CellInfo) gets one disjunct, chosen
// by its slack at the LP's last point and repaired where the LP of the chosen literals says no
// (a cleared choice; in cells whose DNF is too large, also the violated stretch split in halves
// and the choices before it dropped in growing windows: docs/feasibility_search.md, "The LP
// disjunct choice in large teams").

#include <algorithm>
#include <string>
#include <vector>

#include "trajopt/convex_stage_impl.h"

namespace idprtl {

ConvexStage::Impl::ProbeOut ConvexStage::Impl::Probe(const Layout& L, const Backoffs& backoffs) {
  const std::vector<Eigen::VectorXd>& sigma = backoffs.sigma;
  ProbeOut out;
  for (int j : L.cell_of)
    if (cells[j].unsatisfiable || cells[j].too_many_disjuncts) {
      out.status = ProbeStatus::kBadCell;
      out.why = cells[j].unsatisfiable ? "a required subformula of cell " + std::to_string(j) + " is false"
                                       : "cell " + std::to_string(j) + " has a subformula with more than " +
                                             std::to_string(options.max_disjuncts) + " disjuncts";
      return out;
    }
  Picks picks(L.positions());
  bool any_items = false;
  for (int k = 0; k < L.positions(); ++k) {
    picks[k].assign(cells[L.cell_of[k]].items.size(), -1);
    any_items = any_items || !picks[k].empty();
  }
  internal::SparseLpResult r = RunLp(BuildLp(L, backoffs, picks));
  if (r.status != SparseLpStatus::kOptimal) {
    out.status = ProbeStatus::kRelaxedInfeasible;
    out.why = "the LP without disjunctions is infeasible";
    return out;
  }
  if (!any_items) {
    out.status = ProbeStatus::kFeasible;
    out.x = std::move(r.x);
    return out;
  }
  bool milp = false;
  for (int j : L.cell_of) milp = milp || cells[j].milp;
  std::string fallback;  // why the MILP was not solved
  if (milp) {
    ProbeOut o = MilpProbe(L, backoffs, std::move(r.x), &fallback);
    if (fallback.empty()) return o;
    r.x = std::move(o.x);
    for (int j : L.cell_of)
      if (cells[j].milp && std::any_of(cells[j].items.begin(), cells[j].items.end(),
                                       [](const Item& it) { return it.milp_only; })) {
        out.status = ProbeStatus::kBadCell;
        out.why = fallback + "; cell " + std::to_string(j) + " has a subformula with more than " +
                  std::to_string(options.max_disjuncts) + " disjuncts";
        return out;
      }
  }
  Eigen::VectorXd x = std::move(r.x);
  bool fallback_cells = false;
  for (int j : L.cell_of) fallback_cells = fallback_cells || cells[j].milp_fallback;
  const Eigen::VectorXd relaxed = fallback_cells && fallback.empty() ? x : Eigen::VectorXd();
  // Positions in order: where x satisfies a disjunct, the one with the largest slack is kept;
  // at the first stretch where it satisfies none, one disjunct is chosen for the stretch and
  // the LP solved again; later positions stay free until x reaches them. Where no disjunct
  // fits the stretch: the earlier choices are dropped once; then, in cells whose DNF is too
  // large, shorter stretches and the choices of the positions just before it
  // (docs/feasibility_search.md, "The LP disjunct choice in large teams").
  int budget = 8 * L.positions() + 64;  // LPs per probe
  bool cleared = false;
  for (;;) {
    int seg_start = -1, seg_end = -1, seg_item = -1;
    for (int k = 0; k < L.positions() && seg_start < 0; ++k) {
      const CellInfo& cell = cells[L.cell_of[k]];
      for (std::size_t i = 0; i < cell.items.size(); ++i) {
        if (picks[k][i] >= 0) continue;
        int best = -1;
        double best_slack = -kInf;
        for (std::size_t d = 0; d < cell.items[i].disjuncts.size(); ++d) {
          const double sl = DisjunctSlack(cell.items[i].disjuncts[d], x, k, sigma[k]);
          if (sl > best_slack) best_slack = sl, best = static_cast<int>(d);
        }
        if (best_slack >= 0.0) {
          picks[k][i] = best;
        } else if (seg_start < 0) {
          seg_start = seg_end = k;
          seg_item = static_cast<int>(i);
        }
      }
    }
    if (seg_start < 0) break;
    // The stretch: following positions of the same cell where the item is violated.
    const int cell_index = L.cell_of[seg_start];
    const Item& item = cells[cell_index].items[seg_item];
    auto violated = [&](int k) {
      for (const auto& conj : item.disjuncts)
        if (DisjunctSlack(conj, x, k, sigma[k]) >= 0.0) return false;
      return true;
    };
    while (seg_end + 1 < L.positions() && L.cell_of[seg_end + 1] == cell_index &&
           picks[seg_end + 1][seg_item] < 0 && violated(seg_end + 1))
      ++seg_end;
    // The disjuncts by their worst slack over the stretch, the least violated first.
    auto order = [&]() {
      std::vector<std::pair<double, int>> o;
      for (std::size_t d = 0; d < item.disjuncts.size(); ++d) {
        double worst = kInf;
        for (int k = seg_start; k <= seg_end; ++k)
          worst = std::min(worst, DisjunctSlack(item.disjuncts[d], x, k, sigma[k]));
        o.push_back({-worst, static_cast<int>(d)});
      }
      std::sort(o.begin(), o.end());
      return o;
    };
    auto place = [&]() {
      for (const auto& [unused, d] : order()) {
        if (--budget < 0) return false;
        for (int k = seg_start; k <= seg_end; ++k) picks[k][seg_item] = d;
        internal::SparseLpResult t = RunLp(BuildLp(L, backoffs, picks));
        if (t.status == SparseLpStatus::kOptimal) {
          x = std::move(t.x);
          return true;
        }
      }
      for (int k = seg_start; k <= seg_end; ++k) picks[k][seg_item] = -1;
      return false;
    };
    if (place()) continue;
    if (!cleared && budget > 0) {
      // The earlier choices may be what blocks this stretch: drop them once and try again.
      cleared = true;
      for (auto& row : picks) std::fill(row.begin(), row.end(), -1);
      if (place()) continue;
    }
    // Cells whose DNF is too large (kAuto: the conjuncts are items of their own, and the MILP,
    // which seldom finds a point of a large team within its second, is next): a stretch that
    // no single disjunct fits (one robot passing another goes from one side of it to the
    // next) is split, its first half getting a disjunct of its own, and so on down to one
    // position; the positions after it stay free, and the next round finds their stretch.
    // (Not in small-DNF cells: there it changed durations and lost a deadline plan,
    // docs/feasibility_search.md.)
    if (cells[cell_index].milp_fallback) {
      bool placed = false;
      while (!placed && seg_end > seg_start && budget > 0) {
        seg_end = seg_start + (seg_end - seg_start - 1) / 2;
        placed = place();
      }
      // The choices just before the stretch, and the other items' at its first position, may
      // be what blocks it (a third robot in the way): they are dropped, in windows of 2, 4,
      // 8, ... positions back (the whole prefix last).
      for (int w = 2; !placed && budget > 0; w *= 2) {
        const int from = std::max(0, seg_start - w);
        for (int k = from; k <= seg_start; ++k) std::fill(picks[k].begin(), picks[k].end(), -1);
        placed = place();
        if (from == 0) break;
      }
      if (placed) continue;
    }
    if (relaxed.size() > 0) {
      // kAuto, a cell whose DNF is too large: the MILP decides where the choice failed.
      std::string unused;
      ProbeOut o = MilpProbe(L, backoffs, relaxed, &unused);
      if (unused.empty()) return o;
      fallback = unused;
    }
    out.status = ProbeStatus::kPickFailed;
    out.why = (fallback.empty() ? "" : fallback + "; ") + "no disjunct of a subformula of cell " +
              std::to_string(cell_index) + " works on positions " + std::to_string(seg_start) + ".." +
              std::to_string(seg_end);
    return out;
  }
  out.status = ProbeStatus::kFeasible;
  out.x = std::move(x);
  return out;
}

}  // namespace idprtl
