// Decomposition of independent robots (src/synthesis/decomposition.h): the block detection,
// the group sub-problems, the combination in time, and solves of teams whose joint search
// fails within a small limit.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "idprtl/spec.h"
#include "idprtl/steering.h"
#include "idprtl/trajopt.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"
#include "synthesis/decomposition.h"
#include "test_util.h"

namespace idprtl {
namespace {

using internal::CombinePlans;
using internal::Decomposition;
using internal::DetectDecomposition;
using internal::GroupProblem;
using testing::SourcePath;
using testing::SpecFromText;

// Two 1-D double integrators (x1, v1) and (x2, v2); `noise` and `formula` and `covariance`
// are filled in by each test.
std::string TwoRobots(const std::string& noise, const std::string& formula,
                      const std::string& covariance = "{diagonal: [0.01, 0.001, 0.01, 0.001]}",
                      const std::string& extra_predicates = "") {
  return R"(name: two
system:
  states: [x1, v1, x2, v2]
  inputs: [a1, a2]
  dt: 0.25
  A: [[1, 0.25, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.25], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0.25, 0], [0, 0.03125], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 0, 1, 0]]
  disturbance: {diagonal: [0.0001, 0.0004, 0.0001, 0.0004]}
  noise: )" + noise + R"(
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, -1.5, 0, -1.5], upper: [10, 1.5, 10, 1.5]}
initial:
  mean: [1, 0, 1, 0]
  covariance: )" + covariance + R"(
predicates:
  goal1: {box: {x1: [4, 5]}}
  goal2: {box: {x2: [6, 7]}}
  apart: {h: [1, 0, -1, 0], a: 3}
)" + extra_predicates + "formula: \"" + formula + "\"\n";
}

TEST(DecompositionDetect, IndependentRobotsFormGroupsWithTheirConjuncts) {
  const Problem pb = SpecFromText(TwoRobots("{diagonal: [\"0.01 + 0.1 * (x1 - 4)^2\", \"0.02\"]}",
                                            "F goal1 & G F goal2"));
  const Decomposition d = DetectDecomposition(pb);
  ASSERT_TRUE(d.decomposable()) << d.why_not;
  ASSERT_EQ(d.groups(), 2);
  EXPECT_EQ(d.states[0], (std::vector<int>{0, 1}));
  EXPECT_EQ(d.states[1], (std::vector<int>{2, 3}));
  EXPECT_EQ(d.inputs[1], (std::vector<int>{1}));
  EXPECT_EQ(d.outputs[1], (std::vector<int>{1}));
  EXPECT_EQ(d.coupling(), 0);
  ASSERT_EQ(d.conjuncts.size(), 2u);
  EXPECT_EQ(d.conjuncts[0].group, 0);
  EXPECT_EQ(d.conjuncts[1].group, 1);

  // The sub-problem of the second robot: its states, noise, bounds and formula.
  const Problem sub = GroupProblem(pb, d, 1);
  EXPECT_EQ(sub.system.state_names, (std::vector<std::string>{"x2", "v2"}));
  EXPECT_EQ(sub.system.n(), 2);
  EXPECT_EQ(sub.system.m(), 1);
  EXPECT_EQ(sub.system.noise.expressions(), (std::vector<std::string>{"0.02"}));
  EXPECT_DOUBLE_EQ(sub.system.noise.Evaluate(sub.initial.mean)(0, 0), 0.02);
  EXPECT_EQ(sub.ReadableFormula(), "G F goal2");
  EXPECT_EQ(sub.predicates.size(), 1u);
  // The first robot's noise stays an expression over its own state.
  const Problem first = GroupProblem(pb, d, 0);
  EXPECT_TRUE(first.system.noise.state_dependent());
  Eigen::VectorXd at(2);
  at << 5, 0;
  EXPECT_NEAR(first.system.noise.Evaluate(at)(0, 0), 0.11, 1e-12);
}

TEST(DecompositionDetect, ANoiseTermOverAnotherRobotCouplesThem) {
  // Robot 1's measurement noise reads robot 2's position: one block.
  const Problem pb = SpecFromText(TwoRobots("{diagonal: [\"0.01 + 0.1 * (x2 - 4)^2\", \"0.02\"]}",
                                            "F goal1 & G F goal2"));
  EXPECT_EQ(pb.system.noise.ExpressionStates(0), (std::vector<int>{2}));
  const Decomposition d = DetectDecomposition(pb);
  EXPECT_FALSE(d.decomposable());
  EXPECT_EQ(d.groups(), 1);
}

TEST(DecompositionDetect, CorrelatedNoiseOrInitialCovarianceCouple) {
  const Problem w = SpecFromText(TwoRobots("[[0.01, 0.001], [0.001, 0.02]]", "F goal1 & G F goal2"));
  EXPECT_FALSE(DetectDecomposition(w).decomposable());
  const Problem s0 = SpecFromText(TwoRobots(
      "{diagonal: [0.01, 0.02]}", "F goal1 & G F goal2",
      "[[0.01, 0, 0.001, 0], [0, 0.001, 0, 0], [0.001, 0, 0.01, 0], [0, 0, 0, 0.001]]"));
  EXPECT_FALSE(DetectDecomposition(s0).decomposable());
}

TEST(DecompositionDetect, AnAtomOverTwoRobotsIsACouplingConjunct) {
  const Problem pb = SpecFromText(TwoRobots("{diagonal: [0.01, 0.02]}", "F goal1 & G (F goal2 & apart)"));
  const Decomposition d = DetectDecomposition(pb);
  ASSERT_TRUE(d.decomposable()) << d.why_not;
  EXPECT_EQ(d.coupling(), 1);
  // G (F goal2 & apart) splits under G into G F goal2 (robot 2) and G apart (coupling).
  ASSERT_EQ(d.conjuncts.size(), 3u);
  EXPECT_EQ(d.conjuncts[1].group, 1);
  EXPECT_TRUE(d.conjuncts[1].under_g);
  EXPECT_EQ(d.conjuncts[2].group, -1);
  EXPECT_EQ(GroupProblem(pb, d, 1).ReadableFormula(), "G F goal2");
}

TEST(DecompositionDetect, AJointTaskDoesNotSplit) {
  // A disjunction over both robots is one coupling conjunct; the groups still plan alone.
  const Problem pb = SpecFromText(TwoRobots("{diagonal: [0.01, 0.02]}", "F goal1 | F goal2"));
  const Decomposition d = DetectDecomposition(pb);
  ASSERT_TRUE(d.decomposable());
  EXPECT_EQ(d.coupling(), 1);
  EXPECT_EQ(d.conjuncts.size(), 1u);
}

TEST(DecompositionCombine, LoopsUnrollToTheirLcmAndPrefixesAlign) {
  const Problem pb = SpecFromText(TwoRobots("{diagonal: [0.01, 0.02]}", "G F goal1 & G F goal2"));
  const Decomposition d = DetectDecomposition(pb);
  ASSERT_EQ(d.groups(), 2);
  const std::vector<Problem> subs{GroupProblem(pb, d, 0), GroupProblem(pb, d, 1)};
  // Hand-made lassos over the inputs alone (CombinePlans does not need them to verify unless it
  // pads): robot 1 loop of 2 steps after a prefix of 1, robot 2 loop of 3 after a prefix of 4.
  auto u = [](double a) { return Eigen::VectorXd::Constant(1, a); };
  Plan p1, p2;
  p1.inputs = {u(0.5), u(1), u(-1)};
  p1.loop_start = 1;
  p2.inputs = {u(0.1), u(0.2), u(0.3), u(0.4), u(1), u(0), u(-1)};
  p2.loop_start = 4;
  std::string why;
  const std::optional<Plan> c = CombinePlans(pb, d, subs, {p1, p2}, 100, nullptr, &why);
  ASSERT_TRUE(c) << why;
  EXPECT_EQ(*c->loop_start, 4);
  ASSERT_EQ(c->steps(), 4 + 6);  // prefix 4, loop lcm(2, 3) = 6
  const std::vector<double> robot1{0.5, 1, -1, 1, -1, 1, -1, 1, -1, 1};
  const std::vector<double> robot2{0.1, 0.2, 0.3, 0.4, 1, 0, -1, 1, 0, -1};
  for (int t = 0; t < c->steps(); ++t) {
    EXPECT_EQ(c->inputs[t](0), robot1[t]) << t;
    EXPECT_EQ(c->inputs[t](1), robot2[t]) << t;
  }
}

// Loops without a step at rest (the velocity never 0 at a step), of 2 and 3 steps, with a
// longest common loop of 5 (lcm 6 is not allowed): hovering cannot pad robot 1's loop to 3;
// re-steering a stretch of it over one more step does, and the combined plan verifies.
TEST(DecompositionCombine, LoopsWithoutARestAreReSteeredToACommonLength) {
  const Problem pb = SpecFromText(TwoRobots("{diagonal: [0.01, 0.02]}", "G in1 & G in2", "{diagonal: [0.01, 0.001, 0.01, 0.001]}",
                                            "  in1: {box: {x1: [0.5, 3]}}\n  in2: {box: {x2: [0.5, 3]}}\n"));
  const Decomposition d = DetectDecomposition(pb);
  ASSERT_EQ(d.groups(), 2);
  const std::vector<Problem> subs{GroupProblem(pb, d, 0), GroupProblem(pb, d, 1)};
  auto u = [](double a) { return Eigen::VectorXd::Constant(1, a); };
  // Robot 1: to v = 0.125, then v = -0.125, 0.125, ... (x returns every 2 steps).
  // Robot 2: to v = -1/12, then a loop of 3 steps (v = 1/6, -1/12, -1/12; x returns).
  Plan p1, p2;
  p1.inputs = {u(0.5), u(-1), u(1)};
  p1.loop_start = 1;
  p2.inputs = {u(-1.0 / 3), u(1), u(-1), u(0)};
  p2.loop_start = 1;
  for (int g = 0; g < 2; ++g) {
    const VerifyResult v = VerifyPlan(subs[g], g == 0 ? p1 : p2);
    ASSERT_TRUE(v.valid) << "robot " << g + 1 << ": " << v.message;
  }
  std::string why;
  const std::optional<Plan> c = CombinePlans(pb, d, subs, {p1, p2}, 5, nullptr, &why);
  ASSERT_TRUE(c) << why;
  const int loop = c->steps() - *c->loop_start;
  EXPECT_GE(loop, 3);
  EXPECT_LE(loop, 5);
  const VerifyResult v = VerifyPlan(pb, *c);
  EXPECT_TRUE(v.valid) << v.message;
}

// The beacon-detour team of three robots (benchmarks/specs/teams, scripts/make_beacon_team_specs.py).
Problem BeaconTeam3() { return LoadSpec(SourcePath("benchmarks/specs/teams/beacon_team_3_layout0.yaml")); }

TEST(DecompositionSolve, BeaconTeamDetectsThreeRobots) {
  const Problem pb = BeaconTeam3();
  const Decomposition d = DetectDecomposition(pb);
  ASSERT_TRUE(d.decomposable()) << d.why_not;
  ASSERT_EQ(d.groups(), 3);
  for (int g = 0; g < 3; ++g) {
    EXPECT_EQ(d.states[g].size(), 4u);
    EXPECT_EQ(d.inputs[g].size(), 2u);
    const std::string r = std::to_string(g + 1);
    EXPECT_EQ(GroupProblem(pb, d, g).ReadableFormula(), "G !wall" + r + " & F target" + r);
  }
  EXPECT_EQ(d.coupling(), 0);
}

TEST(DecompositionSolve, BeaconTeamFailsJointlyAndSolvesByGroups) {
  const Problem pb = BeaconTeam3();
  Synthesizer::Options o;
  o.seed = 1;
  o.time_limit = 8;
  o.threads = 2;
  o.decompose = false;
  const Synthesizer::Result joint = Synthesizer(pb, o).Solve();
  EXPECT_FALSE(joint.success()) << joint.BriefReport();

  o.decompose = true;
  o.time_limit = 40;  // a bound, not a target: the solve ends when the groups are planned
  const Synthesizer::Result r = Synthesizer(pb, o).Solve();
  ASSERT_TRUE(r.success()) << r.message;
  EXPECT_EQ(r.statistics.decomposition_groups, 3);
  EXPECT_TRUE(r.statistics.decomposed);
  ASSERT_TRUE(r.plan);
  const VerifyResult v = VerifyPlan(pb, *r.plan);
  EXPECT_TRUE(v.valid) << v.message;
  const PlanFile f = r.ToPlanFile(pb);
  EXPECT_EQ(f.stats.decomposition_groups, 3);
  EXPECT_NE(PlanFileToJson(f).find("\"decomposition_groups\": 3"), std::string::npos);

  // Same seed, same plan.
  const Synthesizer::Result again = Synthesizer(pb, o).Solve();
  ASSERT_TRUE(again.success());
  ASSERT_EQ(again.plan->steps(), r.plan->steps());
  for (int t = 0; t < r.plan->steps(); ++t) EXPECT_EQ(again.plan->inputs[t], r.plan->inputs[t]) << t;
}

TEST(DecompositionSolve, PatrolsCombineAndVerify) {
  const Problem pb = LoadSpec(SourcePath("benchmarks/specs/patrol/patrol_5_layout0.yaml"));
  Synthesizer::Options o;
  o.seed = 2;
  o.time_limit = 30;
  o.threads = 2;
  const Synthesizer::Result r = Synthesizer(pb, o).Solve();
  ASSERT_TRUE(r.success()) << r.message;
  EXPECT_TRUE(r.statistics.decomposed);
  EXPECT_EQ(r.statistics.decomposition_groups, 5);
  EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid);
}

// Groups solved at once (threads 2 and 4: 2 and 4 workers, synthesis/decomposition.h) give
// the plan of one worker: a group's plan depends on its seed, not on the worker or the order.
TEST(DecompositionSolve, GroupsSolvedAtOnceGiveThePlanOfOneAtATime) {
  const Problem pb = LoadSpec(SourcePath("benchmarks/specs/patrol/patrol_5_layout0.yaml"));
  Synthesizer::Options o;
  o.seed = 3;
  o.time_limit = 60;
  o.threads = 1;
  const Synthesizer::Result one = Synthesizer(pb, o).Solve();
  ASSERT_TRUE(one.success()) << one.message;
  ASSERT_TRUE(one.statistics.decomposed);
  for (int threads : {2, 4}) {
    o.threads = threads;
    const Synthesizer::Result r = Synthesizer(pb, o).Solve();
    ASSERT_TRUE(r.success()) << threads << ": " << r.message;
    EXPECT_TRUE(r.statistics.decomposed);
    EXPECT_EQ(r.plan->loop_start, one.plan->loop_start) << threads;
    ASSERT_EQ(r.plan->steps(), one.plan->steps()) << threads;
    for (int t = 0; t < r.plan->steps(); ++t) ASSERT_EQ(r.plan->inputs[t], one.plan->inputs[t]) << threads << " " << t;
  }
}

TEST(DecompositionSolve, AGroupWithoutPlansProvesTheWholeInfeasible) {
  // Robot 2 must reach goal2 (x2 in [6, 7]) and stay in low2 (x2 in [0, 4]): its abstraction
  // is empty, a proof for the conjunction (decomposition.h). With two threads the two groups
  // are solved at once, and the proof of one stops the other (G F goal1 never ends by itself).
  for (const char* formula : {"F goal1 & G low2 & F goal2", "G F goal1 & G low2 & F goal2"})
    for (int threads : {1, 2}) {
      const Problem pb = SpecFromText(TwoRobots("{diagonal: [0.01, 0.02]}", formula,
                                                "{diagonal: [0.01, 0.001, 0.01, 0.001]}",
                                                "  low2: {box: {x2: [0, 4]}}\n"));
      Synthesizer::Options o;
      o.time_limit = 20;
      o.threads = threads;
      const Synthesizer::Result r = Synthesizer(pb, o).Solve();
      ASSERT_EQ(r.status, Synthesizer::Status::kInfeasible) << formula << ", " << threads << ": " << r.message;
      EXPECT_TRUE(r.statistics.decomposed);
      EXPECT_EQ(r.proof, "abstraction-empty");
      EXPECT_NE(r.proof_detail.find("group 2"), std::string::npos) << r.proof_detail;
    }
}

// Coupling repair: robot 1 reaches goal1 by step 20 and robot 2 (starting 1 ahead) goal2 by
// step 40, each plan verified alone; combined, robot 1 catches up with robot 2 (x2 - x1 < 0.5
// with its chance back-off), which `G behind` forbids. The repair keeps what held and requires
// `behind` where it failed: robot 2 goes ahead in time, and the plan verifies.
TEST(DecompositionCombine, ACouplingViolationIsRepairedOnTheCombinedTiming) {
  std::string text = TwoRobots("{diagonal: [0.01, 0.02]}", "F G goal1 & F G goal2 & G behind",
                               "{diagonal: [0.01, 0.001, 0.01, 0.001]}", "  behind: {h: [1, 0, -1, 0], a: -0.5}\n");
  text.replace(text.find("mean: [1, 0, 1, 0]"), 18, "mean: [1, 0, 2, 0]");
  const Problem pb = SpecFromText(text);
  const Decomposition d = DetectDecomposition(pb);
  ASSERT_EQ(d.groups(), 2);
  ASSERT_EQ(d.coupling(), 1);
  const std::vector<Problem> subs{GroupProblem(pb, d, 0), GroupProblem(pb, d, 1)};
  auto plan_to = [](const Problem& sub, double to, int steps) {
    Eigen::Vector2d target(to, 0.0);
    const auto u = MinimumNormSteering(sub.system.A, sub.system.B, sub.initial.mean, target, steps);
    Plan p;
    p.inputs = *u;
    p.inputs.push_back(Eigen::VectorXd::Zero(1));  // hover there
    p.loop_start = steps;
    return p;
  };
  const Plan p1 = plan_to(subs[0], 4.5, 20), p2 = plan_to(subs[1], 6.5, 40);
  ASSERT_TRUE(VerifyPlan(subs[0], p1).valid) << VerifyPlan(subs[0], p1).message;
  ASSERT_TRUE(VerifyPlan(subs[1], p2).valid) << VerifyPlan(subs[1], p2).message;
  std::string why;
  const std::optional<Plan> combined = CombinePlans(pb, d, subs, {p1, p2}, 100, nullptr, &why);
  ASSERT_TRUE(combined) << why;
  const VerifyResult before = VerifyPlan(pb, *combined);
  ASSERT_FALSE(before.valid);
  EXPECT_NE(before.message.find("behind"), std::string::npos) << before.message;
  ConvexStage::Options co;
  const std::optional<Plan> repaired = internal::RepairCoupling(pb, d, *combined, co, nullptr, &why);
  ASSERT_TRUE(repaired) << why;
  EXPECT_EQ(repaired->steps(), combined->steps());
  EXPECT_EQ(repaired->loop_start, combined->loop_start);
  const VerifyResult after = VerifyPlan(pb, *repaired);
  EXPECT_TRUE(after.valid) << after.message;
}

TEST(DecompositionSolve, CouplingViolationsFallBackToTheJointSolve) {
  // Each robot alone parks in its goal; `apart` (x1 - x2 < 3) holds along the combined plan,
  // which verifies. With `near` (x2 - x1 < 0.5) it cannot hold with both in their goals
  // (x2 - x1 >= 1): the combined plan fails, and the joint solve runs in the time left.
  const Problem pb = SpecFromText(TwoRobots("{diagonal: [0.01, 0.02]}", "F G goal1 & F G goal2 & G apart"));
  Synthesizer::Options o;
  o.seed = 1;
  o.time_limit = 20;
  o.threads = 1;
  const Synthesizer::Result r = Synthesizer(pb, o).Solve();
  ASSERT_TRUE(r.success()) << r.message;
  EXPECT_TRUE(r.statistics.decomposed);
  EXPECT_EQ(r.statistics.decomposition_groups, 2);
  EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid);

  const Problem near = SpecFromText(TwoRobots("{diagonal: [0.01, 0.02]}", "F G goal1 & F G goal2 & F G near",
                                              "{diagonal: [0.01, 0.001, 0.01, 0.001]}",
                                              "  near: {h: [-1, 0, 1, 0], a: 0.5}\n"));
  o.time_limit = 3;
  const Synthesizer::Result f = Synthesizer(near, o).Solve();
  EXPECT_FALSE(f.success());
  EXPECT_EQ(f.statistics.decomposition_groups, 2);
  EXPECT_FALSE(f.statistics.decomposed);
  EXPECT_NE(f.message.find("decomposition: the combined plan does not verify"), std::string::npos) << f.message;
}

// With threads, coupled robots race the joint solve (synthesis/solve_race.cc): the report is
// the first decisive answer of the two, and each side gives the plan it gives alone (the
// groups: the sequential decomposition's; the joint solve: the solve without decomposition
// at the joint solve's thread count, one of two).
TEST(DecompositionSolve, CoupledRobotsRaceTheJointSolveAndReportOneOfTheirPlans) {
  const Problem pb = SpecFromText(TwoRobots("{diagonal: [0.01, 0.02]}", "F G goal1 & F G goal2 & G apart"));
  Synthesizer::Options o;
  o.seed = 4;
  o.time_limit = 30;
  o.threads = 1;
  const Synthesizer::Result by_groups = Synthesizer(pb, o).Solve();
  ASSERT_TRUE(by_groups.success()) << by_groups.message;
  ASSERT_TRUE(by_groups.statistics.decomposed);
  o.decompose = false;
  const Synthesizer::Result jointly = Synthesizer(pb, o).Solve();
  ASSERT_TRUE(jointly.success()) << jointly.message;
  o.decompose = true;
  o.threads = 2;
  for (int run = 0; run < 3; ++run) {
    std::vector<std::string> lines;
    Synthesizer sy(pb, o);
    sy.set_progress([&](const Synthesizer::Iteration& it) { lines.push_back(it.path); });
    const Synthesizer::Result r = sy.Solve();
    ASSERT_TRUE(r.success()) << r.message;
    EXPECT_EQ(r.statistics.decomposition_groups, 2);
    const Plan& want = r.statistics.decomposed ? *by_groups.plan : *jointly.plan;
    EXPECT_EQ(r.plan->loop_start, want.loop_start) << r.statistics.decomposed;
    ASSERT_EQ(r.plan->steps(), want.steps()) << r.statistics.decomposed;
    for (int t = 0; t < r.plan->steps(); ++t) ASSERT_EQ(r.plan->inputs[t], want.inputs[t]) << t;
    // The winner's lines are there: the groups', or the joint solve's (named so).
    bool joint_line = false, group_line = false;
    for (const std::string& line : lines) {
      joint_line = joint_line || line.rfind("joint solve: ", 0) == 0;
      group_line = group_line || line.rfind("group ", 0) == 0;
    }
    EXPECT_TRUE(r.statistics.decomposed ? group_line : joint_line) << r.statistics.decomposed;
  }
}

// A decomposition without an answer leaves the joint solve to go on alone; an infeasible
// coupling is proved by the joint solve's own check (in the race there is no proof thread
// beside the groups).
TEST(DecompositionSolve, TheRaceGoesOnJointlyAndProvesACouplingInfeasible) {
  const Problem near = SpecFromText(TwoRobots("{diagonal: [0.01, 0.02]}", "F G goal1 & F G goal2 & F G near",
                                              "{diagonal: [0.01, 0.001, 0.01, 0.001]}",
                                              "  near: {h: [-1, 0, 1, 0], a: 0.5}\n"));
  Synthesizer::Options o;
  o.seed = 1;
  o.time_limit = 3;
  o.threads = 2;
  std::vector<std::string> lines;
  Synthesizer sy(near, o);
  sy.set_progress([&](const Synthesizer::Iteration& it) { lines.push_back(it.path + " | " + it.outcome); });
  const Synthesizer::Result f = sy.Solve();
  // Both robots in their goals are at least 1 apart: the joint solve's check proves it.
  EXPECT_EQ(f.status, Synthesizer::Status::kInfeasible) << f.message;
  EXPECT_EQ(f.statistics.decomposition_groups, 2);
  EXPECT_FALSE(f.statistics.decomposed);
  EXPECT_NE(f.message.find("decomposition: the combined plan does not verify"), std::string::npos) << f.message;
  bool goes_on = false;
  for (const std::string& line : lines) goes_on = goes_on || line.find("the joint solve goes on") != std::string::npos;
  EXPECT_TRUE(goes_on);

  // Robot 2 at least 8 ahead of robot 1 everywhere: false at the start (both at 1).
  const Problem far = SpecFromText(TwoRobots("{diagonal: [0.01, 0.02]}", "F goal1 & F goal2 & G far",
                                             "{diagonal: [0.01, 0.001, 0.01, 0.001]}",
                                             "  far: {h: [1, 0, -1, 0], a: -8}\n"));
  o.time_limit = 20;
  const Synthesizer::Result p = Synthesizer(far, o).Solve();
  ASSERT_EQ(p.status, Synthesizer::Status::kInfeasible) << p.message;
  EXPECT_FALSE(p.statistics.decomposed);
  EXPECT_EQ(p.statistics.decomposition_groups, 2);
}

}  // namespace
}  // namespace idprtl
