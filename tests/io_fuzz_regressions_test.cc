// Regressions of what the libFuzzer targets (tests/fuzz, docs/fuzzing.md) found in plan files
// and bad-input messages, and the seeds of fuzz_plan, which must keep loading against its spec.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "idprtl/error.h"
#include "idprtl/plan.h"
#include "idprtl/spec.h"
#include "idprtl/verify.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::RunCli;
using testing::SourcePath;
using testing::SpecErrorOf;

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Plan(const std::string& plan_body, const std::string& rest = "") {
  return R"({"format": "idprtl-plan/1", "status": "feasible", "plan": )" + plan_body + rest + "}";
}

// fuzz_plan: nlohmann's parser throws out_of_range (not parse_error) for a number beyond the
// range of doubles; it escaped ParsePlanFile, and `verify` ended in "internal error", exit 4.
TEST(PlanFileFuzz, ANumberBeyondDoubleIsBadInput) {
  const std::string e = SpecErrorOf([] { ParsePlanFile(Plan(R"({"inputs": [[1e400]]})"), "p.json"); });
  EXPECT_EQ(e.rfind("p.json: malformed JSON: ", 0), 0u) << e;
  EXPECT_NE(e.find("number overflow"), std::string::npos) << e;
  auto r = RunCli("verify " + SourcePath("tests/fuzz/plan_spec.yaml") + " " +
                  SourcePath("tests/data/fuzz/plan_number_beyond_double.json"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;  // one line
  EXPECT_NE(r.err.find("plan_number_beyond_double.json: malformed JSON"), std::string::npos) << r.err;
}

// fuzz_plan (UBSan): stats.bound = 1.8e20 was cast to int (undefined behaviour).
TEST(PlanFileFuzz, StatsCountsBeyondTheirIntegerTypeAreRejected) {
  auto stats = [](const std::string& s) {
    return SpecErrorOf([&] {
      ParsePlanFile(R"({"format": "idprtl-plan/1", "status": "unknown", "stats": )" + s + "}", "p.json");
    });
  };
  EXPECT_EQ(stats(R"({"bound": 184467440737095516160})"), "p.json: stats.bound: out of range");
  EXPECT_EQ(stats(R"({"iterations": -3e9})"), "p.json: stats.iterations: out of range");
  EXPECT_EQ(stats(R"({"refinements": 2147483648})"), "p.json: stats.refinements: out of range");
  EXPECT_EQ(stats(R"({"tree_nodes": 1e19})"), "p.json: stats.tree_nodes: out of range");
  EXPECT_EQ(stats(R"({"bound": 2147483647, "tree_nodes": 1e18, "iterations": 3.0})"), "");
  const PlanFile f = ParsePlanFile(
      R"({"format": "idprtl-plan/1", "status": "unknown", "stats": {"bound": 7, "tree_nodes": 1e18}})", "p.json");
  EXPECT_EQ(f.stats.bound, 7);
  EXPECT_EQ(f.stats.tree_nodes, 1000000000000000000LL);
  EXPECT_EQ(SpecErrorOf([] { ReadPlanFile(SourcePath("tests/data/fuzz/plan_stats_bound_beyond_int.json")); }),
            SourcePath("tests/data/fuzz/plan_stats_bound_beyond_int.json") + ": stats.bound: out of range");
}

// By review, next to the above: plan.cells beyond int were wrapped by get<int>.
TEST(PlanFileFuzz, CellIndicesBeyondIntAreRejected) {
  EXPECT_EQ(SpecErrorOf([] { ParsePlanFile(Plan(R"({"inputs": [], "cells": [0, 4294967296]})"), "p.json"); }),
            "p.json: plan.cells[1]: out of range");
  EXPECT_EQ(SpecErrorOf([] { ParsePlanFile(Plan(R"({"inputs": [], "cells": [-9223372036854775808]})"), "p.json"); }),
            "p.json: plan.cells[0]: out of range");
  const PlanFile f = ParsePlanFile(Plan(R"({"inputs": [], "cells": [2147483647]})"), "p.json");
  EXPECT_EQ(f.plan->cells, std::vector<int>{2147483647});
}

// By review: a matrix of n empty rows after one row of n numbers asked for n x n doubles before
// the rows were checked (here 320 GB: std::bad_alloc, not a SpecError).
TEST(PlanFileFuzz, AMatrixIsCheckedBeforeItIsAllocated) {
  const int n = 200000;
  std::string g = "[[";
  for (int i = 0; i < n; ++i) g += i ? ",0" : "0";
  g += "]";
  for (int i = 1; i < n; ++i) g += ",[]";
  g += "]";
  EXPECT_EQ(SpecErrorOf([&] { ParsePlanFile(Plan(R"({"inputs": [], "feedback_gain": )" + g + "}"), "p.json"); }),
            "p.json: plan.feedback_gain[1]: expected 200000 numbers, got 0");
}

// fuzz_plan and fuzz_spec: a message quoting text of the file (a status, a top-level scalar)
// carried its line breaks, so "one line naming the file and key" did not hold.
TEST(PlanFileFuzz, BadInputMessagesAreOneLine) {
  EXPECT_EQ(SpecErrorOf([] { ParsePlanFile(R"({"format": "idprtl-plan/1", "status": "x\ny\r\u0001"})", "p.json"); }),
            "p.json: status: unknown status 'x\\ny\\r\\x01'");
  EXPECT_EQ(std::string(SpecError("f", "k", "a\tb\x7f").what()), "f: k: a\tb\\x7f");
  const std::string spec = SourcePath("tests/data/fuzz/spec_multiline_scalar_at_top.yaml");
  const std::string e = SpecErrorOf([&] { LoadSpec(spec); });
  EXPECT_EQ(e.rfind(spec + ": expected a mapping at the top level, got '", 0), 0u) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_NE(e.find("\\n"), std::string::npos) << e;
  auto r = RunCli("check " + spec);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
}

// The seeds of fuzz_plan (written by make_plan_seeds) load against its spec and get the
// verdicts they were made for: mutations start from files that reach the verifier's checks.
TEST(PlanFileFuzz, TheSeedsOfFuzzPlanStillLoadAndVerify) {
  const Problem pb = LoadSpec(SourcePath("tests/fuzz/plan_spec.yaml"));
  ASSERT_TRUE(pb.execution.closed_loop());
  struct Seed {
    const char* name;
    bool valid;
  };
  for (const Seed& s : {Seed{"patrol_loop", true}, Seed{"patrol_prefix", true}, Seed{"solved", true},
                        Seed{"patrol_no_loop", false}, Seed{"hover", false}}) {
    const std::string path = SourcePath(std::string("tests/fuzz/corpus/plan/") + s.name + ".json");
    const PlanFile f = ReadPlanFile(path);
    ASSERT_TRUE(f.plan) << path;
    EXPECT_EQ(SpecErrorOf([&] { CheckPlanFitsProblem(pb, *f.plan, path); }), "") << path;
    const VerifyResult r = VerifyPlan(pb, *f.plan);
    EXPECT_EQ(r.valid, s.valid) << path << ": " << r.message;
  }
  EXPECT_FALSE(ReadPlanFile(SourcePath("tests/fuzz/corpus/plan/infeasible.json")).plan);
  EXPECT_FALSE(ReadPlanFile(SourcePath("tests/fuzz/corpus/plan/unknown.json")).plan);
}

}  // namespace
}  // namespace idprtl
