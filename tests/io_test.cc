// Plan files (round trip, atomic writes, malformed input) and SVG plots.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "idprtl/error.h"
#include "idprtl/plan.h"
#include "idprtl/plot.h"
#include "idprtl/spec.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::RunCli;
using testing::SourcePath;
using testing::TempDir;

TEST(PlanFile, NumbersRoundTripExactly) {
  PlanFile f;
  f.spec = "s";
  f.status = PlanStatus::kFeasible;
  f.formula = "G a";
  f.discrete_cells = {{"a"}, {"a", "!b.x.hi"}};
  f.discrete_loop = 1;
  Plan p;
  Eigen::VectorXd u(2);
  u << 0.1, 1.0 / 3.0;
  p.inputs = {u, -u * 1e-300};
  p.loop_start = 1;
  Belief b;
  b.mean = Eigen::VectorXd::Constant(1, M_PI);
  b.covariance = Eigen::MatrixXd::Constant(1, 1, std::nextafter(2.0, 3.0));
  p.beliefs = {b, b, b};
  p.cells = {0, 1, 1};
  f.plan = p;
  f.stats.bound = 4;
  f.stats.total_seconds = 0.125;
  PlanFile g = ParsePlanFile(PlanFileToJson(f), "x.json");
  ASSERT_TRUE(g.plan);
  EXPECT_EQ(g.plan->inputs[0](1), 1.0 / 3.0);
  EXPECT_EQ(g.plan->inputs[1](0), -0.1 * 1e-300);
  EXPECT_EQ(g.plan->beliefs[2].mean(0), M_PI);
  EXPECT_EQ(g.plan->beliefs[1].covariance(0, 0), std::nextafter(2.0, 3.0));
  EXPECT_EQ(g.plan->loop_start, 1);
  EXPECT_EQ(g.plan->cells, (std::vector<int>{0, 1, 1}));
  EXPECT_EQ(g.discrete_cells, f.discrete_cells);
  EXPECT_EQ(g.discrete_loop, 1);
  EXPECT_EQ(g.stats.bound, 4);
  EXPECT_EQ(PlanFileToJson(g), PlanFileToJson(f));
}

TEST(PlanFile, UnknownKeysAreIgnoredAndPlanWithoutLoopReadsNull) {
  PlanFile g = ParsePlanFile(
      R"({"format": "idprtl-plan/1", "status": "feasible", "extra": [1, 2],
          "plan": {"steps": 1, "loop_start": null, "inputs": [[0.5]], "future": true}})",
      "x.json");
  ASSERT_TRUE(g.plan);
  EXPECT_FALSE(g.plan->loop_start);
  EXPECT_EQ(g.plan->inputs.size(), 1u);
}

TEST(PlanFile, MalformedFilesAreRejectedWithKey) {
  auto msg = [](const std::string& text) {
    try {
      ParsePlanFile(text, "p.json");
    } catch (const SpecError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(msg(R"({"format": "other/2", "status": "feasible"})"),
            "p.json: format: unsupported format 'other/2' (expected idprtl-plan/1)");
  EXPECT_EQ(msg(R"({"format": "idprtl-plan/1", "status": "maybe"})"),
            "p.json: status: unknown status 'maybe'");
  EXPECT_EQ(msg(R"({"format": "idprtl-plan/1", "status": "feasible", "plan": {"inputs": [[1], [1, 2]]}})"),
            "p.json: plan.inputs[1]: expected 1 numbers, got 2");
  EXPECT_EQ(msg(R"({"format": "idprtl-plan/1", "status": "feasible", "plan": {"inputs": [["a"]]}})"),
            "p.json: plan.inputs[0][0]: expected a number");
  EXPECT_EQ(msg(R"({"format": "idprtl-plan/1", "status": "feasible", "plan": {"inputs": [], "loop_start": -1}})"),
            "p.json: plan.loop_start: out of range");
  EXPECT_EQ(msg("[1, 2"), msg("[1, 2"));  // deterministic
  EXPECT_EQ(msg("[1, 2").rfind("p.json: JSON syntax error: ", 0), 0u) << msg("[1, 2");
}

TEST(PlanFile, WritesAtomicallyAndLeavesNoTemporaryFiles) {
  const std::string dir = TempDir();
  PlanFile f;
  f.spec = "s";
  WritePlanFile(f, dir + "/plan.json");
  int files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
  EXPECT_EQ(ReadPlanFile(dir + "/plan.json").spec, "s");
  EXPECT_THROW(WritePlanFile(f, dir + "/missing-dir/plan.json"), SpecError);
  std::filesystem::remove_all(dir);
}

TEST(Plot, QuadrotorPlotRendersWithRsvg) {
  const std::string dir = TempDir();
  auto r = RunCli("plot " + SourcePath("specs/quadrotor_inspection_both.yaml") + " " +
                  SourcePath("specs/plans/quadrotor_inspection_both.json") + " -o " + dir + "/q.svg");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir + "/q.svg");
  std::string svg((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(svg.find("<ellipse"), std::string::npos);
  EXPECT_NE(svg.find("<title>pole1</title>"), std::string::npos);
  EXPECT_NE(svg.find(">loop</text>"), std::string::npos);
  if (std::system("command -v rsvg-convert >/dev/null 2>&1") != 0) GTEST_SKIP() << "rsvg-convert missing";
  ASSERT_EQ(std::system(("rsvg-convert " + dir + "/q.svg -o " + dir + "/q.png").c_str()), 0);
  EXPECT_GT(std::filesystem::file_size(dir + "/q.png"), 10000u);
  std::filesystem::remove_all(dir);
}

TEST(Plot, DimsOptionNamesStatesAndRejectsUnknownOnes) {
  const std::string dir = TempDir();
  auto ok = RunCli("plot " + SourcePath("specs/quadrotor_inspection_both.yaml") + " " +
                   SourcePath("specs/plans/quadrotor_inspection_both.json") + " -o " + dir + "/q.svg --dims py,pz");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  auto bad = RunCli("plot " + SourcePath("specs/quadrotor_inspection_both.yaml") + " " +
                    SourcePath("specs/plans/quadrotor_inspection_both.json") + " -o " + dir + "/r.svg --dims py,qz");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err.rfind("--dims: unknown state 'qz'", 0), 0u) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/r.svg"));
  std::filesystem::remove_all(dir);
}

TEST(Cli, HelpAndVersion) {
  auto v = RunCli("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_EQ(v.out, "idprtl 0.1.0\n");
  for (const char* cmd : {"check", "verify", "plot"}) {
    auto h = RunCli(std::string(cmd) + " --help");
    EXPECT_EQ(h.exit_code, 0) << cmd;
    EXPECT_NE(h.out.find("SPEC"), std::string::npos) << cmd;
  }
  auto none = RunCli("");
  EXPECT_EQ(none.exit_code, 2);
  auto unknown = RunCli("frobnicate");
  EXPECT_EQ(unknown.exit_code, 2);
}

}  // namespace
}  // namespace idprtl
