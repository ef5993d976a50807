// Command-line behaviour that spans modules: `check --paths`, exit codes, one-line errors.
#include <gtest/gtest.h>

#include <algorithm>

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
