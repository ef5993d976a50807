// The discrete planner (idprtl/bmc.h): DiscretePlanner::Impl answers the first Next() by the
// explicit search when it can and hands the rest to the Z3 planner (bmc/z3_planner.h, the
// unrolling and its blocks); also the options' check and ExplicitFirstPath. FirstPaths and
// FormatPaths are in path_listing.cc, lassos and MinimizeRequired in lasso.cc.

#include <z3++.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bmc/explicit_first_path.h"
#include "bmc/lasso.h"
#include "bmc/z3_planner.h"
#include "idprtl/belief.h"
#include "idprtl/bmc.h"
#include "idprtl/interrupt.h"
#include "idprtl/ltl.h"

namespace idprtl {

using internal::Canonical;
using internal::Clock;
using internal::HoldsOnSets;
using internal::Lasso;
using internal::SecondsSince;
using internal::Z3Planner;

bool DiscretePlanner::Options::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (max_bound < 0) return fail("max_bound: must be >= 0, got " + std::to_string(max_bound));
  if (initial_bound < 0 || initial_bound > max_bound)
    return fail("initial_bound: must be in [0, max_bound = " + std::to_string(max_bound) +
                "], got " + std::to_string(initial_bound));
  if (!(growth >= 1.0) || !std::isfinite(growth))
    return fail("growth: must be a finite number >= 1");
  if (std::isnan(time_budget_seconds)) return fail("time_budget_seconds: must not be NaN");
  return true;
}

// The planner proper: answers the first Next() by the explicit search when it can
// (bmc/explicit_first_path.h) and creates the Z3 planner only when it is needed, replaying the
// blocks received until then.
struct DiscretePlanner::Impl {
  const Problem& problem;
  Options options;
  std::vector<int> subformulas;
  std::vector<int> sf_index;
  std::vector<char> initial_bits;
  std::vector<int> initial_label;
  std::unique_ptr<Z3Planner> z3;
  // Blocks received before Z3 was needed, with their soft handle (-1: hard).
  std::vector<std::pair<Counterexample, int>> pending;
  std::set<int> soft_in_force;
  int next_handle = 0;
  bool explicit_tried = false;
  int explicit_bound = -1;  // the bound of the explicit path, if one was returned
  std::string explicit_outcome;  // how the explicit search ended
  std::optional<Result> explicit_answer;  // repeated by Next() until the first Block()
  Statistics cumulative;

  Impl(const Problem& p, const Options& o) : problem(p), options(o) {
    std::string error;
    if (!options.IsValid(&error)) throw std::invalid_argument("DiscretePlanner::Options: " + error);
    const Formula& formula = problem.formula;
    subformulas = formula.StateSubformulas();
    sf_index.assign(formula.size(), -1);
    for (size_t i = 0; i < subformulas.size(); ++i) sf_index[subformulas[i]] = static_cast<int>(i);
    for (int node : subformulas) {
      const NodeKind kind = formula.node(node).kind;
      const bool holds = kind == NodeKind::kTrue ||
                         (kind != NodeKind::kFalse && HoldsAtBelief(problem, node, problem.initial));
      initial_bits.push_back(holds);
      if (holds) initial_label.push_back(node);
    }
  }

  Z3Planner& EnsureZ3() {
    if (z3) return *z3;
    try {
      z3 = std::make_unique<Z3Planner>(problem, options, subformulas, sf_index, initial_bits);
      if (explicit_bound >= 0) z3->StartAt(explicit_bound);
      for (const auto& [cx, handle] : pending) z3->Block(cx, handle);
      pending.clear();
    } catch (const z3::exception& e) {
      z3.reset();
      ThrowIfStopRaised(options.stop);
      throw std::runtime_error(std::string("DiscretePlanner: z3 error: ") + e.msg());
    }
    return *z3;
  }

  // The one check of a counterexample, when it is given (Z3 may be created only later).
  void Validate(const Counterexample& cx) const {
    const AbstractPath& path = cx.path;
    auto check_cell = [&](const std::vector<int>& cell, const char* what) {
      for (int node : cell)
        if (node < 0 || node >= problem.formula.size() || sf_index[node] < 0)
          throw std::invalid_argument(std::string("DiscretePlanner::Block: ") + what + ": node " +
                                      std::to_string(node) + " is not a state subformula");
    };
    if (cx.kind == Counterexample::Kind::kPrefix) {
      const int j = cx.failed_cell;
      if (j < 0 || j >= path.size())
        throw std::invalid_argument("DiscretePlanner::Block: failed_cell " + std::to_string(j) +
                                    " is not a cell of the path (" + std::to_string(path.size()) +
                                    " cells)");
      for (int t = 0; t <= j; ++t) check_cell(path.required[t], "required");
      return;
    }
    if (path.labels.empty()) throw std::invalid_argument("DiscretePlanner::Block: empty path");
    if (path.loop && (*path.loop < 1 || *path.loop >= static_cast<int>(path.labels.size())))
      throw std::invalid_argument("DiscretePlanner::Block: loop start " +
                                  std::to_string(*path.loop) + " out of range [1, " +
                                  std::to_string(path.labels.size() - 1) + "]");
    for (const auto& label : path.labels) check_cell(label, "labels");
  }

  void Block(const Counterexample& cx, int handle = -1) {
    Validate(cx);
    explicit_answer.reset();
    if (handle >= 0) soft_in_force.insert(handle);
    if (z3) {
      try {
        z3->Block(cx, handle);
      } catch (const z3::exception& e) {
        ThrowIfStopRaised(options.stop);  // canceled by the stop flag (the time limit): not an error
        throw std::runtime_error(std::string("DiscretePlanner::Block: z3 error: ") + e.msg());
      }
    } else {
      pending.emplace_back(cx, handle);
    }
  }

  void Release(int handle) {
    if (!soft_in_force.erase(handle)) return;
    if (z3) {
      z3->Release(handle);
      return;
    }
    for (auto it = pending.begin(); it != pending.end(); ++it)
      if (it->second == handle) {
        pending.erase(it);
        break;
      }
  }

  void RaiseMaxBound(int bound) {
    if (bound <= options.max_bound) return;
    options.max_bound = bound;
    if (z3) z3->options.max_bound = bound;
  }

  // The explicit search's path as a Result, or nullopt.
  std::optional<Result> ExplicitFirst() {
    const auto t0 = Clock::now();
    internal::ExplicitPathLimits limits;
    limits.stop = options.stop;
    const internal::ExplicitPathSearch search =
        internal::FindExplicitFirstPath(problem, subformulas, initial_bits, options.max_bound, limits);
    explicit_outcome = search.outcome + " after " + std::to_string(search.lps) + " LPs (" +
                       std::to_string(search.programs) + " programs)";
    if (!search.path) return std::nullopt;
    const Formula& formula = problem.formula;
    Lasso<std::vector<int>> canonical = Canonical(search.path->labels, search.path->loop);
    AbstractPath path;
    path.labels = std::move(canonical.cells);
    path.loop = canonical.loop;
    const int cells = static_cast<int>(path.labels.size());
    const int natural = path.loop ? cells : cells - 1;
    if (natural > options.max_bound) {
      explicit_outcome = "a path at bound " + std::to_string(natural) + ", above max_bound " +
                         std::to_string(options.max_bound);
      return std::nullopt;
    }
    path.bound = options.shortest ? natural : std::max(natural, options.initial_bound);
    if (!HoldsOnSets(formula, path.labels, path.loop))
      throw std::logic_error("DiscretePlanner: internal error: the explicit path does not satisfy "
                             "the formula");
    if (options.minimize) {
      path.required = MinimizeRequired(formula, path.labels, path.loop);
    } else {
      for (const auto& label : path.labels) {
        std::vector<int> req;
        for (int node : label)
          if (formula.node(node).kind != NodeKind::kTrue) req.push_back(node);
        path.required.push_back(std::move(req));
      }
    }
    Result result;
    result.status = Status::kPath;
    result.bound = path.bound;
    result.message = "path of " + std::to_string(path.size()) + " cells at bound " +
                     std::to_string(path.bound) + " (explicit search, " +
                     std::to_string(search.lps) + " LPs)";
    result.path = std::move(path);
    result.statistics.bound = result.bound;
    result.statistics.explicit_seconds = SecondsSince(t0);
    return result;
  }

  Result Next() {
    const auto t0 = Clock::now();
    Result result;
    std::string explicit_note;
    if (!z3 && pending.empty() && options.explicit_first_path) {
      if (!explicit_tried) {
        explicit_tried = true;
        std::optional<Result> found = ExplicitFirst();
        if (found) {
          explicit_bound = found->bound;
          explicit_answer = std::move(found);
          Statistics& st = explicit_answer->statistics;
          st.total_seconds = SecondsSince(t0);
          Add(st);
          return *explicit_answer;
        }
        result.statistics.explicit_seconds = SecondsSince(t0);
        explicit_note = " (explicit search: " + explicit_outcome + ")";
      }
      if (explicit_answer) {
        result = *explicit_answer;
        result.statistics = Statistics();
        result.statistics.bound = result.bound;
        result.statistics.total_seconds = SecondsSince(t0);
        Add(result.statistics);
        return result;
      }
    }
    const double explicit_seconds = result.statistics.explicit_seconds;
    try {
      // The budget counts from the start of this call, the explicit search included.
      Z3Planner& z3 = EnsureZ3();
      z3.options.time_budget_seconds = options.time_budget_seconds;
      result = z3.Next(t0);
    } catch (const std::runtime_error& e) {
      result = Result();
      result.status = Status::kUnknown;
      result.message = e.what();
    }
    result.message += explicit_note;
    result.statistics.explicit_seconds = explicit_seconds;
    result.statistics.total_seconds = SecondsSince(t0);
    Add(result.statistics);
    return result;
  }

  void Add(const Statistics& st) {
    cumulative.checks += st.checks;
    cumulative.z3_seconds += st.z3_seconds;
    cumulative.encoding_seconds += st.encoding_seconds;
    cumulative.explicit_seconds += st.explicit_seconds;
    cumulative.total_seconds += st.total_seconds;
    cumulative.bound = st.bound;
  }
};

DiscretePlanner::DiscretePlanner(const Problem& problem, const Options& options)
    : impl_((RequireUntimed(problem, "the BMC"), std::make_unique<Impl>(problem, options))) {}
DiscretePlanner::DiscretePlanner(const Problem& problem) : DiscretePlanner(problem, Options()) {}
DiscretePlanner::~DiscretePlanner() = default;

DiscretePlanner::Result DiscretePlanner::Next() { return impl_->Next(); }

void DiscretePlanner::Block(const Counterexample& counterexample) { impl_->Block(counterexample); }

int DiscretePlanner::BlockSoft(const Counterexample& counterexample) {
  const int handle = impl_->next_handle;
  impl_->Block(counterexample, handle);
  ++impl_->next_handle;
  return handle;
}

void DiscretePlanner::Release(int handle) { impl_->Release(handle); }

int DiscretePlanner::soft_blocks() const { return static_cast<int>(impl_->soft_in_force.size()); }

void DiscretePlanner::RaiseMaxBound(int bound) { impl_->RaiseMaxBound(bound); }

int DiscretePlanner::max_bound() const { return impl_->options.max_bound; }

void DiscretePlanner::set_time_budget(double seconds) {
  impl_->options.time_budget_seconds = std::isnan(seconds) ? 0.0 : seconds;
}

const std::vector<int>& DiscretePlanner::initial_label() const { return impl_->initial_label; }
const std::vector<int>& DiscretePlanner::state_subformulas() const { return impl_->subformulas; }
const DiscretePlanner::Statistics& DiscretePlanner::cumulative_statistics() const {
  return impl_->cumulative;
}

DiscretePlanner::Result ExplicitFirstPath(const Problem& problem, const DiscretePlanner::Options& options) {
  RequireUntimed(problem, "the explicit first-path search");
  DiscretePlanner::Impl impl(problem, options);
  const auto t0 = Clock::now();
  std::optional<DiscretePlanner::Result> found = impl.ExplicitFirst();
  if (found) {
    found->statistics.total_seconds = SecondsSince(t0);
    return *found;
  }
  DiscretePlanner::Result r;
  r.status = DiscretePlanner::Status::kUnknown;
  r.message = "explicit search: " + impl.explicit_outcome;
  r.statistics.explicit_seconds = SecondsSince(t0);
  r.statistics.total_seconds = r.statistics.explicit_seconds;
  return r;
}

}  // namespace idprtl
