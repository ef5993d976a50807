// Feasibility-search benchmark: success rate, median time, median plan length and median final
// covariance trace over many seeds on three fixed abstract paths (the quadrotor hand-written
// path and two 2-D paths). (The belief-LQR rows are gone with the belief-LQR:
// docs/feasibility_search.md, "Belief-LQR: removed".)
//
//   search_benchmark [--seeds N] [--only NAME] [--budget SECONDS] [--verbose]
//                    [--drain R] [--near R] [--steps T] [--samples N]
//                    (option overrides; defaults are the library's)
//   --only index: the point index alone.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "idprtl/belief.h"
#include "idprtl/search.h"
#include "idprtl/spec.h"
#include "idprtl/steering.h"
#include "idprtl/verify.h"
#include "search/point_index.h"

namespace {

using idprtl::AbstractPath;
using idprtl::FeasibilitySearch;
using idprtl::Problem;

int Node(const Problem& pb, const char* name, bool negated = false) {
  const int i = pb.PredicateIndex(name);
  if (i < 0) {
    std::fprintf(stderr, "no predicate %s\n", name);
    std::exit(2);
  }
  return negated ? pb.predicates[i].negated_node : pb.predicates[i].node;
}

std::vector<int> Sorted(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return v;
}

// {} then {target}: reach a box with no other constraint.
AbstractPath Reach(const Problem& pb, const char* target) {
  AbstractPath p;
  p.required = {{}, {Node(pb, target)}};
  return p;
}

// {!wall}, {!wall, target}, then {!wall} forever: visit the target, never touch the wall (the
// loop is on {!wall}: hovering in the target box would need its steady-state covariance to fit).
AbstractPath VisitAvoiding(const Problem& pb, const char* wall, const char* target) {
  const int safe = Node(pb, wall, true);
  AbstractPath p;
  p.required = {{safe}, Sorted({safe, Node(pb, target)}), {safe}};
  p.loop = 2;
  return p;
}

struct Scenario {
  const char* name;
  const char* spec;  // relative to the source tree
  std::function<AbstractPath(const Problem&)> path;
};

std::vector<Scenario> Scenarios() {
  return {
      {"quadrotor", "specs/quadrotor_inspection_both.yaml",
       [](const Problem& pb) {
         // {!line}, {!line, pole1}, {!line}, {!line, pole2}, {!line}, {!line, home} loop.
         const int safe = Node(pb, "line", true);
         AbstractPath p;
         p.required = {{safe}, Sorted({safe, Node(pb, "pole1")}),
                       {safe}, Sorted({safe, Node(pb, "pole2")}),
                       {safe}, Sorted({safe, Node(pb, "home")})};
         p.loop = 5;
         return p;
       }},
      {"reach-avoid", "benchmarks/specs/search_reach_avoid.yaml",
       [](const Problem& pb) {
         const int safe = Node(pb, "obstacle", true);
         AbstractPath p;
         p.required = {{safe}, Sorted({safe, Node(pb, "goal")})};
         p.loop = 1;
         return p;
       }},
      {"strip-detour", "benchmarks/specs/search_strip.yaml",
       [](const Problem& pb) { return Reach(pb, "target"); }},
      // The beacon example: a beacon line at px = 7.5 (specs/examples/reach_avoid_active.yaml).
      {"beacon", "specs/examples/reach_avoid_active.yaml",
       [](const Problem& pb) {
         AbstractPath p;
         p.required = {{Node(pb, "obstacle", true)}, {Node(pb, "goal")}};
         return p;
       }},
      // A smooth (Gaussian-shaped) beacon field, tuned on.
      {"beacon-smooth", "benchmarks/specs/search_beacon_smooth.yaml",
       [](const Problem& pb) { return Reach(pb, "target"); }},
      // A smooth beacon field, held out: never tuned on.
      {"beacon-untuned", "benchmarks/specs/search_beacon_untuned.yaml",
       [](const Problem& pb) {
         const int safe = Node(pb, "wall", true);
         AbstractPath p;
         p.required = {
             {safe}, Sorted({safe, Node(pb, "a")}), {safe}, Sorted({safe, Node(pb, "b")}), {safe}};
         p.loop = 4;
         return p;
       }},
      // A second held-out smooth beacon field (the first turned out infeasible for both).
      {"beacon-heldout", "benchmarks/specs/search_beacon_heldout.yaml",
       [](const Problem& pb) { return VisitAvoiding(pb, "wall", "target"); }},
      // A third held-out smooth beacon field.
      {"beacon-heldout2", "benchmarks/specs/search_beacon_heldout2.yaml",
       [](const Problem& pb) { return VisitAvoiding(pb, "wall", "target"); }},
  };
}

// Nearest-neighbour queries of the belief index (12-D: a 6-state mean and its deviations) at
// 1e5 points, as the search makes them: one nearest and one radius query per iteration.
// `spread` is the extent of the 9 coordinates other than the 3 positions: beliefs of a tree lie
// near a low-dimensional set (spread 0.5), uniform points (spread 10) are the worst case.
void IndexBenchmark(double spread) {
  constexpr int kDim = 12, kPoints = 100000, kQueries = 5000;
  idprtl::internal::PointIndex index(kDim);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<double> p(kDim);
  auto draw = [&] {
    for (int d = 0; d < kDim; ++d) p[d] = (d < 3 ? 10.0 : spread) * uni(rng);
  };
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < kPoints; ++i) {
    draw();
    index.Add(p.data(), i);
    if (i % 10 == 9) index.Remove(static_cast<std::size_t>(i - 5));
  }
  const auto t1 = std::chrono::steady_clock::now();
  std::vector<std::pair<int, double>> near;
  long long found = 0;
  for (int q = 0; q < kQueries; ++q) {
    draw();
    double d = 0.0;
    found += index.Nearest(p.data(), &d) >= 0;
    index.Within(p.data(), 0.4, &near);
    found += static_cast<long long>(near.size());
  }
  const auto t2 = std::chrono::steady_clock::now();
  std::printf(
      "point index (spread %g): %d points (%d live) added in %.3f s; nearest + radius "
      "0.4 query %.1f us (%lld hits)\n",
      spread, kPoints, index.size(), std::chrono::duration<double>(t1 - t0).count(),
      1e6 * std::chrono::duration<double>(t2 - t1).count() / kQueries, found);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string Format(const char* format, double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, x);
  return buffer;
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 50;
  double budget = 5.0;
  std::string only;
  bool verbose = false;
  FeasibilitySearch::Options base;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc)
      seeds = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--only") && i + 1 < argc)
      only = argv[++i];
    else if (!std::strcmp(argv[i], "--verbose"))
      verbose = true;
    else if (!std::strcmp(argv[i], "--drain") && i + 1 < argc)
      base.drain_radius = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--near") && i + 1 < argc)
      base.near_radius = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--steps") && i + 1 < argc)
      base.max_propagation_steps = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--samples") && i + 1 < argc)
      base.samples_per_cell = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--budget") && i + 1 < argc)
      budget = std::atof(argv[++i]);
    else {
      std::fprintf(stderr,
                   "usage: %s [--seeds N] [--only NAME] [--budget SECONDS] [--verbose] [--drain R] "
                   "[--near R] [--steps T] [--samples N]\n",
                   argv[0]);
      return 2;
    }
  }
  if (only.empty() || only == "index") {
    IndexBenchmark(0.5);
    IndexBenchmark(10.0);
  }
  if (only == "index") return 0;
  std::printf(
      "| path | success | median s | median steps | median final tr S | median min "
      "tr S | median tr S entering the target cells |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- |\n");
  int invalid = 0;
  for (const Scenario& sc : Scenarios()) {
    if (!only.empty() && only != sc.name) continue;
    const Problem pb = idprtl::LoadSpec(std::string(IDPRTL_SOURCE_DIR) + "/" + sc.spec);
    const AbstractPath path = sc.path(pb);
    std::vector<int> targets;  // cells j >= 1 requiring a literal that cell 0 does not
    for (int j = 1; j < path.size(); ++j)
      for (int node : path.required[j])
        if (std::find(path.required[0].begin(), path.required[0].end(), node) ==
            path.required[0].end()) {
          targets.push_back(j);
          break;
        }
    {
      int ok = 0;
      std::vector<double> seconds, steps, traces, min_traces;
      std::vector<std::vector<double>> entry_traces(path.size());
      for (int seed = 0; seed < seeds; ++seed) {
        FeasibilitySearch search(pb);
        FeasibilitySearch::Options options = base;
        options.seed = static_cast<std::uint64_t>(seed);
        options.time_budget = budget;
        const FeasibilitySearch::Result r = search.Search(path, options);
        seconds.push_back(r.seconds);
        if (verbose)
          std::fprintf(stderr, "%s seed %d: %s\n", sc.name, seed, r.BriefReport().c_str());
        if (r.success()) {
          if (!idprtl::VerifyPlan(pb, *r.plan).valid) ++invalid;  // never expected
          ++ok;
          steps.push_back(r.plan->steps());
          traces.push_back(r.plan->beliefs.back().covariance.trace());
          double least = r.plan->beliefs.front().covariance.trace();
          for (const idprtl::Belief& b : r.plan->beliefs)
            least = std::min(least, b.covariance.trace());
          min_traces.push_back(least);
          // tr S where the plan first enters each cell j >= 1, scanning forward (cells in order).
          size_t k = 0;
          for (int j = 1; j < path.size(); ++j) {
            auto holds = [&](const idprtl::Belief& b) {
              for (int node : path.required[j])
                if (!idprtl::HoldsAtBelief(pb, node, b)) return false;
              return true;
            };
            while (k < r.plan->beliefs.size() && !holds(r.plan->beliefs[k])) ++k;
            if (k < r.plan->beliefs.size())
              entry_traces[j].push_back(r.plan->beliefs[k].covariance.trace());
          }
        }
      }
      std::string entries;
      for (int j : targets)
        entries += (entries.empty() ? "" : " / ") + Format("%.3g", Median(entry_traces[j]));
      std::printf("| %s | %d/%d | %.3f | %.0f | %.4g | %.4g | %s |\n", sc.name, ok, seeds, Median(seconds), Median(steps), Median(traces),
                  Median(min_traces), entries.c_str());
      std::fflush(stdout);
    }
  }
  if (invalid > 0) {
    std::printf("%d returned plans failed verification\n", invalid);
    return 1;
  }
  return 0;
}
