// Time bounds (spec v1.2) through the command line: `check` shows the intervals and the
// untimed over-approximation the discrete layer works on, formula errors are one line with
// their column (exit 2), and `solve` returns a verified plan for a loose deadline but never
// `feasible` for one no plan can meet.

#include <gtest/gtest.h>

#include <algorithm>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "idprtl/bmc.h"
#include "idprtl/emptiness.h"
#include "idprtl/plan.h"
#include "idprtl/spec.h"
#include "idprtl/verify.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::RunCli;
using testing::SourcePath;

// specs/examples/reach_avoid.yaml with another formula, written to a temporary file.
std::string ReachAvoidWith(const std::string& formula, const std::string& file) {
  std::ifstream in(SourcePath("specs/examples/reach_avoid.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  const std::string spec = std::regex_replace(text.str(), std::regex("formula: \"[^\"]*\""), "formula: \"" + formula + "\"");
  const std::string path = testing::TempDir() + "/" + file;
  std::ofstream(path) << spec;
  return path;
}

TEST(TimedCli, CheckShowsTheIntervalsAndTheUntimedFormula) {
  const std::string spec = SourcePath("specs/examples/reach_avoid_deadline.yaml");
  auto r = RunCli("check " + spec + " --paths 1");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("  NNF:     !obstacle U[0,200] goal\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("discrete paths of the untimed over-approximation: !obstacle U goal\n"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("path 1: bound"), std::string::npos) << r.out;
}

TEST(TimedCli, FormulaErrorsAreOneLineWithTheirColumn) {
  struct Case {
    const char* formula;
    const char* reason;
  };
  for (const Case& c : {Case{"!obstacle U[9,3] goal", "empty time bound [9,3]: the lower bound is above the upper bound at column 15"},
                        Case{"F[-1,3] goal", "negative time bound '-1' at column 3"},
                        Case{"F[0,2.5] goal", "time bound '2.5' is not an integer at column 5"},
                        Case{"F[0,2000000] goal", "time bound 2000000 is above 1000000 (10^6) at column 5"},
                        Case{"F[0,5 goal", "expected ']' to close the time bound '[' at column 2, found 'goal' at column 7"}}) {
    const std::string spec = ReachAvoidWith(c.formula, "bad.yaml");
    for (const char* command : {"check ", "solve "}) {
      auto r = RunCli(command + spec);
      EXPECT_EQ(r.exit_code, 2) << c.formula << r.out << r.err;
      EXPECT_EQ(r.err, spec + ": formula: " + c.reason + "\n") << c.formula;
    }
  }
}

TEST(TimedCli, LooseDeadlineGivesAVerifiedPlan) {
  const std::string spec = SourcePath("specs/examples/reach_avoid_deadline.yaml");
  const std::string plan = testing::TempDir() + "/deadline.json";
  std::remove(plan.c_str());
  auto r = RunCli("solve " + spec + " --quiet --time-limit 60 -o " + plan);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.out.rfind("feasible: ", 0), 0u) << r.out;
  auto v = RunCli("verify " + spec + " " + plan);
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
  // The plan meets the deadline on the exact timed formula (not only the untimed one).
  const Problem pb = LoadSpec(spec);
  const PlanFile pf = ReadPlanFile(plan);
  ASSERT_TRUE(pf.plan);
  EXPECT_LE(pf.plan->steps(), 200 + 1);
  EXPECT_TRUE(VerifyPlan(pb, *pf.plan).valid);
}

TEST(TimedCli, ImpossibleDeadlineIsProvedByMinimumTime) {
  // The goal is about 6 away in each axis with |a| <= 1 and |v| <= 1.5: no plan reaches it
  // within 5 steps (1.25 s). The untimed formula is feasible, so the abstraction has no
  // proof; the mean-reachability LPs (deadline_proof.h) have one: exit 1, tag and detail in the
  // plan file.
  const std::string spec = ReachAvoidWith("!obstacle U[0,5] goal", "tight.yaml");
  const std::string plan = testing::TempDir() + "/tight.json";
  std::remove(plan.c_str());
  auto r = RunCli("solve " + spec + " --quiet --time-limit 4 -o " + plan);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_EQ(r.out.rfind("infeasible: ", 0), 0u) << r.out;
  const PlanFile pf = ReadPlanFile(plan);
  EXPECT_EQ(pf.status, PlanStatus::kInfeasible);
  EXPECT_EQ(pf.proof, "minimum-time");
  EXPECT_EQ(pf.proof_detail.rfind("!obstacle U[0,5] goal: `goal` cannot be reached before step 19 (fewest steps 19 > 5", 0),
            0u)
      << pf.proof_detail;
  EXPECT_FALSE(pf.plan);
  // A timed formula whose untimed over-approximation is empty: a sound proof.
  const std::string never = ReachAvoidWith("G[0,10] false | F[0,50] (goal & obstacle)", "never.yaml");
  auto p = RunCli("solve " + never + " --quiet --time-limit 20");
  EXPECT_EQ(p.exit_code, 1) << p.out << p.err;
  EXPECT_EQ(p.out.rfind("infeasible: ", 0), 0u) << p.out;
}

TEST(TimedCli, ADetourTooLongForItsDeadlineIsProvedByTheHorizonMilp) {
  // U[0,24]: the mean alone reaches the goal at step 19, the detour around the obstacle needs
  // more (no minimum-time proof); the horizon MILP at every plan length proves it: exit 1,
  // `horizon-milp` and its detail in the plan file. The same task with --stage horizon_milp
  // never says infeasible.
  const std::string spec = ReachAvoidWith("!obstacle U[0,24] goal", "detour24.yaml");
  const std::string plan = testing::TempDir() + "/detour24.json";
  std::remove(plan.c_str());
  auto r = RunCli("solve " + spec + " --quiet --time-limit 60 -o " + plan);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const PlanFile pf = ReadPlanFile(plan);
  EXPECT_EQ(pf.status, PlanStatus::kInfeasible);
  EXPECT_EQ(pf.proof, "horizon-milp");
  EXPECT_EQ(pf.proof_detail.rfind("the bounded formula looks at positions 0..24; its MILP is infeasible at 24 steps", 0), 0u)
      << pf.proof_detail;
  auto h = RunCli("solve " + spec + " --quiet --stage horizon_milp --time-limit 10");
  EXPECT_EQ(h.exit_code, 3) << h.out << h.err;
}

TEST(TimedCli, HorizonMilpStageSolvesATightDeadlineAndRefusesAHorizonPastItsLimit) {
  // --stage horizon_milp: the whole-horizon MILP alone (docs/time_bounds.md). A tight deadline
  // that the untimed plans miss is solved and verified; a bounded formula whose horizon is past
  // the MILP's limit (1000 steps) is a clear one-line error naming the file and key, exit 2,
  // and no plan file is written.
  const std::string spec = ReachAvoidWith("!obstacle U[0,40] goal", "within40.yaml");
  const std::string plan = testing::TempDir() + "/within40.json";
  std::remove(plan.c_str());
  auto r = RunCli("solve " + spec + " --quiet --stage horizon_milp --time-limit 60 -o " + plan);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.out.rfind("feasible: ", 0), 0u) << r.out;
  EXPECT_EQ(RunCli("verify " + spec + " " + plan).exit_code, 0);
  EXPECT_EQ(ReadPlanFile(plan).stats.stage, "horizon_milp");
  const std::string far = ReachAvoidWith("!obstacle U[0,5000] goal", "within5000.yaml");
  const std::string none = testing::TempDir() + "/within5000.json";
  std::remove(none.c_str());
  auto e = RunCli("solve " + far + " --quiet --stage horizon_milp -o " + none);
  EXPECT_EQ(e.exit_code, 2) << e.out << e.err;
  EXPECT_EQ(std::count(e.err.begin(), e.err.end(), '\n'), 1) << e.err;
  EXPECT_NE(e.err.find("within5000.yaml: formula: "), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("5000 steps"), std::string::npos) << e.err;
  EXPECT_FALSE(std::ifstream(none).good());
}

// The layers that read U and R as unbounded refuse a timed formula rather than drop its
// bounds; they take its untimed over-approximation, whose nodes the given formula has too.
TEST(TimedLayers, DiscreteLayerRejectsTimedFormulasAndTakesTheirOverApproximation) {
  const Problem pb = LoadSpec(SourcePath("specs/examples/reach_avoid_deadline.yaml"));
  ASSERT_TRUE(pb.formula.IsTimed());
  EXPECT_THROW(DiscretePlanner planner(pb), std::invalid_argument);
  EXPECT_THROW(CheckEmptiness(pb, EmptinessOptions()), std::invalid_argument);
  const Problem untimed = UntimedProblem(pb);
  EXPECT_FALSE(untimed.formula.IsTimed());
  EXPECT_EQ(untimed.formula.size(), pb.formula.size());  // the parser made its nodes
  EXPECT_EQ(untimed.ReadableFormula(), "!obstacle U goal");
  EmptinessOptions eo;
  eo.time_budget_seconds = 20;
  EXPECT_EQ(CheckEmptiness(untimed, eo).status, EmptinessResult::Status::kNonEmpty);
  DiscretePlanner planner(untimed);
  EXPECT_TRUE(planner.Next().has_path());
}

}  // namespace
}  // namespace idprtl
