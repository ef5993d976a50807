#include "cli/commands.h"

#include "cli/sigint.h"
#include "cli/simulate_command.h"

#include <cerrno>
#include <cmath>
#include <sstream>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "trajopt/timed_unrolling.h"
#include "idprtl/bmc.h"
#include "idprtl/certificate.h"
#include "idprtl/error.h"

#include "idprtl/plan.h"
#include "idprtl/plot.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"

namespace idprtl::cli {
namespace {

// A number check said in one line. (CLI11's PositiveNumber says "Value -1 not in range
// 0.000000 to 1797693...": the largest double written out in 300 digits, also for "abc".)
CLI::Validator NumberAtLeast(double lowest, bool strict) {
  const std::string want = strict ? "a positive number" : "a number >= 0";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool parsed = !text.empty() && end && *end == '\0' && std::isfinite(v);
        if (parsed && (strict ? v > lowest : v >= lowest)) return {};
        return "must be " + want + ", got '" + text + "'";
      },
      strict ? "POSITIVE" : "NONNEGATIVE");
}
const CLI::Validator kPositive = NumberAtLeast(0.0, true);
// An integer in [lo, hi], said in one line.
CLI::Validator IntegerIn(long lo, long hi) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long v = std::strtol(text.c_str(), &end, 10);
        if (!text.empty() && end && *end == '\0' && errno == 0 && v >= lo && v <= hi) return {};
        return "must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got '" + text + "'";
      },
      "INT in " + std::to_string(lo) + ".." + std::to_string(hi));
}
const CLI::Validator kNonNegative = NumberAtLeast(0.0, false);
// A number in [lo, hi], said in one line.
CLI::Validator NumberIn(double lo, double hi) {
  std::ostringstream range;
  range << lo << ".." << hi;
  const std::string want = range.str();
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool parsed = !text.empty() && end && *end == '\0' && std::isfinite(v);
        if (parsed && v >= lo && v <= hi) return {};
        return "must be a number in " + want + ", got '" + text + "'";
      },
      "NUMBER in " + want);
}
// A number in the open interval (lo, hi), said in one line.
CLI::Validator NumberOpenInterval(double lo, double hi) {
  auto text_of = [](double v) {
    std::string t = std::to_string(v);
    t.erase(t.find_last_not_of('0') + 1);
    if (!t.empty() && t.back() == '.') t.pop_back();
    return t;
  };
  const std::string want = "a number in (" + text_of(lo) + ", " + text_of(hi) + ")";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool parsed = !text.empty() && end && *end == '\0' && std::isfinite(v);
        if (parsed && v > lo && v < hi) return {};
        return "must be " + want + ", got '" + text + "'";
      },
      "NUMBER in (" + text_of(lo) + ", " + text_of(hi) + ")");
}

int Check(const std::string& spec_path, int paths) {
  Problem pb = LoadSpec(spec_path);
  std::ostream& o = std::cout;
  o << "spec " << spec_path << ": '" << pb.name << "' is valid\n";
  o << "  states  (n = " << pb.system.n() << "):";
  for (const auto& s : pb.system.state_names) o << " " << s;
  o << "\n  inputs  (m = " << pb.system.m() << "):";
  for (const auto& s : pb.system.input_names) o << " " << s;
  o << "\n  outputs (p = " << pb.system.p() << "), noise "
    << (pb.system.noise.state_dependent() ? "state-dependent" : "constant") << "\n";
  o << "  input bounds: " << (pb.input_bounds.is_box ? "box" : "polytope") << " ("
    << pb.input_bounds.H.rows() << " inequalities)\n";
  o << "  predicates (" << pb.predicates.size() << "), atoms (" << pb.atoms.size() << "):\n";
  for (const Predicate& p : pb.predicates) {
    o << "    " << p.name << " [" << (p.kind == Predicate::Kind::kBox ? "box" : "half-space")
      << ", eps " << p.eps << "]:";
    for (int a : p.atoms) o << " " << pb.atoms[a].name;
    o << "\n";
  }
  o << "  formula: " << pb.formula_text << "\n";
  o << "  NNF:     " << pb.ReadableFormula() << "\n";
  o << "  NNF over atoms: " << pb.FormulaString() << "\n";
  o << "  state subformulas (" << pb.formula.StateSubformulas().size() << "):";
  for (int s : pb.formula.StateSubformulas()) o << " [" << pb.NodeString(s) << "]";
  o << "\n";
  for (const auto& w : pb.warnings) o << "  warning: " << w << "\n";
  if (paths > 0) {
    DiscretePlanner::Options bmc;
    if (pb.solver.max_bound) bmc.max_bound = *pb.solver.max_bound;
    bmc.initial_bound = std::min(bmc.initial_bound, bmc.max_bound);
    if (pb.solver.time_limit) bmc.time_budget_seconds = *pb.solver.time_limit;
    if (pb.formula.IsTimed()) {
      // The discrete layer works on the untimed formula the timed one implies.
      const Problem untimed = UntimedProblem(pb);
      o << "  discrete paths of the untimed over-approximation: " << untimed.ReadableFormula() << "\n";
      o << FormatPaths(untimed, FirstPaths(untimed, paths, bmc));
    } else {
      o << FormatPaths(pb, FirstPaths(pb, paths, bmc));
    }
  }
  return 0;
}

int Verify(const std::string& spec_path, const std::string& plan_path) {
  Problem pb = LoadSpec(spec_path);
  PlanFile pf = ReadPlanFile(plan_path);
  if (!pf.plan) {
    std::cout << "invalid: " << plan_path << " has no plan (status '" << ToString(pf.status)
              << "'" << (pf.reason.empty() ? "" : ": " + pf.reason) << ")\n";
    return 1;
  }
  // A plan whose sizes do not fit the spec, or that lacks (or misstates) D under closed_loop,
  // is bad input (exit 2), not an invalid plan.
  CheckPlanFitsProblem(pb, *pf.plan, plan_path);
  CheckStatisticalCertificate(pb, pf, plan_path);
  if (!pf.spec.empty() && pf.spec != pb.name)
    std::cerr << "warning: plan was made for spec '" << pf.spec << "', checking against '"
              << pb.name << "'\n";
  VerifyResult r = VerifyPlan(pb, *pf.plan);
  std::cout << (r.valid ? "" : "invalid: ") << r.message << "\n";
  return r.valid ? 0 : 1;
}

int Plot(const std::string& spec_path, const std::string& plan_path, const std::string& out,
         const std::string& dims) {
  Problem pb = LoadSpec(spec_path);
  PlanFile pf = ReadPlanFile(plan_path);
  PlotOptions opt;
  if (!dims.empty()) opt.views.push_back(ParseDims(pb, dims));
  if (pf.plan) CheckPlanFitsProblem(pb, *pf.plan, plan_path);
  if (pf.plan) CheckStatisticalCertificate(pb, pf, plan_path);
  opt.title = pb.name + " (" + ToString(pf.status) + ")";
  for (const auto& cell : pf.discrete_cells) {
    std::string names;
    for (const auto& n : cell) names += (names.empty() ? "" : ", ") + n;
    opt.cell_names.push_back("{" + names + "}");
  }
  WriteFileAtomically(out, PlotSvg(pb, pf.plan ? &*pf.plan : nullptr, opt));
  std::cout << "wrote " << out << "\n";
  return 0;
}

int Solve(const SolveArgs& a) {
  // From the start: a Ctrl-C while the spec loads ends the solve at once, `unknown`; one while
  // the files are written (after the solve) changes nothing.
  const SigintFlag sigint;
  Problem pb = LoadSpec(a.spec);
  Synthesizer::Options opt = Synthesizer::Options::FromProblem(pb);
  if (a.seed) opt.seed = *a.seed;
  if (a.time_limit) opt.time_limit = *a.time_limit;
  if (a.max_bound) opt.max_bound = *a.max_bound;
  if (a.samples) opt.samples = *a.samples;
  if (!a.stage.empty()) opt.convex_stage = a.stage != "sparse_rrt";
  if (a.no_decompose) opt.decompose = false;
  if (a.no_noise_margin) opt.noise_margin = false;
  if (a.no_margin_fallback) opt.noise_margin_fallback = false;
  if (a.noise_margin_eps_factor) opt.noise_margin_eps_factor = *a.noise_margin_eps_factor;
  if (a.threads) opt.threads = *a.threads;
  if (a.restart_unit) opt.restart_unit = *a.restart_unit;
  if (a.information_share) opt.information_share = *a.information_share;
  if (a.search_attempts) opt.search_attempts = *a.search_attempts;
  if (a.stage == "convex_first") opt.rrt_first_samples = 0;
  if (a.stage == "horizon_milp") {
    opt.horizon_milp_only = true;
    // A bounded formula is solved over its whole horizon: one past the MILP's limit is a clear
    // error, not a silent cut (issue 27, bad input).
    const std::optional<long long> h = internal::FormulaHorizon(pb.formula);
    if (h && *h > kMaxHorizonMilpSteps)
      throw SpecError(a.spec, "formula",
                      "its time bounds need a plan of " + std::to_string(*h) + " steps, more than --stage horizon_milp "
                      "solves (" + std::to_string(kMaxHorizonMilpSteps) + "); use the default stages");
  }
  if (a.no_statistical_check) opt.statistical_check = false;
  if (a.no_deadline_pruning) opt.deadline_pruning = false;
  if (a.statistical_runs) opt.statistical_runs = *a.statistical_runs;
  if (a.statistical_beta) opt.statistical_beta = *a.statistical_beta;
  if (a.disjunctions == "dnf") opt.disjunctions = ConvexStage::Disjunctions::kDnf;
  if (a.disjunctions == "milp") opt.disjunctions = ConvexStage::Disjunctions::kMilp;
  if (a.milp_solver == "glpk") opt.milp_solver = ConvexStage::MilpSolver::kGlpk;
  std::string why;
  if (!opt.IsValid(&why)) throw SpecError("idprtl solve", "", why);
  opt.stop = sigint.flag();

  Synthesizer synth(pb, opt);
  if (!a.quiet)
    synth.set_progress([](const Synthesizer::Iteration& it) {
      std::fprintf(stderr, "[%7.2fs] iteration %d: bound %d, %d cells, deepest cell %d, %lld vertices: %s\n",
                   it.elapsed, it.index, it.bound, it.cells, it.deepest_cell, it.vertices,
                   it.outcome.c_str());
      if (!it.path.empty()) std::fprintf(stderr, "           path %s\n", it.path.c_str());
    });
  Synthesizer::Result r = synth.Solve();
  if (!a.out.empty()) WritePlanFile(r.ToPlanFile(pb), a.out);
  if (!a.plot.empty()) {
    PlotOptions po;
    po.title = pb.name + " (" + ToString(r.status) + ")";
    if (r.path)
      for (const auto& cell : r.path->required) {
        std::string names;
        for (const auto& n : CellNames(pb, cell)) names += (names.empty() ? "" : ", ") + n;
        po.cell_names.push_back("{" + names + "}");
      }
    WriteFileAtomically(a.plot, PlotSvg(pb, r.plan ? &*r.plan : nullptr, po));
  }
  std::cout << r.BriefReport() << "\n";
  if (!a.out.empty()) std::cout << "plan written to " << a.out << "\n";
  if (!a.plot.empty()) std::cout << "plot written to " << a.plot << "\n";
  switch (r.status) {
    case Synthesizer::Status::kFeasible: return 0;
    case Synthesizer::Status::kInfeasible: return 1;
    case Synthesizer::Status::kUnknown: return 3;
  }
  return 3;
}

}  // namespace

void Commands::Register(CLI::App& app) {
  CLI::App* check = app.add_subcommand("check", "Validate a spec; print sizes, atoms and the NNF formula");
  check->add_option("SPEC", spec_, "problem spec (YAML)")->required();
  check->add_option("--paths", paths_, "also print the first N minimized abstract paths of the discrete layer")
      ->check(kNonNegative);
  check->callback([this] { chosen_ = [this] { return Check(spec_, paths_); }; });

  CLI::App* verify = app.add_subcommand("verify", "Re-simulate a plan and check it against the spec");
  verify->add_option("SPEC", spec_, "problem spec (YAML)")->required();
  verify->add_option("PLAN", plan_, "plan file (JSON)")->required();
  verify->callback([this] { chosen_ = [this] { return Verify(spec_, plan_); }; });

  CLI::App* solve = app.add_subcommand("solve", "Synthesize a plan (progress on stderr, summary on stdout)");
  solve->add_option("SPEC", solve_.spec, "problem spec (YAML)")->required();
  solve->footer(
      "Exit status: 0 feasible, 1 infeasible (proved), 2 bad input, 3 unknown (also when interrupted by Ctrl-C: "
      "the reason \"interrupted\"; the plan file is written).");
  solve->add_option("-o,--output", solve_.out, "plan file to write (JSON, written atomically)");
  solve->add_option("--seed", solve_.seed, "random seed (default: the spec's solver.seed, else 0)");
  solve->add_option("--time-limit", solve_.time_limit, "seconds for the whole solve (default: solver.time_limit, else 60)")
      ->check(kPositive);
  solve->add_option("--max-bound", solve_.max_bound, "largest discrete path bound K (default: solver.max_bound, else automatic: 20, or deeper if the abstraction needs it)")
      ->check(kPositive);
  solve->add_option("--samples", solve_.samples, "feasibility-search samples per cell (default: solver.samples, else 2000)")
      ->check(kPositive);
  solve->add_option("--stage", solve_.stage,
                    "continuous stages: 'portfolio' (the default: Sparse-RRT first on problems of at most 6 states, else a short "
                    "Sparse-RRT slice; then the convex LP stage; then the Sparse-RRT), 'convex_first' (the convex stage, then "
                    "the Sparse-RRT), 'sparse_rrt' (Sparse-RRT only) or 'horizon_milp' (only the whole-horizon MILP of the exact, "
                    "timed formula, as stlpy's MICP: a bounded formula over its whole horizon; never infeasible; "
                    "docs/time_bounds.md)")
      ->check(CLI::IsMember({"portfolio", "convex_first", "sparse_rrt", "horizon_milp"}));
  solve->add_option("--disjunctions", solve_.disjunctions,
                    "the convex stage's disjunctive cells: 'auto' (the default: a MILP where a subformula's DNF has "
                    "more than 64 disjuncts, else LP probes over the DNF), 'dnf' (LP probes only; larger DNFs fail the "
                    "cell) or 'milp' (a MILP wherever a cell has a disjunction)")
      ->check(CLI::IsMember({"auto", "dnf", "milp"}));
  solve->add_option("--milp-solver", solve_.milp_solver, "MIP solver of the convex stage's MILP: 'cbc' (default) or 'glpk'")
      ->check(CLI::IsMember({"glpk", "cbc"}));
  solve->add_flag("--no-decompose", solve_.no_decompose,
                  "solve jointly even where the robots (groups of states) are independent (default: plan each "
                  "group alone, combine and verify; docs/feasibility_search.md, \"Decomposition\")");
  solve->add_flag("--no-noise-margin", solve_.no_noise_margin,
                  "closed_loop with state-dependent noise: search without the margin for the noise along the "
                  "true state (default: the search also requires the atoms with W's expectation over N(m, S + D); "
                  "docs/closed_loop.md). Under execution.noise: expected that margin is the spec's certificate "
                  "itself: this flag, --no-margin-fallback and --noise-margin-eps-factor do not apply");
  solve->add_flag("--no-margin-fallback", solve_.no_margin_fallback,
                  "with the noise margin: no fallback to the search without it (default: a search of an abstract "
                  "path may fall back once 10 searches of it with the margin failed or half the time limit is used)");
  solve->add_option("--noise-margin-eps-factor", solve_.noise_margin_eps_factor,
                    "the margin's atoms hold at chance 1 - FACTOR eps (default 2; 1: the spec's own level)")
      ->check(kPositive);
  solve->add_option("--threads", solve_.threads,
                    "threads of the solve: with 2 or more the proof (the unbounded emptiness check) runs beside "
                    "the search, and the first conclusive answer wins (default: the hardware's count, at most 4; "
                    "docs/anytime_search.md)")
      ->check(IntegerIn(1, 256));
  solve->add_option("--search-attempts", solve_.search_attempts,
                    "Sparse-RRT searches of an abstract path in its first round, before it goes back to the "
                    "discrete layer as a soft block; later rounds are twice as long (docs/anytime_search.md)")
      ->check(IntegerIn(1, 1000000));
  solve->add_option("--restart-unit", solve_.restart_unit,
                    "Sparse-RRT restarts: a path's searches form runs of Luby lengths times this many searches, "
                    "each run a fresh tree (default 4; 0: never restart; docs/anytime_search.md)")
      ->check(IntegerIn(0, 1000000));
  solve->add_option("--information-share", solve_.information_share,
                    "share of the Sparse-RRT's target means drawn towards informative states, where the "
                    "measurement noise depends on the state (docs/feasibility_search.md)")
      ->check(NumberIn(0.0, 1.0));
  solve->add_flag("--no-deadline-pruning", solve_.no_deadline_pruning,
                  "time bounds: the Sparse-RRT keeps vertices that can no longer meet a deadline (default: "
                  "they are pruned, docs/time_bounds.md); for measurements");
  solve->add_flag("--no-statistical-check", solve_.no_statistical_check,
                  "closed_loop with state-dependent noise: report the verified plan without flying it (default: "
                  "each verified plan is flown and every pair it relies on tested; a failing pair tightens its "
                  "atom and the search repeats; docs/closed_loop.md, \"Statistical certificate\")");
  solve->add_option("--statistical-runs", solve_.statistical_runs,
                    "runs of the statistical check (default 2000)")
      ->check(IntegerIn(100, 1000000));
  solve->add_option("--statistical-beta", solve_.statistical_beta,
                    "the check's one-sided Clopper-Pearson bounds at confidence 1 - BETA (default 0.001)")
      ->check(NumberOpenInterval(0.0, 0.5));
  solve->add_option("--plot", solve_.plot, "also write an SVG plot of the plan");
  solve->add_flag("--quiet,-q", solve_.quiet, "no progress lines on stderr");
  solve->callback([this] { chosen_ = [this] { return Solve(solve_); }; });

  CLI::App* plot = app.add_subcommand("plot", "Draw regions, mean path and covariance ellipses (SVG)");
  plot->add_option("SPEC", spec_, "problem spec (YAML)")->required();
  plot->add_option("PLAN", plan_, "plan file (JSON)")->required();
  plot->add_option("-o,--output", out_, "SVG file to write")->required();
  plot->add_option("--dims", dims_, "two state names, e.g. px,py (default: top and side views)");
  plot->callback([this] { chosen_ = [this] { return Plot(spec_, plan_, out_, dims_); }; });

  RegisterSimulate(app, &chosen_);
}

int Commands::Run() { return chosen_ ? chosen_() : 2; }

}  // namespace idprtl::cli
