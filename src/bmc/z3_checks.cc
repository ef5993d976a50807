// The discrete planner's Z3 checks: one call of Next over growing bounds (with the soft
// blocks' guards assumed, and what an unsat core says), the shortest bound by bisection, and
// the abstract path read from a model.

#include <z3++.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "abstraction/exact_real.h"
#include "bmc/z3_planner.h"
#include "bmc/lasso.h"
#include "common/z3_interrupt.h"
#include "idprtl/belief.h"
#include "idprtl/bmc.h"
#include "idprtl/interrupt.h"
#include "idprtl/ltl.h"

namespace idprtl {
namespace internal {

AbstractPath Z3Planner::Extract(const z3::model& model, int K) {
  auto holds = [&](const z3::expr& e) { return model.eval(e, true).is_true(); };
  const Bound& bound = bounds.at(K);
  std::optional<int> select;
  for (int i = 1; i <= K; ++i)
    if (holds(bound.select[i])) select = i;
  const int last = select ? K - 1 : K;  // with a loop, position K repeats position L-1
  std::vector<CellAndRequired> items;
  std::optional<int> loop;
  for (int k = 0; k <= last; ++k) {
    if (k >= 1 && holds(positions[k].init)) continue;  // a stutter of the initial state
    if (select && k == *select - 1) loop = static_cast<int>(items.size());
    CellAndRequired item;
    for (size_t s = 0; s < subformulas.size(); ++s) {
      if (holds(positions[k].label[s])) item.label.push_back(subformulas[s]);
      if (!IsConstant(static_cast<int>(s)) && holds(positions[k].req[s]))
        item.required.push_back(subformulas[s]);
    }
    items.push_back(std::move(item));
  }
  Lasso<CellAndRequired> canonical = Canonical(items, loop);
  AbstractPath path;
  path.loop = canonical.loop;
  path.bound = K;
  for (auto& item : canonical.cells) {
    path.labels.push_back(std::move(item.label));
    path.required.push_back(std::move(item.required));
  }
  // An interrupt (the stop flag, e.g. raised by the proof thread's proof) can cut the model's
  // evaluation short after a `sat`: then the check counts as interrupted, not as a bug.
  if (!HoldsOnSets(formula, path.required, path.loop) && StopRaised(options.stop))
    throw z3::exception("canceled");
  if (!HoldsOnSets(formula, path.required, path.loop))
    throw std::logic_error(
        "DiscretePlanner: internal error: the solver's required sets do not "
        "satisfy the formula");
  if (options.minimize) path.required = MinimizeRequired(formula, path.required, path.loop);
  return path;
}

int Z3Planner::Shorten(int K, Clock::time_point t0, z3::model* model, Statistics* st) {
  int lo = largest_unsat_bound + 1, hi = K;
  while (lo < hi) {
    const int mid = lo + (hi - lo) / 2;
    unsigned timeout_ms = UINT_MAX;
    if (options.time_budget_seconds > 0) {
      const double left = options.time_budget_seconds - SecondsSince(t0);
      if (left <= 0) break;
      timeout_ms = static_cast<unsigned>(std::min(left * 1000.0 + 1.0, 4.0e9));
    }
    SetSolverParams(timeout_ms);
    z3::expr_vector assumptions(ctx);
    assumptions.push_back(bounds.at(K).act);
    for (int k = 1; k <= K - mid; ++k) assumptions.push_back(positions[k].st);
    for (const auto& entry : soft_guards) assumptions.push_back(entry.second);
    const auto tc = Clock::now();
    const z3::check_result answer = solver.check(assumptions);
    st->z3_seconds += SecondsSince(tc);
    ++st->checks;
    if (answer == z3::sat) {
      hi = mid;
      *model = solver.get_model();
    } else if (answer == z3::unsat) {
      lo = mid + 1;
      largest_unsat_bound = std::max(largest_unsat_bound, mid);
    } else {
      break;
    }
  }
  return hi;
}

Z3Planner::Result Z3Planner::Next(Clock::time_point t0) {
  Result result;
  Statistics& st = result.statistics;
  auto finish = [&]() {
    st.total_seconds = SecondsSince(t0);
    return result;
  };
  try {
    if (current_bound < 0) current_bound = options.initial_bound;
    while (true) {
      const int K = current_bound;
      st.bound = K;
      if (StopRaised(options.stop)) {
        result.status = Status::kUnknown;
        result.bound = K;
        result.message = "interrupted";
        return finish();
      }
      if (!bounds.count(K)) {
        const auto te = Clock::now();
        AddBound(K);
        st.encoding_seconds += SecondsSince(te);
        st.z3_seconds += SecondsSince(te);
      }
      unsigned timeout_ms = UINT_MAX;
      if (options.time_budget_seconds > 0) {
        const double left = options.time_budget_seconds - SecondsSince(t0);
        if (left <= 0) {
          result.status = Status::kUnknown;
          result.bound = K;
          result.message = "time budget of " + std::to_string(options.time_budget_seconds) +
                           " s exhausted at bound " + std::to_string(K);
          return finish();
        }
        timeout_ms = static_cast<unsigned>(std::min(left * 1000.0 + 1.0, 4.0e9));
      }
      SetSolverParams(timeout_ms);
      z3::expr_vector assumptions(ctx);
      assumptions.push_back(bounds.at(K).act);
      for (const auto& entry : soft_guards) assumptions.push_back(entry.second);
      const auto tc = Clock::now();
      const z3::check_result answer = solver.check(assumptions);
      st.z3_seconds += SecondsSince(tc);
      ++st.checks;
      if (answer == z3::sat) {
        z3::model model = solver.get_model();
        int found_bound = K;
        if (options.shortest) found_bound = Shorten(K, t0, &model, &st);
        result.path = Extract(model, K);
        result.path->bound = found_bound;
        result.status = Status::kPath;
        result.bound = found_bound;
        result.message = "path of " + std::to_string(result.path->size()) + " cells at bound " +
                         std::to_string(K);
        return finish();
      }
      if (answer == z3::unknown) {
        result.status = Status::kUnknown;
        result.bound = K;
        result.message = StopRaised(options.stop)
                             ? "interrupted"
                             : "z3: " + solver.reason_unknown() + " at bound " + std::to_string(K);
        return finish();
      }
      const z3::expr_vector core = solver.unsat_core();
      if (core.empty()) {
        result.status = Status::kExhausted;
        result.bound = options.max_bound;
        result.no_path_at_any_bound = true;
        result.message =
            "no path at any bound: the bound-independent constraints are "
            "unsatisfiable";
        return finish();
      }
      // Which assumptions the core holds: the bound's literal, soft guards.
      bool bound_in_core = false, soft_in_core = false;
      for (unsigned i = 0; i < core.size(); ++i) {
        if (z3::eq(core[i], bounds.at(K).act)) bound_in_core = true;
        else soft_in_core = true;  // (only the bound's literal and soft guards are assumed)
      }
      if (!bound_in_core) {
        // The soft blocks with the bound-independent constraints exclude every bound.
        result.status = Status::kExhausted;
        result.bound = options.max_bound;
        result.soft_blocks_involved = true;
        result.soft_blocks_at_any_bound = true;
        result.message = "no path at any bound that the soft blocks leave";
        return finish();
      }
      largest_unsat_bound = std::max(largest_unsat_bound, K);
      if (K >= options.max_bound) {
        result.status = Status::kExhausted;
        result.bound = K;
        result.soft_blocks_involved = soft_in_core;
        result.message = "no path up to bound " + std::to_string(K);
        return finish();
      }
      current_bound = NextBound(K);
    }
  } catch (const z3::exception& e) {
    result.status = Status::kUnknown;
    result.path.reset();
    result.message = StopRaised(options.stop) ? "interrupted" : std::string("z3 error: ") + e.msg();
    return finish();
  }
}

}  // namespace internal
}  // namespace idprtl
