// Decomposition of independent robots: the combination of group plans in time, and the solve
// by groups (synthesis/decomposition.h).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <numeric>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "idprtl/belief.h"
#include "idprtl/steering.h"
#include "idprtl/trajopt.h"
#include "idprtl/verify.h"
#include "synthesis/deadline_stop.h"
#include "synthesis/decomposition.h"

namespace idprtl::internal {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// A group plan as a lasso: inputs u[0..H-1], loop l..H-1.
struct Lasso {
  std::vector<Eigen::VectorXd> inputs;
  int loop = 0;
  int length() const { return static_cast<int>(inputs.size()) - loop; }
};

// The input that keeps mean m where it is (A m + B u = m) inside the input bounds, if any.
std::optional<Eigen::VectorXd> HoverInput(const Problem& pb, const Eigen::VectorXd& m) {
  const LinearSystem& s = pb.system;
  const Eigen::VectorXd rhs = m - s.A * m;
  const Eigen::VectorXd u = s.B.colPivHouseholderQr().solve(rhs);
  const double residual = (s.A * m + s.B * u - m).lpNorm<Eigen::Infinity>();
  const double scale = 1.0 + (pb.state_bounds.upper - pb.state_bounds.lower).lpNorm<Eigen::Infinity>();
  if (!(residual <= 1e-10 * scale) || !pb.input_bounds.Contains(u)) return std::nullopt;
  return u;
}

long long Lcm(long long a, long long b) { return a / std::gcd(a, b) * b; }

// The group plan with `count` hovering steps inserted before step k (its mean at rest there).
Lasso InsertHover(const Lasso& in, int k, const Eigen::VectorXd& hover, int count) {
  Lasso out;
  out.loop = in.loop;
  out.inputs.assign(in.inputs.begin(), in.inputs.begin() + k);
  out.inputs.insert(out.inputs.end(), count, hover);
  out.inputs.insert(out.inputs.end(), in.inputs.begin() + k, in.inputs.end());
  return out;
}

bool Verifies(const Problem& sub, const Lasso& lasso) {
  Plan plan;
  plan.inputs = lasso.inputs;
  plan.loop_start = lasso.loop;
  return VerifyPlan(sub, plan).valid;
}

// A loop of `len` steps brought to `target` > len steps by re-steering one stretch of it: the
// w steps from loop step s (the mean there) to the mean w steps on are replaced by w + d steps
// (d = target - len) that join the same two means exactly: a nominal (the stretch's own inputs
// resampled over w + d steps, or none) plus its minimum-norm correction (MinimumNormSteering,
// steering.h; the mean dynamics are linear). The rest of the plan is kept; each candidate is
// verified on the group's sub-problem, the first that verifies is taken. For loops without a
// step where the mean can stay (a robot that never stops: a beacon detour's loop from the
// Sparse-RRT), where hovering cannot pad them. Stretches: the whole loop, its halves and
// quarters, and 32, 16 and 8 steps, at the loop's end, start and middle.
std::optional<Lasso> ResteerLoop(const Problem& sub, const Lasso& in, int target) {
  const int len = in.length(), d = target - len, H = static_cast<int>(in.inputs.size()), l = in.loop;
  if (d <= 0 || len <= 0) return std::nullopt;
  const LinearSystem& sys = sub.system;
  std::vector<Eigen::VectorXd> mean{sub.initial.mean};
  for (int t = 0; t < H; ++t) mean.push_back(sys.A * mean.back() + sys.B * in.inputs[t]);
  std::vector<int> windows;
  for (int w : {len, (len + 1) / 2, (len + 3) / 4, 32, 16, 8})
    if (w >= 1 && w <= len && std::find(windows.begin(), windows.end(), w) == windows.end()) windows.push_back(w);
  for (int w : windows) {
    std::vector<int> starts;
    for (int s : {l + len - w, l, l + (len - w) / 2})
      if (std::find(starts.begin(), starts.end(), s) == starts.end()) starts.push_back(s);
    for (int s : starts) {
      const int T = w + d;
      for (bool resampled : {true, false}) {
        std::vector<Eigen::VectorXd> u(T, Eigen::VectorXd::Zero(sys.m()));
        if (resampled)
          for (int j = 0; j < T; ++j) u[j] = in.inputs[s + static_cast<int>(static_cast<long long>(j) * w / T)];
        Eigen::VectorXd x = mean[s];
        for (int j = 0; j < T; ++j) x = sys.A * x + sys.B * u[j];
        const std::optional<std::vector<Eigen::VectorXd>> fix =
            MinimumNormSteering(sys.A, sys.B, Eigen::VectorXd::Zero(sys.n()), mean[s + w] - x, T);
        if (!fix) continue;
        bool inside = true;
        for (int j = 0; j < T && inside; ++j) {
          u[j] += (*fix)[j];
          inside = sub.input_bounds.Contains(u[j]);
        }
        if (!inside) continue;
        Lasso out;
        out.loop = l;
        out.inputs.assign(in.inputs.begin(), in.inputs.begin() + s);
        out.inputs.insert(out.inputs.end(), u.begin(), u.end());
        out.inputs.insert(out.inputs.end(), in.inputs.begin() + s + w, in.inputs.end());
        if (Verifies(sub, out)) return out;
      }
    }
  }
  return std::nullopt;
}

}  // namespace

// Coupling repair (docs/decomposition.md): the combined plan's own timing and cells, with the
// coupling conjuncts under G required everywhere, handed to the convex stage of the whole
// problem (its disjunctions, the pairs of a separation, as its disjunct choice or MILP). The
// cells are the runs of the state subformulas that hold at the combined plan's beliefs, each
// required where it holds (in NNF a state subformula occurs only positively, so holding it
// more often keeps every conjunct of the groups satisfied), plus the coupling ones at every
// position; the durations are the runs' lengths. A verified plan, or nullopt with the reason.
std::optional<Plan> RepairCoupling(const Problem& pb, const Decomposition& d, const Plan& combined,
                                   const ConvexStage::Options& co, const std::atomic<bool>* stop, std::string* why) {
  const Formula& f = pb.formula;
  std::vector<int> coupling;
  for (const Conjunct& c : d.conjuncts)
    if (c.group < 0 && c.under_g && f.IsPropositional(c.node)) coupling.push_back(c.node);
  if (coupling.empty() || !combined.loop_start) {
    *why = "no coupling conjunct under G";
    return std::nullopt;
  }
  const std::vector<int> states = f.StateSubformulas();
  const int H = combined.steps(), l = *combined.loop_start;
  const std::vector<Belief> beliefs = combined.beliefs.size() == static_cast<size_t>(H) + 1
                                          ? combined.beliefs
                                          : SimulatePlan(pb, combined.inputs);
  // The term of a propositional node that the belief satisfies best: every child of an And,
  // the child of an Or with the larger robustness (RobustnessAtBelief).
  auto robustness = [&](int node, const Belief& b) { return RobustnessAtBelief(pb, node, b); };
  std::function<void(int, const Belief&, std::vector<int>*)> term = [&](int node, const Belief& b, std::vector<int>* out) {
    const FormulaNode& n = f.node(node);
    if (n.kind == NodeKind::kLiteral) out->push_back(node);
    if (n.kind == NodeKind::kAnd) {
      term(n.left, b, out);
      term(n.right, b, out);
    }
    if (n.kind == NodeKind::kOr) term(robustness(n.left, b) >= robustness(n.right, b) ? n.left : n.right, b, out);
  };
  // The coupling conjuncts split at their Ands (G (p & q) = G p & G q): one piece per pair.
  std::vector<int> pieces, stack = coupling;
  while (!stack.empty()) {
    const int node = stack.back();
    stack.pop_back();
    if (f.node(node).kind == NodeKind::kAnd) {
      stack.push_back(f.node(node).right);
      stack.push_back(f.node(node).left);
    } else {
      pieces.push_back(node);
    }
  }
  AbstractPath path;
  std::vector<int> durations;
  for (int t = 0; t < H; ++t) {
    std::vector<int> req;
    for (int node : pieces) {
      if (robustness(node, beliefs[t]) > 0) term(node, beliefs[t], &req);
      else req.push_back(node);  // violated here: its disjunction stays for the convex stage
    }
    for (int node : states)
      if (HoldsAtBelief(pb, node, beliefs[t])) term(node, beliefs[t], &req);
    std::sort(req.begin(), req.end());
    req.erase(std::unique(req.begin(), req.end()), req.end());
    if (t == l) path.loop = path.size();
    if (t == 0 || t == l || req != path.required.back()) {
      path.labels.push_back(req);
      path.required.push_back(std::move(req));
      durations.push_back(0);
    }
    ++durations.back();
  }
  path.bound = path.size();
  ConvexStage stage(pb);
  const ConvexStage::Result r = stage.SolveWithDurations(path, durations, co, stop);
  if (r.success() && r.plan && r.verification && r.verification->valid) return r.plan;
  *why = std::to_string(path.size()) + " cells over " + std::to_string(H) + " steps: " + ToString(r.status) + ": " + r.message;
  return std::nullopt;
}

std::optional<Plan> CombinePlans(const Problem& pb, const Decomposition& d, const std::vector<Problem>& subs,
                                 const std::vector<Plan>& plans, int max_loop, const Retimer& retime,
                                 std::string* why) {
  const int k = d.groups();
  std::vector<Lasso> lassos(k);
  // The steps of each group's loop where its mean can stay, by the trace of the covariance there
  // (smallest first: hovering where the belief is sharpest).
  std::vector<std::vector<std::pair<int, Eigen::VectorXd>>> rests(k);
  for (int g = 0; g < k; ++g) {
    const Problem& sub = subs[g];
    Lasso& lasso = lassos[g];
    lasso.inputs = plans[g].inputs;
    const std::vector<Belief> beliefs = SimulatePlan(sub, lasso.inputs);
    if (plans[g].loop_start) {
      lasso.loop = *plans[g].loop_start;
    } else {
      // No loop: the formula holds for every continuation; the group hovers where it ends.
      std::optional<Eigen::VectorXd> hover = HoverInput(sub, beliefs.back().mean);
      if (!hover) {
        *why = "group " + std::to_string(g + 1) + "'s plan has no loop and does not end at rest";
        return std::nullopt;
      }
      lasso.loop = static_cast<int>(lasso.inputs.size());
      lasso.inputs.push_back(*hover);
      if (!Verifies(sub, lasso)) {
        *why = "group " + std::to_string(g + 1) + "'s plan, ended by hovering, does not verify";
        return std::nullopt;
      }
    }
    std::vector<std::pair<double, int>> order;
    const int H = static_cast<int>(lasso.inputs.size());
    for (int t = lasso.loop; t < H; ++t) {
      const Eigen::VectorXd& m = t < static_cast<int>(beliefs.size()) ? beliefs[t].mean : beliefs.back().mean;
      if (HoverInput(sub, m)) order.emplace_back(t < static_cast<int>(beliefs.size()) ? beliefs[t].covariance.trace() : 0.0, t);
    }
    std::sort(order.begin(), order.end());
    for (const auto& [trace, t] : order)
      rests[g].emplace_back(t, *HoverInput(sub, t < static_cast<int>(beliefs.size()) ? beliefs[t].mean : beliefs.back().mean));
  }

  // The common loop length: the lcm of the loop lengths if it is small (at most 4 times the
  // longest loop: every step of the combined loop costs the verifier a joint covariance step per
  // lap); else the longest loop, the others brought to a divisor of it by hovering (where the
  // mean can stay) or retimed by the convex stage over their abstract path; the lcm (if at most
  // max_loop) where that fails.
  long long all = 1;
  int longest = 1;
  for (int g = 0; g < k; ++g) {
    all = std::min<long long>(Lcm(all, lassos[g].length()), 1LL << 40);
    longest = std::max(longest, lassos[g].length());
  }
  long long L = all;
  if (all > max_loop || all > 4LL * longest) {
    const std::vector<Lasso> unaligned = lassos;
    // The common length: the longest loop, or a 5-smooth number (many divisors) up to 4 times
    // it; tried in order of the fewest steps added to bring every loop to a divisor of it (ties:
    // the shorter), at most kLengthsTried of them.
    auto target_of = [](long long length, int len) {
      for (long long dv = len; dv <= length; ++dv)
        if (length % dv == 0) return static_cast<int>(dv);
      return static_cast<int>(length);
    };
    std::vector<std::pair<long long, long long>> candidates;  // (steps added, length)
    for (long long c = longest; c <= 4LL * longest && c <= max_loop; ++c) {
      long long r = c;
      for (int f : {2, 3, 5})
        while (r % f == 0) r /= f;
      if (r != 1 && c != longest) continue;
      long long added = 0;
      for (const Lasso& lasso : lassos) added += target_of(c, lasso.length()) - lasso.length();
      candidates.emplace_back(added, c);
    }
    std::sort(candidates.begin(), candidates.end());
    constexpr size_t kLengthsTried = 4;
    std::string fail = "no common loop length up to " + std::to_string(max_loop);
    for (size_t ci = 0; ci < candidates.size() && ci < kLengthsTried && !fail.empty(); ++ci) {
      L = candidates[ci].second;
      lassos = unaligned;
      fail.clear();
      for (int g = 0; g < k && fail.empty(); ++g) {
        const int len = lassos[g].length();
        if (L % len == 0) continue;
        const int target = target_of(L, len);
        bool aligned = false;
        constexpr size_t kHoverCandidates = 6;
        for (size_t c = 0; c < rests[g].size() && c < kHoverCandidates && !aligned; ++c) {
          Lasso candidate = InsertHover(lassos[g], rests[g][c].first, rests[g][c].second, target - len);
          if (Verifies(subs[g], candidate)) {
            lassos[g] = std::move(candidate);
            aligned = true;
          }
        }
        if (!aligned) {
          if (std::optional<Lasso> resteered = ResteerLoop(subs[g], lassos[g], target)) {
            lassos[g] = std::move(*resteered);
            aligned = true;
          }
        }
        if (!aligned && retime) {
          std::optional<Plan> retimed = retime(g, target);
          if (retimed && retimed->loop_start) {
            Lasso candidate{retimed->inputs, *retimed->loop_start};
            if (candidate.length() == target) {
              lassos[g] = std::move(candidate);
              aligned = true;
            }
          }
        }
        if (!aligned)
          fail = "group " + std::to_string(g + 1) + "'s loop of " + std::to_string(len) + " steps could not be brought to " +
                 std::to_string(target) + " (" + std::to_string(rests[g].size()) + " places to hover; re-steered and retimed: no plan)";
      }
    }
    if (!fail.empty()) {
      if (all > max_loop) {
        *why = fail + "; the least common multiple of the loops is " + std::to_string(all) + " steps";
        return std::nullopt;
      }
      lassos = unaligned;
      L = all;
    }
  }

  // The combined lasso: prefix P (the longest), loop L; a group with a shorter prefix goes on
  // into its loop, which repeats L / length times.
  int P = 0;
  for (const Lasso& lasso : lassos) P = std::max(P, lasso.loop);
  const int H = P + static_cast<int>(L);
  Plan plan;
  plan.inputs.assign(H, Eigen::VectorXd::Zero(pb.system.m()));
  for (int g = 0; g < k; ++g) {
    const Lasso& lasso = lassos[g];
    for (int t = 0; t < H; ++t) {
      const int index = t < lasso.loop ? t : lasso.loop + (t - lasso.loop) % lasso.length();
      for (size_t j = 0; j < d.inputs[g].size(); ++j) plan.inputs[t](d.inputs[g][j]) = lasso.inputs[index](j);
    }
  }
  plan.loop_start = P;
  plan.beliefs = SimulatePlan(pb, plan.inputs);
  return plan;
}

std::optional<Plan> RetimeLoop(const Problem& sub, const AbstractPath& path, const Plan& plan, int loop_length,
                               double time_budget) {
  if (!path.loop || !plan.loop_start || plan.cells.size() != plan.inputs.size() + 1) return std::nullopt;
  const int H = plan.steps(), l = *plan.loop_start;
  // The plan's runs of cells, prefix and loop apart (a search's loop may close inside a cell, so
  // the runs, not the path's cells, are the LP's cells), and their durations.
  AbstractPath runs;
  runs.bound = path.bound;
  std::vector<int> durations;
  for (int t = 0; t < H; ++t) {
    const int c = plan.cells[t];
    if (c < 0 || c >= path.size()) return std::nullopt;
    if (t == l) runs.loop = runs.size();
    if (t == l || t == 0 || c != plan.cells[t - 1]) {
      runs.required.push_back(path.required[c]);
      runs.labels.push_back(path.labels[c]);
      durations.push_back(0);
    }
    ++durations.back();
  }
  if (!runs.loop) return std::nullopt;
  int loop = 0, longest = *runs.loop;
  for (int j = *runs.loop; j < runs.size(); ++j) {
    loop += durations[j];
    if (durations[j] > durations[longest]) longest = j;
  }
  const int extra = loop_length - loop;
  if (extra < 0) return std::nullopt;
  if (extra == 0) return plan;
  std::vector<std::vector<int>> variants;
  {
    // Spread in proportion to the runs' durations (the remainder to the longest run).
    std::vector<int> d = durations;
    int given = 0;
    for (int j = *runs.loop; j < runs.size(); ++j) {
      const int add = static_cast<int>(static_cast<long long>(extra) * durations[j] / loop);
      d[j] += add;
      given += add;
    }
    d[longest] += extra - given;
    variants.push_back(d);
  }
  {
    std::vector<int> d = durations;
    d[longest] += extra;
    variants.push_back(d);
  }
  ConvexStage stage(sub);
  ConvexStage::Options o;
  o.time_budget = time_budget;
  for (const std::vector<int>& d : variants) {
    ConvexStage::Result r = stage.SolveWithDurations(runs, d, o);
    if (r.success() && r.plan && r.verification && r.verification->valid) return r.plan;
  }
  return std::nullopt;
}

DecompositionOutcome SolveByDecomposition(const Problem& pb, const Decomposition& d,
                                          const Synthesizer::Options& options, double time_limit, int threads,
                                          const std::function<void(const Synthesizer::Iteration&)>& progress,
                                          bool joint_beside) {
  const Clock::time_point start = Clock::now();
  DecompositionOutcome out;
  out.groups = d.groups();
  const int k = d.groups();
  std::vector<Problem> subs;
  for (int g = 0; g < k; ++g) subs.push_back(GroupProblem(pb, d, g));
  Synthesizer::Statistics total;
  std::set<std::string> stages;
  auto add = [&](const Synthesizer::Statistics& s) {
    total.bound = std::max(total.bound, s.bound);
    total.iterations += s.iterations;
    total.blocked += s.blocked;
    total.tree_nodes += s.tree_nodes;
    total.bmc_seconds += s.bmc_seconds;
    total.emptiness_seconds += s.emptiness_seconds;
    total.proof_thread_seconds += s.proof_thread_seconds;
    total.search_seconds += s.search_seconds;
    total.convex_seconds += s.convex_seconds;
    total.convex_plans += s.convex_plans;
    total.convex_lp_solves += s.convex_lp_solves;
    total.convex_blocked += s.convex_blocked;
    total.refinements += s.refinements;
    total.restarts += s.restarts;
    total.retried_paths += s.retried_paths;
    total.certificate_seconds += s.certificate_seconds;  // a group's own check (closed loop)
    if (!s.stage.empty()) stages.insert(s.stage);
  };
  auto group_name = [&](int g) {
    const std::vector<std::string>& names = subs[g].system.state_names;
    return "group " + std::to_string(g + 1) + " (" + names.front() + ".." + names.back() + ")";
  };
  // The groups are solved by `workers` threads at once (each taking the next group in order),
  // each group's solve with threads / workers threads of its own. A group's plan depends on its
  // seed (and on where a round ends on the clock), not on which worker solved it or when. The
  // first group that proves infeasible or ends without a plan stops the others; among several,
  // the lowest group is reported (a proof before a failure).
  const int workers = std::clamp(std::min(threads, k), 1, k);
  const int group_threads = std::max(1, threads / workers);
  std::atomic<bool> abort{false};
  DeadlineStop group_stop(options.stop, start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(time_limit)), &abort);
  std::vector<std::optional<Synthesizer::Result>> results(k);
  std::vector<char> aborted(k, 0);  // stopped because another group ended the decomposition
  std::atomic<int> next{0};
  std::mutex mutex;  // the statistics, the progress callback and `results`
  const std::function<void(const Synthesizer::Iteration&)> report = [&](const Synthesizer::Iteration& it) {
    std::lock_guard<std::mutex> lock(mutex);
    progress(it);
  };
  auto loop = [&] {
    for (;;) {
      const int g = next.fetch_add(1);
      if (g >= k || abort.load()) return;
      const double remaining = time_limit - Since(start);
      if (remaining < 0.05 || group_stop.flag()->load()) {
        std::lock_guard<std::mutex> lock(mutex);
        aborted[g] = abort.load();
        abort = true;
        return;
      }
      // Each group may take twice its fair share of what is left (a later group gets what an
      // earlier one did not use): the groups not started yet share the workers. Within it,
      // attempts with other seeds in rounds of 8, 16, ... seconds: a group's search time is
      // heavy-tailed in the seed (a robot alone: 1-4 s on most seeds, a minute on some), so a
      // fresh seed soon beats a long wait on one.
      const int unstarted = k - g;
      const double share = remaining * std::min(1.0, static_cast<double>(workers) / unstarted);
      const double group_budget = std::min(remaining, 2.0 * share);
      const Clock::time_point group_start = Clock::now();
      Synthesizer::Result r;
      for (int attempt = 0;; ++attempt) {
        const double left = group_budget - Since(group_start);
        if (attempt > 0 && (left < 0.5 || group_stop.flag()->load())) break;
        Synthesizer::Options o = options;
        o.decompose = false;
        o.threads = group_threads;
        o.stop = group_stop.flag();
        o.seed = options.seed + 1000003ULL * static_cast<std::uint64_t>(attempt);
        // Rounds of 8, 16, 32, ... s (at least 4 s, at most the fair share, for the first): a robot
        // alone takes 1-4 s on most seeds, so the first round ends on the clock only for a slow
        // seed, not for a loaded machine (with 4 s rounds the same seed gave another plan under
        // load about once in five runs).
        const double round = attempt == 0 ? std::max(4.0, std::min(8.0, share))
                                          : 8.0 * static_cast<double>(1LL << std::min(attempt, 20));
        o.time_limit = std::max(0.05, std::min(left, round));
        Synthesizer sy(subs[g], o);
        if (progress)
          sy.set_progress([&, g, attempt, seed = o.seed](const Synthesizer::Iteration& it) {
            Synthesizer::Iteration copy = it;
            copy.path = group_name(g) + (attempt ? " (seed " + std::to_string(seed) + ")" : "") + ": " + it.path;
            report(copy);
          });
        r = sy.Solve();
        {
          std::lock_guard<std::mutex> lock(mutex);
          add(r.statistics);
        }
        if (r.status != Synthesizer::Status::kUnknown) break;
      }
      std::lock_guard<std::mutex> lock(mutex);
      if (!r.success()) {
        aborted[g] = abort.load() && r.status == Synthesizer::Status::kUnknown;
        abort = true;
      }
      results[g] = std::move(r);
    }
  };
  std::exception_ptr failure;  // a worker's exception (an internal error), rethrown after the join
  auto work = [&] {
    try {
      loop();
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
      abort = true;
    }
  };
  {
    std::vector<std::thread> pool;
    for (int w = 1; w < workers; ++w) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
  }
  if (failure) std::rethrow_exception(failure);
  std::vector<Plan> plans;
  std::vector<std::optional<AbstractPath>> paths;
  // A proof first (the lowest group), then the first failure that was not stopped by another's.
  for (int g = 0; g < k; ++g) {
    if (!results[g] || results[g]->status != Synthesizer::Status::kInfeasible) continue;
    const Synthesizer::Result& r = *results[g];
    // A proof for the whole (decomposition.h): the group's part is a conjunct.
    Synthesizer::Result res;
    res.status = Synthesizer::Status::kInfeasible;
    res.message = group_name(g) + ": " + r.message;
    res.proof = r.proof;
    res.proof_detail = group_name(g) + ": " + r.proof_detail;
    res.statistics = total;
    res.statistics.decomposition_groups = k;
    res.statistics.decomposed = true;
    out.result = std::move(res);
    return out;
  }
  auto failed = [&](int g) { return !results[g] || !results[g]->success(); };
  int culprit = -1;
  for (int g = 0; g < k && culprit < 0; ++g)
    if (failed(g) && !aborted[g]) culprit = g;
  for (int g = 0; g < k && culprit < 0; ++g)
    if (failed(g)) culprit = g;
  if (culprit >= 0) {
    out.note = results[culprit] ? "decomposition: " + group_name(culprit) + ": " + results[culprit]->message
                                : "decomposition: out of time before " + group_name(culprit);
    return out;
  }
  for (int g = 0; g < k; ++g) {
    plans.push_back(*results[g]->plan);
    paths.push_back(results[g]->path);
  }
  std::string why;
  // The longest common loop: every step of it costs the verifier (and the plan file) a joint
  // n x n covariance per lap, so the limit falls with n^3 (2000 steps at 128 states, 50000 at 20).
  const double n = pb.system.n();
  const int kMaxLoop = static_cast<int>(std::clamp(4e8 / (n * n * n), 2000.0, 50000.0));
  const Retimer retime = [&](int g, int loop_length) -> std::optional<Plan> {
    if (!paths[g]) return std::nullopt;
    const double budget = std::max(0.05, time_limit - Since(start));
    return RetimeLoop(subs[g], *paths[g], plans[g], loop_length, std::min(budget, 5.0));
  };
  std::optional<Plan> plan = CombinePlans(pb, d, subs, plans, kMaxLoop, retime, &why);
  if (!plan) {
    out.note = "decomposition: " + why;
    return out;
  }
  VerifyResult v = VerifyPlan(pb, *plan);
  std::string repair;
  if (!v.valid && d.coupling() > 0 && !group_stop.flag()->load()) {
    const Clock::time_point t0 = Clock::now();
    ConvexStage::Options co;
    co.disjunctions = options.disjunctions;
    co.milp_solver = options.milp_solver;
    // Alone, at most 30 % of the solve's limit (`time_limit` is 80 % of it): where the repair
    // does not succeed the joint solve needs the rest (12 robots: the repair of 724 cells over
    // 755 steps took the whole share, and the joint solve, 12.5 s alone, then ended at 53 s).
    // With the joint solve beside it, all the time left.
    const double left = time_limit - Since(start);
    co.time_budget = std::max(0.05, joint_beside ? left : std::min(left, 0.375 * time_limit));
    co.milp_time_limit = std::max(1.0, 0.25 * co.time_budget);
    std::string why_not;
    std::optional<Plan> repaired = RepairCoupling(pb, d, *plan, co, group_stop.flag(), &why_not);
    total.convex_seconds += Since(t0);
    if (repaired) {
      plan = std::move(repaired);
      v = VerifyPlan(pb, *plan);
    } else {
      repair = "; coupling repair: " + why_not;
    }
  }
  if (!v.valid) {
    out.note = "decomposition: the combined plan does not verify (" + v.message + ")" + repair;
    return out;
  }
  Synthesizer::Result res;
  res.status = Synthesizer::Status::kFeasible;
  res.message = "plan combined from " + std::to_string(k) + " groups and verified: " + v.message;
  res.plan = std::move(plan);
  res.statistics = total;
  for (const std::string& s : stages) res.statistics.stage += (res.statistics.stage.empty() ? "" : "+") + s;
  res.statistics.decomposition_groups = k;
  res.statistics.decomposed = true;
  out.result = std::move(res);
  return out;
}

}  // namespace idprtl::internal
