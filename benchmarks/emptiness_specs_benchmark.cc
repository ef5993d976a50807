// What the emptiness check (CheckEmptiness) and the shortest-run search (ShortestRunBound)
// cost on every spec of the repository, without a time budget: which proofs the synthesizer's
// budget (10 % of the time limit, at least 1 s) would cut, and what a bounded refutation costs.
//
//   build/bin/emptiness_specs_benchmark --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
//
// Counters: status (CheckEmptiness: 0 empty, 1 non-empty, 2 too large; ShortestRun: the bound,
// -1 too large, -2 no run), product nodes, cells.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

#include "idprtl/emptiness.h"
#include "idprtl/spec.h"

namespace {

using idprtl::Problem;

void Emptiness(benchmark::State& state, const Problem* pb) {
  idprtl::EmptinessResult r;
  for (auto _ : state) r = idprtl::CheckEmptiness(*pb);
  state.counters["status"] = static_cast<double>(r.status);
  state.counters["nodes"] = static_cast<double>(r.product_nodes);
  state.counters["cells"] = r.cells;
  state.SetLabel(r.proof);
}

void Shortest(benchmark::State& state, const Problem* pb) {
  idprtl::ShortestRunResult r;
  for (auto _ : state) r = idprtl::ShortestRunBound(*pb);
  state.counters["bound"] = r.status != idprtl::ShortestRunResult::Status::kDone ? -1
                            : r.at_least == idprtl::ShortestRunResult::kNoRun ? -2
                                                                               : r.at_least;
  state.counters["nodes"] = static_cast<double>(r.product_nodes);
  state.counters["cells"] = r.cells;
  if (r.status != idprtl::ShortestRunResult::Status::kDone) state.SetLabel(r.message);
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (const char* dir : {"specs", "specs/examples"})
    for (const auto& e : fs::directory_iterator(fs::path(IDPRTL_SOURCE_DIR) / dir))
      if (e.path().extension() == ".yaml") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  std::vector<std::unique_ptr<Problem>> problems;
  for (const std::string& f : files) {
    problems.push_back(std::make_unique<Problem>(idprtl::LoadSpec(f)));
    const std::string name = fs::path(f).parent_path().filename().string() + "/" + fs::path(f).stem().string();
    benchmark::RegisterBenchmark(("Emptiness/" + name).c_str(), Emptiness, problems.back().get())
        ->Unit(benchmark::kMillisecond)->Iterations(1);
    benchmark::RegisterBenchmark(("ShortestRun/" + name).c_str(), Shortest, problems.back().get())
        ->Unit(benchmark::kMillisecond)->Iterations(1);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
