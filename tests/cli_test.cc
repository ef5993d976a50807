// Command-line behaviour that spans modules: `check --paths`, exit codes, one-line errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "idprtl/plan.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::RunCli;
using testing::SourcePath;

TEST(CheckCli, PathsOptionPrintsTheFirstAbstractPathsOfTheQuadrotor) {
  auto r = RunCli("check " + SourcePath("specs/quadrotor_inspection.yaml") + " --paths 5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int i = 1; i <= 5; ++i)
    EXPECT_NE(r.out.find("path " + std::to_string(i) + ": bound "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  cell 0: label {"), std::string::npos);
  EXPECT_NE(r.out.find("required {"), std::string::npos);
}

TEST(CheckCli, PathsOptionReportsInfeasibleAbstraction) {
  auto r = RunCli("check " + SourcePath("specs/examples/infeasible_by_abstraction.yaml") + " --paths 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("no further path up to bound"), std::string::npos) << r.out;
}

TEST(CheckCli, BadOptionValuesAreUsageErrors) {
  auto r = RunCli("check " + SourcePath("specs/quadrotor_inspection.yaml") + " --paths -1");
  EXPECT_EQ(r.exit_code, 2);
  auto s = RunCli("solve " + SourcePath("specs/quadrotor_inspection.yaml") + " --time-limit 0");
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_EQ(std::count(s.err.begin(), s.err.end(), '\n'), 1) << s.err;
  auto t = RunCli("solve " + SourcePath("specs/quadrotor_inspection.yaml") + " --max-bound abc");
  EXPECT_EQ(t.exit_code, 2);
  // The reason in words, short: not CLI11's range with the largest double written out.
  EXPECT_EQ(r.err, "idprtl: --paths: must be a number >= 0, got '-1' (see 'idprtl --help')\n");
  EXPECT_EQ(s.err, "idprtl: --time-limit: must be a positive number, got '0' (see 'idprtl --help')\n");
  EXPECT_EQ(t.err, "idprtl: --max-bound: must be a positive number, got 'abc' (see 'idprtl --help')\n");
  for (const char* bad : {"nan", "inf", "-2", "1x"}) {
    auto u = RunCli("solve " + SourcePath("specs/quadrotor_inspection.yaml") + " --noise-margin-eps-factor " + bad);
    EXPECT_EQ(u.exit_code, 2) << bad;
    EXPECT_EQ(u.err, std::string("idprtl: --noise-margin-eps-factor: must be a positive number, got '") + bad +
                         "' (see 'idprtl --help')\n");
    EXPECT_EQ(u.out, "");
  }
}

TEST(CheckCli, MissingSpecIsOneLineAndExitTwo) {
  auto r = RunCli("check /nonexistent/spec.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "/nonexistent/spec.yaml: cannot open file\n");
  EXPECT_EQ(r.out, "");
}

TEST(VerifyCli, PlanForAnotherSystemIsBadInput) {
  // The quadrotor's plan (3 inputs) against a 2-input spec.
  auto r = RunCli("verify " + SourcePath("specs/examples/reach_avoid.yaml") + " " +
                  SourcePath("specs/plans/quadrotor_inspection_both.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, SourcePath("specs/plans/quadrotor_inspection_both.json") +
                       ": plan.inputs[0]: expected 2 inputs (the spec's), got 3\n");
}

}  // namespace
}  // namespace idprtl

namespace idprtl {
namespace {

// Visit r unit boxes in order on a grid (serpentine, 3 apart), then rest at home forever: a 2-D
// double integrator, the generator of benchmarks/long_sequence.py (family "order").
std::string LongSequenceSpec(int r) {
  int cols = 1;
  while (cols * cols < r) ++cols;
  const int rows = (r + cols - 1) / cols;
  std::string s = "name: long-sequence-" + std::to_string(r) + "\nsystem:\n  states: [px, py, vx, vy]\n"
                  "  inputs: [ax, ay]\n  dt: 0.25\n"
                  "  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]\n"
                  "  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]\n  C: [[1, 0, 0, 0], [0, 1, 0, 0]]\n"
                  "  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}\n  noise: {diagonal: [0.01, 0.01]}\n"
                  "  input_bounds: {lower: [-1, -1], upper: [1, 1]}\n"
                  "  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [" + std::to_string(3 * cols + 2) + ", " +
                  std::to_string(3 * rows + 2) + ", 1.5, 1.5]}\n"
                  "initial:\n  mean: [0.5, 0.5, 0, 0]\n  covariance: {diagonal: [0.0001, 0.0001, 0.0001, 0.0001]}\n"
                  "eps: 0.05\npredicates:\n  home: {box: {px: [0, 1], py: [0, 1]}}\n";
  for (int i = 0; i < r; ++i) {
    const int row = i / cols, col = row % 2 ? cols - 1 - i % cols : i % cols;
    const int x = 3 * col + 2, y = 3 * row + 2;
    s += "  b" + std::to_string(i + 1) + ": {box: {px: [" + std::to_string(x) + ", " + std::to_string(x + 1) +
         "], py: [" + std::to_string(y) + ", " + std::to_string(y + 1) + "]}}\n";
  }
  std::string f = "F G home";
  for (int i = r; i >= 1; --i) f = "F(b" + std::to_string(i) + " & " + f + ")";
  return s + "formula: \"" + f + "\"\n";
}

// Issue 29: 64 boxes in order (65 state subformulas, bound 2r + 4 = 132), beyond the explicit
// search's label enumeration (12) and, before the chain search, beyond what solve answered at
// 60 s on a loaded machine. A functional check: a generous time limit, the plan re-verified.
TEST(SolveCli, SixtyFourBoxesInOrderSolveAndTheirPlanVerifies) {
  const std::string spec = testing::TempDir() + "/long_sequence_64.yaml";
  const std::string plan = testing::TempDir() + "/long_sequence_64.json";
  {
    std::ofstream out(spec);
    out << LongSequenceSpec(64);
  }
  std::remove(plan.c_str());
  auto r = RunCli("solve " + spec + " --quiet --time-limit 60 -o " + plan);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.out.rfind("feasible: ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("bound 132"), std::string::npos) << r.out;
  auto v = RunCli("verify " + spec + " " + plan);
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
  EXPECT_EQ(v.out.rfind("valid: ", 0), 0u) << v.out;
  // The discrete layer alone (check with a bound that admits the path): the same bound.
  {
    std::ofstream out(spec, std::ios::app);
    out << "solver:\n  max_bound: 140\n  time_limit: 60\n";
  }
  auto c = RunCli("check " + spec + " --paths 1");
  EXPECT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.out.find("path 1: bound 132, 132 cells, loop from cell 131"), std::string::npos) << c.out;
}

// Honest statistics (issue 22): the emptiness check's seconds are in the plan file, and the
// reader reads them back.
TEST(SolveCli, PlanFileStatsCarryTheEmptinessSeconds) {
  const std::string plan = testing::TempDir() + "/wall.json";
  // One thread: the check runs in turn, its time is the solve's.
  auto r = RunCli("solve " + SourcePath("specs/examples/separating_wall.yaml") + " --threads 1 --quiet -o " + plan);
  ASSERT_EQ(r.exit_code, 1) << r.out << r.err;  // infeasible: the emptiness check ran
  PlanFile f = ReadPlanFile(plan);
  EXPECT_GT(f.stats.emptiness_seconds, 0.0);
  EXPECT_LE(f.stats.emptiness_seconds, f.stats.total_seconds);
  EXPECT_EQ(f.stats.proof_thread_seconds, 0.0);
  // The stage times and the named rest make up the total (issue 22, honest statistics).
  const double parts = f.stats.bmc_seconds + f.stats.emptiness_seconds + f.stats.search_seconds +
                       f.stats.convex_seconds + f.stats.other_seconds;
  EXPECT_NEAR(parts, f.stats.total_seconds, 1e-6 * f.stats.total_seconds + 1e-12);
  // Two: the check runs on its own thread (docs/anytime_search.md), whose time is written too.
  r = RunCli("solve " + SourcePath("specs/examples/separating_wall.yaml") + " --threads 2 --quiet -o " + plan);
  ASSERT_EQ(r.exit_code, 1) << r.out << r.err;
  f = ReadPlanFile(plan);
  EXPECT_GT(f.stats.proof_thread_seconds, 0.0);
  EXPECT_LE(f.stats.emptiness_seconds, f.stats.total_seconds);
}

}  // namespace
}  // namespace idprtl
