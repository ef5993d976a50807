// Refinement driven by search failures: see refinement.h and docs/discrete_layer.md.

#include "synthesis/refinement.h"

#include <algorithm>
#include <chrono>
#include <iterator>

#include "idprtl/bmc.h"
#include "idprtl/emptiness.h"
#include "idprtl/search.h"
#include "idprtl/trajopt.h"

namespace idprtl::internal {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

bool Contains(const std::vector<int>& sorted, int x) { return std::binary_search(sorted.begin(), sorted.end(), x); }

}  // namespace

std::vector<int> NonConvexRequired(const Formula& formula, const AbstractPath& path, int last) {
  std::vector<int> out;
  for (int k = 0; k <= std::min(last, path.size() - 1); ++k)
    for (int node : path.required[k])
      if (!RefinementPieces(formula, node).empty()) out.push_back(node);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

FailureRefinement::Outcome FailureRefinement::Try(const AbstractPath& path, int failed_cell, const Settings& s,
                                                  const std::atomic<bool>* stop) {
  using Kind = Outcome::Kind;
  Outcome out;
  const Clock::time_point start = Clock::now();
  auto remaining = [&] { return s.time_budget - Since(start); };

  const std::vector<int> now = NonConvexRequired(problem_.formula, path, failed_cell);
  std::vector<int> want;
  std::set_union(split_.begin(), split_.end(), now.begin(), now.end(), std::back_inserter(want));
  if (now.empty() || asked_.count(want)) {
    out.message = now.empty() ? "no non-convex subformula is required up to the failed cell"
                              : "this refinement was tried before";
    return out;
  }
  asked_.insert(want);
  split_ = want;
  out.split = want;

  // The refined product (pieces of the split subformulas as extra propositions).
  Problem refined = problem_;
  EmptinessOptions eo;
  eo.split_only = want;
  eo.cpu_budget_seconds = s.emptiness_cpu_seconds;
  eo.time_budget_seconds = std::max(0.05, remaining());
  eo.stop = stop;  // Interrupted, for the synthesizer
  Clock::time_point t = Clock::now();
  const RefinedWitness rw = FindRefinedWitness(problem_, &refined.formula, eo);
  out.emptiness_seconds = Since(t);
  if (rw.status == EmptinessResult::Status::kEmpty) {
    out.kind = Kind::kProof;
    out.proof = rw.proof;
    out.proof_detail = rw.proof_detail;
    out.message = rw.message;
    return out;
  }
  if (rw.status != EmptinessResult::Status::kNonEmpty) {
    out.kind = Kind::kFailed;
    out.message = "refined product: " + rw.message;
    return out;
  }

  // Required sets: the coarse run's, minimized, with each split subformula replaced by the
  // pieces of it that hold in the refined cell (an intersection of convex pieces is convex).
  // Position 0 carries no pieces (its label is the initial belief's); there, and wherever a
  // split subformula has no piece in the label, the subformula itself stays.
  const AbstractPath& rc = *rw.coarse;
  const AbstractPath& rr = *rw.refined;
  const std::vector<std::vector<int>> minimal = MinimizeRequired(problem_.formula, rc.required, rc.loop);
  AbstractPath fine, coarse;
  fine.bound = coarse.bound = rr.bound;
  for (int k = 0; k < rr.size(); ++k) {
    std::vector<int> req;
    for (int id : minimal[k]) {
      bool replaced = false;
      if (Contains(want, id))
        for (int piece : rr.labels[k]) {
          const auto owners = rw.piece_owners.find(piece);
          if (owners != rw.piece_owners.end() && Contains(owners->second, id)) {
            req.push_back(piece);
            replaced = true;
          }
        }
      if (!replaced) req.push_back(id);
    }
    std::sort(req.begin(), req.end());
    req.erase(std::unique(req.begin(), req.end()), req.end());
    // Merge repeated cells as the synthesizer does (the loop start keeps its own cell).
    const bool loop_here = rr.loop && *rr.loop == k;
    if (k > 0 && !loop_here && req == fine.required.back()) continue;
    if (loop_here) fine.loop = coarse.loop = fine.size();
    fine.required.push_back(req);
    fine.labels.push_back(rr.labels[k]);
    coarse.required.push_back(minimal[k]);
    coarse.labels.push_back(rc.labels[k]);
  }
  out.refined_cells = fine.size();
  out.refined = fine;
  out.message = rw.message;

  auto accept = [&](const std::optional<Plan>& plan, const char* stage) {
    // VerifyPlan stays the gate, on the original problem (the copy's root is the same node).
    VerifyResult v = VerifyPlan(problem_, *plan);
    if (!v.valid) return false;
    out.kind = Kind::kSolved;
    out.plan = plan;
    out.verification = std::move(v);
    out.coarse = coarse;
    out.stage = stage;
    return true;
  };
  std::string note;
  if (s.convex_stage) {
    ConvexStage convex(refined);
    ConvexStage::Options co;
    co.time_budget = std::max(1e-3, remaining());
    co.disjunctions = s.disjunctions;
    co.milp_solver = s.milp_solver;
    t = Clock::now();
    const ConvexStage::Result lp = convex.Solve(fine, co, stop);
    out.convex_seconds = Since(t);
    ++out.convex_plans;
    out.convex_lp_solves += lp.lp_solves;
    out.convex_milp_solves += lp.milp_solves;
    if (lp.success() && accept(lp.plan, "convex")) return out;
    if (lp.status == ConvexStage::Status::kTimeout || remaining() <= 0 || (stop && stop->load())) {
      out.kind = Kind::kTimeout;
      out.message = "refined path: convex stage: " + lp.message;
      return out;
    }
    note = std::string("convex stage ") + ToString(lp.status) + ": " + lp.message;
  }
  if (s.sparse_rrt) {
    FeasibilitySearch search(refined);
    FeasibilitySearch::Options so = s.search;
    so.convex_steering = true;  // the refined cells are convex: steer into them by LP
    so.seed = s.seed;
    so.time_budget = std::max(1e-3, remaining());
    t = Clock::now();
    const FeasibilitySearch::Result found = search.Search(fine, so, stop);
    out.search_seconds = Since(t);
    out.tree_nodes += found.vertices;
    if (found.success() && accept(found.plan, "sparse_rrt")) return out;
    if (found.status == FeasibilitySearch::Status::kTimeout || found.status == FeasibilitySearch::Status::kStopped) {
      out.kind = Kind::kTimeout;
      out.message = "refined path: Sparse-RRT: " + found.message;
      return out;
    }
    note += (note.empty() ? "" : "; ") + std::string("Sparse-RRT: deepest cell ") + std::to_string(found.deepest_cell) +
            " of " + std::to_string(fine.size());
  }
  out.kind = Kind::kFailed;
  out.message = "refined path of " + std::to_string(fine.size()) + " cells failed (" + note + ")";
  return out;
}

}  // namespace idprtl::internal
