#include "cli/simulate_command.h"

#include "cli/sigint.h"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "idprtl/certificate.h"
#include "idprtl/error.h"
#include "idprtl/plan.h"
#include "idprtl/plot.h"
#include "idprtl/simulate.h"
#include "idprtl/spec.h"

namespace idprtl::cli {
namespace {

struct SimulateArgs {
  std::string spec, plan, out, plot;
  int runs = 1000;
  std::optional<std::uint64_t> seed;
  std::optional<int> laps;
  int threads = 0;
  std::optional<double> state_weight, input_weight;
  bool no_feedback = false, quiet = false, no_saturation = false, noise_at_nominal = false;
};

int RunSimulate(const SimulateArgs& a) {
  const SigintFlag sigint;  // Ctrl-C: no run starts after it; exit 3 (see below)
  Problem pb = LoadSpec(a.spec);
  PlanFile pf = ReadPlanFile(a.plan);
  if (!pf.plan)
    throw SpecError(a.plan, "plan",
                    std::string("the file has no plan (status '") + ToString(pf.status) + "')");
  // A recorded statistical certificate must be what a re-run from its seed gives (bad input).
  CheckPlanFitsProblem(pb, *pf.plan, a.plan);
  CheckStatisticalCertificate(pb, pf, a.plan);
  SimulateOptions opt;
  opt.runs = a.runs;
  opt.seed = a.seed ? *a.seed : pb.solver.seed.value_or(0);
  opt.laps = a.laps;
  opt.threads = a.threads;
  opt.feedback = !a.no_feedback;
  opt.saturate = !a.no_saturation;
  opt.noise_at_nominal = a.noise_at_nominal;
  opt.state_weight = a.state_weight;
  opt.input_weight = a.input_weight;
  opt.plan_source = a.plan;
  opt.stop = sigint.flag();
  // Progress for long batches: a line at most every second, after the first second.
  const auto start = std::chrono::steady_clock::now();
  double last = 0.0;
  if (!a.quiet)
    opt.progress = [&](int done, int total) {
      const double t =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (t < 1.0 || t - last < 1.0) return;
      last = t;
      std::fprintf(stderr, "[%7.2fs] %d/%d runs\n", t, done, total);
    };
  SimulationResult r = Simulate(pb, *pf.plan, opt, pf.discrete_cells);
  if (r.interrupted && r.runs == 0) {  // nothing to report: no file is written
    std::cout << "interrupted before any run finished (of " << r.runs_requested << "); nothing written\n";
    return 3;
  }

  // Render everything first, then write: no partial output on failure.
  const std::string report = r.ToJson(pb);
  std::string svg;
  if (!a.plot.empty()) {
    PlotOptions po;
    po.title = pb.name + ": " + std::to_string(r.sample_paths.size()) + " of " +
               std::to_string(r.runs) + " simulated runs";
    po.extra_paths = r.sample_paths;
    svg = PlotSvg(pb, &*pf.plan, po);
  }
  bool wrote_report = false;
  const bool report_existed = !a.out.empty() && std::filesystem::exists(a.out);
  try {
    if (!a.out.empty()) {
      WriteFileAtomically(a.out, report);
      wrote_report = true;
    }
    if (!a.plot.empty()) WriteFileAtomically(a.plot, svg);
  } catch (const SpecError&) {
    if (wrote_report && !report_existed) std::remove(a.out.c_str());
    throw;
  }
  // After the run, so that bad input still gives exactly one stderr line.
  if (!pf.spec.empty() && pf.spec != pb.name)
    std::cerr << "warning: plan was made for spec '" << pf.spec << "', simulated against '"
              << pb.name << "'\n";
  std::cout << r.BriefReport();
  if (!a.out.empty()) std::cout << "report written to " << a.out << "\n";
  if (!a.plot.empty()) std::cout << "plot written to " << a.plot << "\n";
  return r.interrupted ? 3 : 0;
}

}  // namespace

void RegisterSimulate(CLI::App& app, std::function<int()>* chosen) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sim = app.add_subcommand(
      "simulate", "Execute a plan in closed loop under real noise; report how often it succeeds");
  sim->footer(
      "Exit status: 0 ran, 2 bad input, 3 interrupted by Ctrl-C (no run starts after it; the report, if any run "
      "finished, covers the runs that did and says \"interrupted\": true).");
  // Ranges are checked by SimulateOptions::IsValid: `simulate: --runs: must be at least 1, ...`.
  sim->add_option("SPEC", args->spec, "problem spec (YAML)")->required();
  sim->add_option("PLAN", args->plan, "plan file (JSON)")->required();
  sim->add_option("--runs", args->runs, "number of runs (default 1000)");
  sim->add_option("--seed", args->seed, "random seed (default: the spec's solver.seed, else 0)");
  sim->add_option("--laps", args->laps,
                  "laps of the loop after the prefix (default: until the covariance settles)");
  sim->add_option("--threads", args->threads, "worker threads (default 0: all cores)");
  sim->add_option("-o,--out", args->out, "JSON report to write (atomically)");
  sim->add_option("--plot", args->plot, "SVG of sampled true trajectories over the plan");
  sim->add_option("--state-weight", args->state_weight, "LQR state weight Q = w I (default: the spec's execution controller)");
  sim->add_option("--input-weight", args->input_weight, "LQR input weight R = w I (default: the spec's execution controller)");
  sim->add_flag("--no-feedback", args->no_feedback, "apply the nominal inputs open loop");
  sim->add_flag("--no-saturation", args->no_saturation,
                "diagnostic: do not project the executed inputs onto the input bounds");
  sim->add_flag("--noise-at-nominal", args->noise_at_nominal,
                "diagnostic: measurement noise and filter with W at the nominal mean (as certified)");
  sim->add_flag("--quiet,-q", args->quiet, "no progress lines on stderr");
  sim->callback([args, chosen] { *chosen = [args] { return RunSimulate(*args); }; });
}

}  // namespace idprtl::cli
