// Peer comparison: idprtl against OMPL's SST and LTLPlanner on the same problems, side by
// side in one process (issue 7, docs/benchmarks.md).
//
//   peer_comparison [--seeds 50] [--first-seed 0] [--time-limit 10] [--problems a,b,c]
//                   [--no-belief] [--tune-allocator] [--csv FILE] [--markdown FILE]
//                   [--source-dir DIR]
//   peer_comparison --summarize FILE.csv [--markdown FILE]
//
// For every seed and problem it runs idprtl (Synthesizer on the vanishing-noise spec) and the
// OMPL planner on the same deterministic task, alternating which goes first, then idprtl on
// the belief-space spec. Every idprtl plan goes through VerifyPlan; every plan of either tool
// goes through the harness's own re-simulation check (deterministic_task.h). One CSV row per
// run is written (and flushed) as it finishes; the summary table is printed at the end.
// --tune-allocator calls idprtl::TuneProcessAllocator() (idprtl/allocator.h) first, as
// `idprtl solve` does; it is process-wide, so it applies to both tools alike.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "deterministic_task.h"
#include "idprtl/allocator.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"
#include "ompl_planners.h"

#ifndef IDPRTL_SOURCE_DIR
#define IDPRTL_SOURCE_DIR "."
#endif

namespace idprtl::peers {
namespace {

using Clock = std::chrono::steady_clock;

enum class OmplPlanner { kSst, kLtl };

struct ComparedProblem {
  std::string key;
  std::string deterministic_spec;  // relative to the source dir
  std::string belief_spec;
  std::vector<std::string> avoid, sequence;
  bool avoid_always;
  OmplPlanner planner;
};

const std::vector<ComparedProblem>& ComparedProblems() {
  static const std::vector<ComparedProblem> problems = {
      {"reach-avoid",
       "benchmarks/peers/ompl/specs/reach_avoid_deterministic.yaml",
       "specs/examples/reach_avoid.yaml",
       {"obstacle"},
       {"goal"},
       false,
       OmplPlanner::kSst},
      {"narrow-passage",
       "benchmarks/peers/ompl/specs/narrow_passage_deterministic.yaml",
       "benchmarks/peers/ompl/specs/narrow_passage_belief.yaml",
       {"wall1", "wall2"},
       {"goal"},
       false,
       OmplPlanner::kSst},
      // Held out (issue 14): two problems of the class "2-D double integrator, dt 0.2,
      // |a| <= 1, a wall or a narrow passage between start and goal", written once and never
      // tuned on (docs/benchmarks.md).
      {"heldout-gap",
       "benchmarks/peers/ompl/specs/heldout_gap_deterministic.yaml",
       "benchmarks/peers/ompl/specs/heldout_gap_belief.yaml",
       {"wall_low", "wall_high"},
       {"goal"},
       false,
       OmplPlanner::kSst},
      {"heldout-wall",
       "benchmarks/peers/ompl/specs/heldout_wall_deterministic.yaml",
       "benchmarks/peers/ompl/specs/heldout_wall_belief.yaml",
       {"wall"},
       {"goal"},
       false,
       OmplPlanner::kSst},
      // Two more held-out problems of that class, written before the fixed-cost work on the
      // solve path (docs/feasibility_search.md, peer section) and run only for its final
      // measurement: a horizontal wall with a slot near one end, and a thick wall pierced by a
      // narrow corridor.
      {"heldout-slot",
       "benchmarks/peers/ompl/specs/heldout_slot_deterministic.yaml",
       "benchmarks/peers/ompl/specs/heldout_slot_belief.yaml",
       {"wall_left", "wall_right"},
       {"goal"},
       false,
       OmplPlanner::kSst},
      {"heldout-corridor",
       "benchmarks/peers/ompl/specs/heldout_corridor_deterministic.yaml",
       "benchmarks/peers/ompl/specs/heldout_corridor_belief.yaml",
       {"block_west", "block_east"},
       {"goal"},
       false,
       OmplPlanner::kSst},
      // Two more held-out problems of that class (session h15c), written and registered before
      // any change to the search and never tuned on: two staggered walls (a zigzag), and an
      // L-shaped wall round the start with an off-centre door in one arm.
      {"heldout-zigzag",
       "benchmarks/peers/ompl/specs/heldout_zigzag_deterministic.yaml",
       "benchmarks/peers/ompl/specs/heldout_zigzag_belief.yaml",
       {"wall_a", "wall_b"},
       {"goal"},
       false,
       OmplPlanner::kSst},
      {"heldout-ell",
       "benchmarks/peers/ompl/specs/heldout_ell_deterministic.yaml",
       "benchmarks/peers/ompl/specs/heldout_ell_belief.yaml",
       {"arm_top", "arm_upper", "arm_lower"},
       {"goal"},
       false,
       OmplPlanner::kSst},
      // Two more held-out problems of that class (issue 22), written and registered before
      // they were first run and never tuned on: one wall with a gap near its lower end between
      // a high start and a high goal, and a comb of three staggered walls.
      {"heldout-offset-gap",
       "benchmarks/peers/ompl/specs/heldout_offset_gap_deterministic.yaml",
       "benchmarks/peers/ompl/specs/heldout_offset_gap_belief.yaml",
       {"wall_low", "wall_high"},
       {"goal"},
       false,
       OmplPlanner::kSst},
      {"heldout-comb",
       "benchmarks/peers/ompl/specs/heldout_comb_deterministic.yaml",
       "benchmarks/peers/ompl/specs/heldout_comb_belief.yaml",
       {"tooth_a", "tooth_b", "tooth_c"},
       {"goal"},
       false,
       OmplPlanner::kSst},
      // Two more held-out problems of that class (2026-12-25), written and registered before
      // any change to the search and never tuned on, whose workspace axes lie in different
      // decades (36 x 7 and 25 x 14): a hall with two walls from alternate sides, and a room
      // crossed by a wall with a door near its upper end.
      {"heldout-long-hall",
       "benchmarks/peers/ompl/specs/heldout_long_hall_deterministic.yaml",
       "benchmarks/peers/ompl/specs/heldout_long_hall_belief.yaml",
       {"wall_a", "wall_b"},
       {"goal"},
       false,
       OmplPlanner::kSst},
      {"heldout-wide-room",
       "benchmarks/peers/ompl/specs/heldout_wide_room_deterministic.yaml",
       "benchmarks/peers/ompl/specs/heldout_wide_room_belief.yaml",
       {"wall_low", "wall_high"},
       {"goal"},
       false,
       OmplPlanner::kSst},
      {"sequencing",
       "benchmarks/peers/ompl/specs/sequencing_deterministic.yaml",
       "benchmarks/peers/ompl/specs/sequencing_belief.yaml",
       {"obstacle"},
       {"a", "b", "c"},
       true,
       OmplPlanner::kLtl},
  };
  return problems;
}

/// One run of one tool: the CSV row.
struct Row {
  std::string problem;
  std::string variant;  // "deterministic" or "belief"
  std::string tool;     // "idprtl", "SST", "LTLPlanner"
  std::uint64_t seed = 0;
  int order = 0;              // 1: ran first for this seed and problem, 2: second, 3: belief run
  bool solved = false;        // the tool reported a solution within the budget
  std::string verified = "";  // idprtl: VerifyPlan's verdict ("yes"/"no"), OMPL: "n/a"
  bool checked = false;       // the harness's re-simulation check passed
  bool success = false;       // solved, verified (idprtl) and checked
  double seconds = 0.0;
  int steps = 0;
  std::string loop_start;  // idprtl: the loop start, if any
  // idprtl's statistics: abstract paths tried, seconds in the discrete layer and in the search.
  int iterations = 0;
  double bmc_seconds = 0.0;
  double search_seconds = 0.0;
  double verify_seconds = 0.0;  // the harness's own VerifyPlan call (outside `seconds`)
  std::string message;
};

std::string CsvField(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += (c == '\n' ? ' ' : c);
  }
  return out + "\"";
}

const char* kCsvHeader =
    "problem,variant,tool,seed,order,solved,verified,checked,success,seconds,steps,loop_start,"
    "iterations,bmc_seconds,search_seconds,verify_seconds,message";

std::string CsvLine(const Row& r) {
  std::ostringstream out;
  out << r.problem << ',' << r.variant << ',' << r.tool << ',' << r.seed << ',' << r.order << ','
      << (r.solved ? "yes" : "no") << ',' << r.verified << ',' << (r.checked ? "yes" : "no") << ','
      << (r.success ? "yes" : "no") << ',' << std::setprecision(6) << std::fixed << r.seconds << ','
      << r.steps << ',' << r.loop_start << ',' << r.iterations << ',' << r.bmc_seconds << ','
      << r.search_seconds << ',' << r.verify_seconds << ',' << CsvField(r.message);
  return out.str();
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
        field += '"', ++i;
      else if (c == '"')
        quoted = false;
      else
        field += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(field), field.clear();
    } else {
      field += c;
    }
  }
  fields.push_back(field);
  return fields;
}

std::vector<Row> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::vector<Row> rows;
  std::string line;
  std::getline(in, line);
  if (line != kCsvHeader) throw std::runtime_error(path + ": unexpected header");
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> f = SplitCsvLine(line);
    if (f.size() != 17) throw std::runtime_error(path + ": bad row: " + line);
    Row r;
    r.problem = f[0], r.variant = f[1], r.tool = f[2], r.seed = std::stoull(f[3]);
    r.order = std::stoi(f[4]), r.solved = f[5] == "yes", r.verified = f[6];
    r.checked = f[7] == "yes", r.success = f[8] == "yes", r.seconds = std::stod(f[9]);
    r.steps = std::stoi(f[10]), r.loop_start = f[11], r.iterations = std::stoi(f[12]);
    r.bmc_seconds = std::stod(f[13]), r.search_seconds = std::stod(f[14]),
    r.verify_seconds = std::stod(f[15]);
    r.message = f[16];
    rows.push_back(r);
  }
  return rows;
}

Row RunIdprtl(const Problem& problem, const DeterministicTask& task, std::uint64_t seed,
              double time_limit) {
  Row row;
  row.tool = "idprtl";
  row.seed = seed;
  row.verified = "no";
  try {
    Synthesizer::Options options = Synthesizer::Options::FromProblem(problem);
    options.seed = seed;
    options.time_limit = time_limit;
    const Clock::time_point start = Clock::now();
    Synthesizer synthesizer(problem, options);
    const Synthesizer::Result result = synthesizer.Solve();
    row.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    row.solved = result.success() && result.plan.has_value();
    row.message = std::string(ToString(result.status)) + ": " + result.message;
    row.iterations = result.statistics.iterations;
    row.bmc_seconds = result.statistics.bmc_seconds;
    row.search_seconds = result.statistics.search_seconds;
    if (!row.solved) return row;
    const Plan& plan = *result.plan;
    row.steps = plan.steps();
    if (plan.loop_start) row.loop_start = std::to_string(*plan.loop_start);
    const Clock::time_point verify_start = Clock::now();
    const VerifyResult verdict = VerifyPlan(problem, plan);
    row.verify_seconds = std::chrono::duration<double>(Clock::now() - verify_start).count();
    row.verified = verdict.valid ? "yes" : "no";
    std::vector<ReportedState> reported;
    for (std::size_t k = 0; k < plan.beliefs.size(); ++k)
      reported.push_back({static_cast<int>(k), plan.beliefs[k].mean});
    const CheckResult check = CheckRun(task, plan.inputs, reported, plan.loop_start);
    row.checked = check.ok;
    row.success = verdict.valid && check.ok;
    row.message =
        (verdict.valid ? "" : "VERIFIER: " + verdict.message + "; ") + "check " + check.message;
  } catch (const std::exception& e) {
    row.message = std::string("error: ") + e.what();
  }
  return row;
}

Row RunOmpl(const ComparedProblem& compared, const DeterministicTask& task, std::uint64_t seed,
            double time_limit) {
  Row row;
  row.seed = seed;
  row.verified = "n/a";
  row.tool = compared.planner == OmplPlanner::kSst ? "SST" : "LTLPlanner";
  try {
    // OMPL seeds must be positive.
    const auto ompl_seed = static_cast<std::uint32_t>(seed + 1);
    const OmplRun run = compared.planner == OmplPlanner::kSst ? RunSst(task, ompl_seed, time_limit)
                                                              : RunLtl(task, ompl_seed, time_limit);
    row.seconds = run.seconds;
    row.solved = run.solved;
    row.message = run.message;
    if (run.grid_cells > 0)
      row.message += " (grid " + std::to_string(run.grid_cells) + " cells per dimension)";
    if (!run.solved) return row;
    row.steps = static_cast<int>(run.inputs.size());
    const CheckResult check = CheckRun(task, run.inputs, run.reported);
    row.checked = check.ok;
    row.success = check.ok;
    row.message += "; check " + check.message;
  } catch (const std::exception& e) {
    row.message = std::string("error: ") + e.what();
  }
  return row;
}

double Median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::string Number(double value, int precision = 3) {
  if (std::isnan(value)) return "–";
  std::ostringstream out;
  out << std::setprecision(precision) << std::fixed << value;
  return out.str();
}

std::string Rate(int successes, int runs) {
  std::ostringstream out;
  out << successes << "/" << runs;
  return out.str();
}

/// The Markdown tables of docs/benchmarks.md from the rows.
std::string Summary(const std::vector<Row>& rows, double time_limit) {
  std::ostringstream out;
  out << "| problem | OMPL planner | OMPL success | idprtl success | OMPL median s | "
         "idprtl median s | median ratio idprtl/OMPL (seeds both solved) | OMPL median steps | "
         "idprtl median steps | idprtl belief success | idprtl belief median s | belief median "
         "steps |\n";
  out << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  int flagged = 0;
  std::ostringstream failures;
  for (const ComparedProblem& p : ComparedProblems()) {
    std::map<std::uint64_t, const Row*> ompl, idprtl, belief;
    std::string planner = p.planner == OmplPlanner::kSst ? "SST" : "LTLPlanner";
    for (const Row& r : rows) {
      if (r.problem != p.key) continue;
      if (r.variant == "belief")
        belief[r.seed] = &r;
      else if (r.tool == "idprtl")
        idprtl[r.seed] = &r;
      else
        ompl[r.seed] = &r;
      if (r.solved && !r.success) {
        ++flagged;
        failures << "- " << r.problem << " " << r.variant << " " << r.tool << " seed " << r.seed
                 << ": " << r.message << "\n";
      }
    }
    if (ompl.empty() && idprtl.empty() && belief.empty()) continue;
    auto stats = [](const std::map<std::uint64_t, const Row*>& runs, int* ok,
                    std::vector<double>* times, std::vector<double>* steps) {
      *ok = 0;
      for (const auto& [seed, r] : runs) {
        if (!r->success) continue;
        ++*ok;
        times->push_back(r->seconds);
        steps->push_back(r->steps);
      }
    };
    int ompl_ok, idprtl_ok, belief_ok;
    std::vector<double> ompl_t, ompl_s, idprtl_t, idprtl_s, belief_t, belief_s, ratios;
    stats(ompl, &ompl_ok, &ompl_t, &ompl_s);
    stats(idprtl, &idprtl_ok, &idprtl_t, &idprtl_s);
    stats(belief, &belief_ok, &belief_t, &belief_s);
    for (const auto& [seed, r] : idprtl) {
      auto o = ompl.find(seed);
      if (o != ompl.end() && r->success && o->second->success && o->second->seconds > 0)
        ratios.push_back(r->seconds / o->second->seconds);
    }
    out << "| " << p.key << " | " << planner << " | " << Rate(ompl_ok, ompl.size()) << " | "
        << Rate(idprtl_ok, idprtl.size()) << " | " << Number(Median(ompl_t), 4) << " | "
        << Number(Median(idprtl_t), 4) << " | " << Number(Median(ratios), 2)
        << " (n = " << ratios.size() << ") | " << Number(Median(ompl_s), 1) << " | "
        << Number(Median(idprtl_s), 1) << " | " << Rate(belief_ok, belief.size()) << " | "
        << Number(Median(belief_t), 4) << " | " << Number(Median(belief_s), 1) << " |\n";
  }
  out << "\nWhere idprtl's time goes (medians over its successful runs): iterations = abstract "
         "paths tried, discrete = the discrete layer's Next() calls (its explicit first path, "
         "or BMC with Z3), search = the feasibility search (which verifies the plan it returns), "
         "other = the rest of Solve() (building the discrete layer and the search, and "
         "destroying them); VerifyPlan = the harness's own call, for scale.\n\n"
      << "| problem | variant | idprtl median s | median iterations | median discrete s | "
         "median search s | median other s | median VerifyPlan s |\n"
         "|---|---|---|---|---|---|---|---|\n";
  for (const ComparedProblem& p : ComparedProblems()) {
    for (const std::string variant : {"deterministic", "belief"}) {
      std::vector<double> total, iterations, bmc, search, other, verify;
      for (const Row& r : rows) {
        if (r.problem != p.key || r.variant != variant || r.tool != "idprtl" || !r.success)
          continue;
        total.push_back(r.seconds);
        iterations.push_back(r.iterations);
        bmc.push_back(r.bmc_seconds);
        search.push_back(r.search_seconds);
        other.push_back(r.seconds - r.bmc_seconds - r.search_seconds);
        verify.push_back(r.verify_seconds);
      }
      if (total.empty()) continue;
      out << "| " << p.key << " | " << variant << " | " << Number(Median(total), 4) << " | "
          << Number(Median(iterations), 1) << " | " << Number(Median(bmc), 4) << " | "
          << Number(Median(search), 4) << " | " << Number(Median(other), 4) << " | "
          << Number(Median(verify), 4) << " |\n";
    }
  }
  out << "\nTimes and steps: medians over the successful runs only; budget " << time_limit
      << " s per run. Success = solved within the budget, and the plan passed the harness's "
         "re-simulation check (and, for idprtl, VerifyPlan).\n";
  out << "Plans reported as solutions but rejected by a check: " << flagged << "\n";
  if (flagged) out << failures.str();
  return out.str();
}

struct Arguments {
  int seeds = 50;
  std::uint64_t first_seed = 0;
  double time_limit = 10.0;
  std::vector<std::string> problems;
  bool belief = true;
  bool tune_allocator = false;
  std::string csv = "peer_comparison.csv";
  std::string markdown;
  std::string source_dir = IDPRTL_SOURCE_DIR;
  std::string summarize;
};

[[noreturn]] void Usage(const std::string& error) {
  std::cerr << "peer_comparison: " << error << "\n"
            << "usage: peer_comparison [--seeds N] [--first-seed S] [--time-limit T] "
               "[--problems reach-avoid,narrow-passage,heldout-gap,heldout-wall,heldout-slot,"
               "heldout-corridor,heldout-zigzag,heldout-ell,heldout-offset-gap,heldout-comb,"
               "heldout-long-hall,heldout-wide-room,sequencing] [--no-belief] "
               "[--tune-allocator] [--csv FILE] [--markdown FILE] [--source-dir DIR]\n"
               "       peer_comparison --summarize FILE.csv [--time-limit T] [--markdown FILE]\n";
  std::exit(2);
}

Arguments Parse(int argc, char** argv) {
  Arguments a;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) Usage(flag + " needs a value");
      return argv[++i];
    };
    try {
      if (flag == "--seeds")
        a.seeds = std::stoi(value());
      else if (flag == "--first-seed")
        a.first_seed = std::stoull(value());
      else if (flag == "--time-limit")
        a.time_limit = std::stod(value());
      else if (flag == "--no-belief")
        a.belief = false;
      else if (flag == "--tune-allocator")
        a.tune_allocator = true;
      else if (flag == "--csv")
        a.csv = value();
      else if (flag == "--markdown")
        a.markdown = value();
      else if (flag == "--source-dir")
        a.source_dir = value();
      else if (flag == "--summarize")
        a.summarize = value();
      else if (flag == "--problems") {
        std::stringstream list(value());
        for (std::string key; std::getline(list, key, ',');) a.problems.push_back(key);
      } else
        Usage("unknown flag " + flag);
    } catch (const std::logic_error&) {
      Usage("bad value for " + flag);
    }
  }
  if (a.seeds < 1) Usage("--seeds must be at least 1");
  if (!(a.time_limit > 0)) Usage("--time-limit must be positive");
  for (const std::string& key : a.problems) {
    const auto& all = ComparedProblems();
    if (std::none_of(all.begin(), all.end(),
                     [&](const ComparedProblem& p) { return p.key == key; }))
      Usage("unknown problem " + key);
  }
  return a;
}

void WriteSummary(const std::string& summary, const std::string& markdown) {
  std::cout << summary;
  if (!markdown.empty()) {
    std::ofstream out(markdown);
    out << summary;
    if (!out) throw std::runtime_error("cannot write " + markdown);
  }
}

int Main(int argc, char** argv) {
  const Arguments args = Parse(argc, argv);
  if (args.tune_allocator && !TuneProcessAllocator())
    std::cerr << "peer_comparison: --tune-allocator: not available with this C library\n";
  if (!args.summarize.empty()) {
    WriteSummary(Summary(ReadCsv(args.summarize), args.time_limit), args.markdown);
    return 0;
  }
  struct Loaded {
    const ComparedProblem* compared;
    Problem deterministic, belief;
    DeterministicTask task, belief_task;
  };
  std::vector<Loaded> loaded;
  for (const ComparedProblem& p : ComparedProblems()) {
    if (!args.problems.empty() &&
        std::find(args.problems.begin(), args.problems.end(), p.key) == args.problems.end())
      continue;
    Loaded l{&p,
             LoadSpec(args.source_dir + "/" + p.deterministic_spec),
             LoadSpec(args.source_dir + "/" + p.belief_spec),
             {},
             {}};
    l.task = MakeTask(l.deterministic, p.avoid, p.sequence, p.avoid_always);
    l.belief_task = MakeTask(l.belief, p.avoid, p.sequence, p.avoid_always);
    loaded.push_back(std::move(l));
  }
  std::ofstream csv(args.csv);
  if (!csv) throw std::runtime_error("cannot write " + args.csv);
  csv << kCsvHeader << "\n" << std::flush;
  std::vector<Row> rows;
  auto record = [&](Row row, const Loaded& l, const std::string& variant, int order) {
    row.problem = l.compared->key;
    row.variant = variant;
    row.order = order;
    csv << CsvLine(row) << "\n" << std::flush;
    std::cerr << row.problem << " " << variant << " " << row.tool << " seed " << row.seed << ": "
              << (row.success ? "success" : "no") << " " << Number(row.seconds) << " s, "
              << row.steps << " steps; " << row.message.substr(0, 160) << "\n";
    rows.push_back(std::move(row));
  };
  // Seeds outermost, so that a run cut short still has every problem at the same seeds.
  for (int i = 0; i < args.seeds; ++i) {
    const std::uint64_t seed = args.first_seed + i;
    for (const Loaded& l : loaded) {
      const bool idprtl_first = seed % 2 == 0;
      for (int turn = 1; turn <= 2; ++turn) {
        if ((turn == 1) == idprtl_first)
          record(RunIdprtl(l.deterministic, l.task, seed, args.time_limit), l, "deterministic",
                 turn);
        else
          record(RunOmpl(*l.compared, l.task, seed, args.time_limit), l, "deterministic", turn);
      }
      if (args.belief)
        record(RunIdprtl(l.belief, l.belief_task, seed, args.time_limit), l, "belief", 3);
    }
  }
  WriteSummary(Summary(rows, args.time_limit), args.markdown);
  return 0;
}

}  // namespace
}  // namespace idprtl::peers

int main(int argc, char** argv) {
  try {
    return idprtl::peers::Main(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "peer_comparison: " << e.what() << "\n";
    return 1;
  }
}
