// idPRTL end to end: the library entry point and `idprtl solve` through the CLI.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "idprtl/plan.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::RunCli;
using testing::SourcePath;
using testing::TempDir;

TEST(Synthesizer, SolvesTheQuadrotorExampleAndThePlanVerifies) {
  Problem pb = LoadSpec(SourcePath("specs/quadrotor_inspection_both.yaml"));
  Synthesizer::Options opt = Synthesizer::Options::FromProblem(pb);
  opt.seed = 1;
  opt.time_limit = 60;
  Synthesizer synth(pb, opt);
  Synthesizer::Result r = synth.Solve();
  ASSERT_EQ(r.status, Synthesizer::Status::kFeasible) << r.message;
  ASSERT_TRUE(r.plan);
  EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid);
  ASSERT_TRUE(r.path);
  EXPECT_EQ(static_cast<int>(r.plan->cells.size()), r.plan->steps() + 1);
  PlanFile f = r.ToPlanFile(pb);
  EXPECT_EQ(f.status, PlanStatus::kFeasible);
  EXPECT_EQ(f.discrete_cells.size(), r.path->required.size());
}

// The remembered-lasso check (issue 13 item 5): with inputs in [0.5, 1] no mean can repeat, so
// no loop closes, but the abstraction has self-loops in `a` and `w`. The convex stage blocks
// `{} -> loop[{a}]` as an exact lasso of labels; BMC then proposes the same merged search
// problem with other labels (`q` true or false inside `a`, other prefixes), which synthesis must
// block without searching it again: every iteration searches a different problem. (Without
// the check the same two problems are searched 8 times up to bound 6.)
TEST(Synthesizer, AFailedMergedLassoIsNotSearchedAgain) {
  const Problem pb = testing::SpecFromText(
      "name: drift\nsystem:\n  A: [[1]]\n  B: [[1]]\n  C: [[1]]\n  disturbance: [[0.0001]]\n  noise: [[0.01]]\n"
      "  input_bounds: {lower: [0.5], upper: [1]}\n  state_bounds: {lower: [0], upper: [20]}\n"
      "initial:\n  mean: [0.5]\n  covariance: [[0.0001]]\n"
      "predicates:\n  a: {box: {x0: [10, 12]}}\n  q: {box: {x0: [11, 20]}}\n  w: {box: {x0: [5, 6]}}\n"
      "formula: \"F G a | G q | F G w\"\n");
  Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
  o.time_limit = 120;  // (it ends when bound 6 is exhausted, after about 0.5 s of CPU)
  o.rrt_first_samples = 0;  // every path goes to the convex stage, whose blocks are exact
  o.max_bound = 6;
  Synthesizer synth(pb, o);
  std::vector<std::string> searched;
  synth.set_progress([&](const Synthesizer::Iteration& it) { searched.push_back(it.path); });
  const Synthesizer::Result r = synth.Solve();
  EXPECT_EQ(r.status, Synthesizer::Status::kUnknown) << r.message;
  // Exact counterexamples only (the convex stage's): more time cannot help, so the solve ends
  // at the user's bound (docs/anytime_search.md), long before the time limit.
  EXPECT_NE(r.message.find("max bound 6 reached"), std::string::npos) << r.message;
  EXPECT_LT(r.statistics.total_seconds, 60.0) << r.message;
  EXPECT_TRUE(r.proof.empty()) << r.proof;
  ASSERT_GE(searched.size(), 2u);
  std::vector<std::string> sorted = searched;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end())
      << "a merged search problem was searched twice (" << searched.size() << " iterations)";
  // The check did block proposals: more blocks than searches.
  EXPECT_GT(r.statistics.blocked, static_cast<int>(searched.size())) << r.message;
}

TEST(Synthesizer, TooSmallBoundIsUnknownNotInfeasible) {
  Problem pb = LoadSpec(SourcePath("specs/quadrotor_inspection_both.yaml"));
  Synthesizer::Options opt = Synthesizer::Options::FromProblem(pb);
  opt.max_bound = 2;
  Synthesizer::Result r = Synthesizer(pb, opt).Solve();
  EXPECT_EQ(r.status, Synthesizer::Status::kUnknown);
  EXPECT_EQ(r.message.rfind("no abstract path up to bound 2 (a bounded result, not a proof)", 0), 0u) << r.message;
  EXPECT_TRUE(r.proof.empty());
  EXPECT_EQ(r.ToPlanFile(pb).status, PlanStatus::kUnknown);
}

TEST(Synthesizer, InfeasibleByAbstractionIsProvedQuickly) {
  Problem pb = LoadSpec(SourcePath("specs/examples/infeasible_by_abstraction.yaml"));
  Synthesizer synth(pb, Synthesizer::Options::FromProblem(pb));
  Synthesizer::Result r = synth.Solve();
  EXPECT_EQ(r.status, Synthesizer::Status::kInfeasible) << r.message;
  EXPECT_EQ(r.proof, "abstraction-empty");
  EXPECT_FALSE(r.proof_detail.empty());
  EXPECT_FALSE(r.plan);
  EXPECT_EQ(r.statistics.iterations, 0);
}

TEST(Synthesizer, InfeasibleByUncertaintyIsNeverFeasible) {
  Problem pb = LoadSpec(SourcePath("specs/examples/infeasible_by_uncertainty.yaml"));
  Synthesizer::Options opt = Synthesizer::Options::FromProblem(pb);
  opt.time_limit = 5;
  Synthesizer synth(pb, opt);
  Synthesizer::Result r = synth.Solve();
  EXPECT_EQ(r.status, Synthesizer::Status::kInfeasible) << r.message;
  EXPECT_EQ(r.proof, "covariance-lower-bound");
  EXPECT_NE(r.proof_detail.find("`goal` holds at no belief after step 0"), std::string::npos) << r.proof_detail;
  EXPECT_FALSE(r.plan);
}

TEST(Synthesizer, SameSeedSamePlan) {
  Problem pb = LoadSpec(SourcePath("specs/examples/reach_avoid.yaml"));
  Synthesizer::Options opt = Synthesizer::Options::FromProblem(pb);
  opt.seed = 3;
  Synthesizer::Result a = Synthesizer(pb, opt).Solve();
  Synthesizer::Result b = Synthesizer(pb, opt).Solve();
  ASSERT_EQ(a.status, Synthesizer::Status::kFeasible) << a.message;
  ASSERT_EQ(b.status, Synthesizer::Status::kFeasible) << b.message;
  ASSERT_EQ(a.plan->steps(), b.plan->steps());
  for (int k = 0; k < a.plan->steps(); ++k) ASSERT_EQ(a.plan->inputs[k], b.plan->inputs[k]) << k;
}

TEST(Synthesizer, OptionsAreValidated) {
  Synthesizer::Options o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.time_limit = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "time_limit must be positive");
  o.time_limit = 1;
  o.margin_only_attempts = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "margin_only_attempts must be non-negative");
}

TEST(SolveCli, QuadrotorSolvesAndTheWrittenPlanVerifies) {
  const std::string dir = TempDir();
  const std::string spec = SourcePath("specs/quadrotor_inspection.yaml");
  auto r = RunCli("solve " + spec + " -o " + dir + "/plan.json --plot " + dir + "/plan.svg --seed 2 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.err, "");  // --quiet
  EXPECT_EQ(r.out.rfind("feasible: ", 0), 0u) << r.out;
  auto v = RunCli("verify " + spec + " " + dir + "/plan.json");
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
  EXPECT_TRUE(std::filesystem::exists(dir + "/plan.svg"));
  std::filesystem::remove_all(dir);
}

// --belief-lqr was removed (docs/feasibility_search.md, "Belief-LQR: removed"): one line
// that says so, exit 2, nothing written.
TEST(SolveCli, RemovedBeliefLqrFlagSaysSoInOneLine) {
  const std::string dir = TempDir();
  const std::string spec = SourcePath("specs/examples/reach_avoid_active.yaml");
  for (const std::string flag : {"--belief-lqr", "--belief-lqr=1"}) {
    auto r = RunCli("solve " + spec + " -o " + dir + "/plan.json --seed 0 --quiet " + flag);
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("idprtl: --belief-lqr was removed", 0), 0u) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/plan.json"));
  }
  std::filesystem::remove_all(dir);
}

TEST(SolveCli, ProgressGoesToStderrOneLinePerIteration) {
  auto r = RunCli("solve " + SourcePath("specs/examples/reach_avoid.yaml") + " --seed 0");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("iteration 1: bound"), std::string::npos) << r.err;
}

TEST(SolveCli, InfeasibleExitsOneAndWritesThePlanFile) {
  const std::string dir = TempDir();
  auto r = RunCli("solve " + SourcePath("specs/examples/infeasible_by_abstraction.yaml") + " -o " + dir + "/p.json --quiet");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  PlanFile f = ReadPlanFile(dir + "/p.json");
  EXPECT_EQ(f.status, PlanStatus::kInfeasible);
  EXPECT_EQ(f.proof, "abstraction-empty");
  EXPECT_FALSE(f.proof_detail.empty());
  EXPECT_NE(r.out.find("[proof: abstraction-empty"), std::string::npos) << r.out;
  EXPECT_FALSE(f.plan);
  EXPECT_FALSE(f.reason.empty());
  std::filesystem::remove_all(dir);
}

TEST(SolveCli, TooSmallTimeLimitExitsThreeWithinTheLimit) {
  // The uncertainty-infeasible example with a huge sample budget: the search of its first
  // abstract path runs until the time limit stops it. One thread: with two the proof runs
  // beside the search from the start and ends the solve with `infeasible` in about 0.3 s.
  const std::string dir = TempDir();
  auto t0 = std::chrono::steady_clock::now();
  auto r = RunCli("solve " + SourcePath("specs/examples/infeasible_by_uncertainty.yaml") + " -o " + dir +
                  "/p.json --quiet --max-bound 40 --samples 1000000 --time-limit 1 --threads 1");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  PlanFile f = ReadPlanFile(dir + "/p.json");
  EXPECT_EQ(f.status, PlanStatus::kUnknown);
  EXPECT_NE(f.reason.find("time limit"), std::string::npos) << f.reason;
  EXPECT_LT(wall, 1.0 + 3.0);  // the limit plus start-up and a generous margin for a loaded machine
  std::filesystem::remove_all(dir);
}

TEST(SolveCli, TooSmallSampleBudgetRetriesUntilTheTimeLimit) {
  // One sample per cell rarely realizes the quadrotor's paths in a search. Search failures are
  // no proof (docs/anytime_search.md): every path up to the bound is tried and soft-blocked,
  // then retried with rounds twice as long, until a plan is found or the time limit ends the
  // solve. It is never infeasible, and never unknown before the time limit. (Before the anytime
  // schedule it ended `unknown`, "bound exhausted", after about 1 s of the 60.)
  const std::string dir = TempDir();
  const double limit = 3.0;
  auto r = RunCli("solve " + SourcePath("specs/quadrotor_inspection_both.yaml") + " -o " + dir +
                  "/p.json --quiet --samples 1 --max-bound 8 --time-limit " + std::to_string(limit));
  PlanFile f = ReadPlanFile(dir + "/p.json");
  if (r.exit_code == 0) {
    EXPECT_EQ(f.status, PlanStatus::kFeasible);
    ASSERT_TRUE(f.plan.has_value());
    EXPECT_TRUE(VerifyPlan(LoadSpec(SourcePath("specs/quadrotor_inspection_both.yaml")), *f.plan).valid);
    EXPECT_GT(f.stats.retried_paths, 0) << "solved in the first round of every path";
  } else {
    EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
    EXPECT_EQ(f.status, PlanStatus::kUnknown);
    EXPECT_NE(f.reason.find("time limit"), std::string::npos) << f.reason;
    EXPECT_GE(f.stats.total_seconds, 0.9 * limit) << f.reason;
  }
  std::filesystem::remove_all(dir);
}

TEST(SolveCli, EveryInvalidSpecExitsTwoAndLeavesNoPlanFile) {
  const std::string dir = TempDir();
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator(SourcePath("specs/invalid"))) {
    if (e.path().extension() != ".yaml") continue;
    ++count;
    auto r = RunCli("solve " + e.path().string() + " -o " + dir + "/p.json --quiet");
    EXPECT_EQ(r.exit_code, 2) << e.path();
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << e.path() << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/p.json")) << e.path();
  }
  EXPECT_GE(count, 30);
  std::filesystem::remove_all(dir);
}

TEST(SolveCli, SigintStopsCleanlyWithStatusUnknownAndAPlanFile) {
  const std::string dir = TempDir();
  const std::string plan = dir + "/p.json";
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // A solve that cannot finish soon: the uncertainty-infeasible example with a long limit and
    // a huge sample budget, so that its first search runs until it is stopped. One thread: with
    // two the proof runs beside the search from the start and ends the solve in about 0.2 s.
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execl(IDPRTL_CLI, IDPRTL_CLI, "solve", SourcePath("specs/examples/infeasible_by_uncertainty.yaml").c_str(),
          "-o", plan.c_str(), "--time-limit", "120", "--max-bound", "40", "--samples", "1000000", "--quiet",
          "--threads", "1", static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(pid, SIGINT);
  int status = 0;
  auto t0 = std::chrono::steady_clock::now();
  waitpid(pid, &status, 0);
  double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);
  EXPECT_LT(waited, 10.0);
  PlanFile f = ReadPlanFile(plan);
  EXPECT_EQ(f.status, PlanStatus::kUnknown);
  EXPECT_EQ(f.reason, "interrupted");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace idprtl
