// Convex-stage benchmark: GLPK against CLP on the LPs of real abstract paths.
//
//   trajopt_benchmark [--runs N] [--only NAME]
//
// For each spec the discrete layer's first abstract path (the Synthesizer's, with the convex
// stage) is taken, the stage's durations for it computed once with CLP, and then, for each
// solver, N runs (median reported) of
//   - "fixed": SolveWithDurations(path, those durations): the LPs of one duration choice
//     (relaxation plus disjunct choice) and the verification;
//   - "search": Solve(path): the whole duration search.
// The table gives the LP size (columns x rows of the plan's LP), the LPs per call and the
// median seconds. Results: docs/feasibility_search.md.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/trajopt.h"

namespace {

using Clock = std::chrono::steady_clock;
using idprtl::ConvexStage;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--only") && i + 1 < argc) only = argv[++i];
    else {
      std::fprintf(stderr, "usage: trajopt_benchmark [--runs N] [--only NAME]\n");
      return 2;
    }
  }
  const std::vector<std::pair<const char*, const char*>> specs = {
      {"reach-avoid", "specs/examples/reach_avoid.yaml"},
      {"narrow-passage", "specs/examples/narrow_passage.yaml"},
      {"door-puzzle", "specs/examples/door_puzzle.yaml"},
      {"patrol-2", "benchmarks/specs/patrol/patrol_2_layout0.yaml"},
      {"patrol-5", "benchmarks/specs/patrol/patrol_5_layout0.yaml"},
      {"patrol-8", "benchmarks/specs/patrol/patrol_8_layout0.yaml"},
  };
  std::printf("| path | states | plan steps | LP columns x rows | solver | LPs fixed | median s fixed | LPs search | median s search |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (const auto& [name, file] : specs) {
    if (!only.empty() && only != name) continue;
    const idprtl::Problem pb = idprtl::LoadSpec(std::string(IDPRTL_SOURCE_DIR) + "/" + file);
    idprtl::Synthesizer::Options so = idprtl::Synthesizer::Options::FromProblem(pb);
    so.time_limit = 120;
    idprtl::Synthesizer synth(pb, so);
    const idprtl::Synthesizer::Result sr = synth.Solve();
    if (!sr.success() || sr.statistics.stage != "convex" || !sr.path) {
      std::fprintf(stderr, "%s: no convex plan (%s)\n", name, sr.message.c_str());
      continue;
    }
    ConvexStage stage(pb);
    ConvexStage::Options base;
    base.time_budget = 600;
    const ConvexStage::Result first = stage.Solve(*sr.path, base);
    if (!first.success()) {
      std::fprintf(stderr, "%s: convex stage failed on the path (%s)\n", name, first.message.c_str());
      continue;
    }
    const int H = first.plan->steps(), n = pb.system.n();
    for (ConvexStage::LpSolver solver : {ConvexStage::LpSolver::kClp, ConvexStage::LpSolver::kGlpk}) {
      ConvexStage::Options o = base;
      o.solver = solver;
      std::vector<double> fixed, search;
      int lps_fixed = 0, lps_search = 0, cols = 0, rows = 0;
      bool ok = true;
      for (int r = 0; r < runs; ++r) {
        Clock::time_point t = Clock::now();
        const ConvexStage::Result a = stage.SolveWithDurations(*sr.path, first.durations, o);
        fixed.push_back(std::chrono::duration<double>(Clock::now() - t).count());
        lps_fixed = a.lp_solves;
        cols = a.lp_columns;
        rows = a.lp_rows;
        ok = ok && a.success();
        t = Clock::now();
        const ConvexStage::Result b = stage.Solve(*sr.path, o);
        search.push_back(std::chrono::duration<double>(Clock::now() - t).count());
        lps_search = b.lp_solves;
        ok = ok && b.success();
      }
      std::printf("| %s | %d | %d | %d x %d | %s | %d | %.4f | %d | %.4f |%s\n", name, n, H, cols, rows, solver == ConvexStage::LpSolver::kClp ? "CLP" : "GLPK",
                  lps_fixed, Median(fixed), lps_search, Median(search), ok ? "" : " (a run failed)");
      std::fflush(stdout);
    }
  }
  return 0;
}
