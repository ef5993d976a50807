// The anytime search (docs/anytime_search.md): the retry and restart schedule
// (src/synthesis/retry_schedule.h), soft blocks in the discrete layer, and a solve that uses its
// whole time limit instead of giving up when its first searches fail.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "idprtl/bmc.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"
#include "synthesis/retry_schedule.h"
#include "test_util.h"

namespace idprtl {
namespace {

using internal::Luby;
using internal::RetrySchedule;
using testing::SourcePath;
using testing::SpecFromText;

TEST(RetrySchedule, LubySequence) {
  const std::vector<long long> expected{1, 1, 2, 1, 1, 2, 4, 1, 1, 2, 1, 1, 2, 4, 8, 1};
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(Luby(static_cast<long long>(i) + 1), expected[i]) << i + 1;
  EXPECT_EQ(Luby((1LL << 20) - 1), 1LL << 19);
}

TEST(RetrySchedule, RestartsFollowLubyRunsOfTheUnit) {
  RetrySchedule s({/*first_round_searches=*/1000, /*restart_unit=*/2});
  // Runs of 2, 2, 4, 2, 2, 4, 8 searches: restarts before searches 3, 5, 9, 11, 13, 17.
  std::vector<int> restarts;
  for (int search = 1; search <= 24; ++search) {
    if (s.Next("p").restart) restarts.push_back(search);
    s.Failed("p");
  }
  EXPECT_EQ(restarts, (std::vector<int>{3, 5, 9, 11, 13, 17}));
  EXPECT_EQ(s.restarts(), 6);
  RetrySchedule never({10, 0});
  for (int search = 1; search <= 30; ++search) {
    EXPECT_FALSE(never.Next("p").restart);
    never.Failed("p");
  }
}

TEST(RetrySchedule, RoundsDoubleAndTheLeastTriedIsReleasedFirst) {
  RetrySchedule s({3, 0});
  auto fail_round = [&](const std::string& key) {
    int searches = 0;
    do {
      s.Next(key);
      ++searches;
    } while (!s.Failed(key));
    return searches;
  };
  EXPECT_EQ(fail_round("a"), 3);
  s.AddSoftBlock("a", 10);
  EXPECT_EQ(fail_round("b"), 3);
  s.AddSoftBlock("b", 11);
  s.AddSoftBlock("b", 12);  // a second block of the same search problem (another labelling)
  EXPECT_TRUE(s.soft_blocked("a"));
  // Equal effort: the one blocked first goes first.
  auto r = s.ReleaseLeastTried();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->key, "a");
  EXPECT_EQ(r->handles, std::vector<int>{10});
  EXPECT_EQ(r->round, 1);
  EXPECT_FALSE(s.soft_blocked("a"));
  EXPECT_EQ(fail_round("a"), 6);  // round 1: twice round 0
  s.AddSoftBlock("a", 13);
  // Now b has had 3 searches, a 9: b is next, with both its handles.
  r = s.ReleaseLeastTried();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->key, "b");
  EXPECT_EQ(r->handles, (std::vector<int>{11, 12}));
  EXPECT_EQ(s.least_round(), 1);  // only a is blocked, after its round 1
  EXPECT_EQ(fail_round("b"), 6);
  s.AddSoftBlock("b", 14);
  // Every soft block gets unbounded effort: alternate releases keep the totals within a round.
  for (int k = 0; k < 10; ++k) {
    r = s.ReleaseLeastTried();
    ASSERT_TRUE(r);
    fail_round(r->key);
    s.AddSoftBlock(r->key, 100 + k);
  }
  EXPECT_GE(s.failures("a"), 3 * 63);  // rounds 0..5 at least: 3 (2^6 - 1)
  EXPECT_GE(s.failures("b"), 3 * 63);
  EXPECT_EQ(s.retried(), 12);
}

// A 1-D single integrator on [0, 10] from x = 1 with targets a (left) and b (right).
Problem Line(const std::string& formula) {
  return SpecFromText(
      "name: line\nsystem:\n  A: [[1]]\n  B: [[1]]\n  C: [[1]]\n  disturbance: [[0.0001]]\n  noise: [[0.01]]\n"
      "  input_bounds: {lower: [-1], upper: [1]}\n  state_bounds: {lower: [0], upper: [10]}\n"
      "initial:\n  mean: [1]\n  covariance: [[0.0001]]\n"
      "predicates:\n  a: {box: {x0: [3, 4]}}\n  b: {box: {x0: [7, 8]}}\n"
      "formula: \"" + formula + "\"\n");
}

TEST(DiscretePlannerSoftBlocks, ASoftBlockExcludesUntilReleased) {
  const Problem pb = Line("F a | F b");
  DiscretePlanner::Options o;
  o.max_bound = 6;
  DiscretePlanner planner(pb, o);
  // Block every path softly, as prefixes up to the cell that holds a or b.
  std::vector<int> handles;
  std::set<std::vector<std::vector<int>>> seen;
  DiscretePlanner::Result r;
  for (int k = 0; k < 20; ++k) {
    r = planner.Next();
    if (!r.has_path()) break;
    seen.insert(r.path->required);
    handles.push_back(planner.BlockSoft(Counterexample::Prefix(*r.path, r.path->size() - 1)));
  }
  ASSERT_EQ(r.status, DiscretePlanner::Status::kExhausted) << r.message;
  EXPECT_TRUE(r.soft_blocks_involved);
  EXPECT_FALSE(r.no_path_at_any_bound);  // the soft blocks are no proof
  EXPECT_EQ(planner.soft_blocks(), static_cast<int>(handles.size()));
  ASSERT_GE(handles.size(), 2u);  // through a and through b
  // Released, a block's paths come back; the others stay excluded.
  planner.Release(handles[0]);
  planner.Release(handles[0]);  // (a second release is ignored)
  EXPECT_EQ(planner.soft_blocks(), static_cast<int>(handles.size()) - 1);
  r = planner.Next();
  ASSERT_TRUE(r.has_path()) << r.message;  // (exhausted before the release)
  // A hard block of the same path, then the release of everything: the hard block stays.
  planner.Block(Counterexample::Prefix(*r.path, r.path->size() - 1));
  for (int h : handles) planner.Release(h);
  EXPECT_EQ(planner.soft_blocks(), 0);
  const DiscretePlanner::Result again = planner.Next();
  ASSERT_TRUE(again.has_path()) << again.message;
  EXPECT_NE(again.path->required, r.path->required);
}

TEST(DiscretePlannerSoftBlocks, RaisingTheMaxBoundGoesOnAfterExhaustion) {
  // Visiting a then b then a again needs more cells than bound 2 allows.
  const Problem pb = Line("F (a & F (b & F a))");
  DiscretePlanner::Options o;
  o.max_bound = 2;
  o.initial_bound = 2;
  o.explicit_first_path = false;
  DiscretePlanner planner(pb, o);
  DiscretePlanner::Result r = planner.Next();
  ASSERT_EQ(r.status, DiscretePlanner::Status::kExhausted) << r.message;
  planner.RaiseMaxBound(1);  // never lowers it
  EXPECT_EQ(planner.max_bound(), 2);
  planner.RaiseMaxBound(12);
  EXPECT_EQ(planner.max_bound(), 12);
  r = planner.Next();
  ASSERT_TRUE(r.has_path()) << r.message;
  EXPECT_GT(r.bound, 2);
}

// The closed-loop quadrotor with one sample per cell and one search per round: the first
// searches fail on every path. The solve must go on (rounds twice as long, restarts) until it
// finds a plan or the time limit ends it; before the anytime schedule it ended `unknown`
// ("bound exhausted") after a fraction of its time.
TEST(SynthesizerAnytime, FailedSearchesAreRetriedNotTheEndOfTheSolve) {
  const Problem pb = LoadSpec(SourcePath("specs/quadrotor_inspection_both.yaml"));
  Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
  o.samples = 1;
  o.search_attempts = 1;
  o.max_bound = 8;
  // A bound, not a target (it solves in about 0.6 s): 4 s was too short on a machine loaded to
  // 10-20 by other builds, where no soft block had been retried by then.
  o.time_limit = 15;
  const Synthesizer::Result r = Synthesizer(pb, o).Solve();
  ASSERT_NE(r.status, Synthesizer::Status::kInfeasible) << r.message;
  if (r.success()) {
    ASSERT_TRUE(r.plan);
    EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid);
  } else {
    EXPECT_NE(r.message.find("time limit"), std::string::npos) << r.message;
    EXPECT_GE(r.statistics.total_seconds, 0.9 * o.time_limit) << r.message;
  }
  EXPECT_GT(r.statistics.retried_paths, 0) << r.message;
}

TEST(SynthesizerAnytime, SameSeedSamePlanWithRetriesAndRestarts) {
  const Problem pb = LoadSpec(SourcePath("specs/quadrotor_inspection_both.yaml"));
  Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
  o.samples = 3;
  o.search_attempts = 2;
  o.restart_unit = 1;
  o.max_bound = 8;
  o.time_limit = 60;
  const Synthesizer::Result a = Synthesizer(pb, o).Solve();
  const Synthesizer::Result b = Synthesizer(pb, o).Solve();
  ASSERT_TRUE(a.success()) << a.message;
  ASSERT_TRUE(b.success()) << b.message;
  EXPECT_EQ(a.statistics.iterations, b.statistics.iterations);
  EXPECT_EQ(a.statistics.restarts, b.statistics.restarts);
  EXPECT_EQ(a.statistics.retried_paths, b.statistics.retried_paths);
  ASSERT_EQ(a.plan->inputs.size(), b.plan->inputs.size());
  for (size_t k = 0; k < a.plan->inputs.size(); ++k) EXPECT_EQ(a.plan->inputs[k], b.plan->inputs[k]) << k;
}

// The active-perception regression (issue 22, item 4): on a detour to a beacon, BMC first
// proposes paths whose loop must stay in the target, where no loop holds. When each of them
// had 20 searches before the next path (2a5cf0f), every seed took 41-43 iterations to its
// plan; with the short first round and the retries they take 3-10 (seeds 1-5). Iterations, not
// time, are asserted (the same seed gives the same iterations; timings are benchmarks'
// business: benchmarks/anytime_cactus.py).
TEST(SynthesizerAnytime, ActivePerceptionDetourNeedsFewIterations) {
  const Problem pb = LoadSpec(SourcePath("tests/data/specs/anytime/beacon_detour_wall.yaml"));
  for (std::uint64_t seed : {1, 2, 3}) {
    Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
    o.seed = seed;
    o.time_limit = 300;
    o.threads = 1;
    const Synthesizer::Result r = Synthesizer(pb, o).Solve();
    ASSERT_TRUE(r.success()) << "seed " << seed << ": " << r.message;
    EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid) << seed;
    EXPECT_LE(r.statistics.iterations, 12) << "seed " << seed;
  }
}

// Options::max_iterations: a budget in searches, not seconds. The detour takes 3-10 searches on seeds 1-5, so 2 end it `unknown` with the
// reason and with 2 searches run; without the limit the same seed solves it; a negative limit
// is invalid.
TEST(SynthesizerAnytime, AnIterationLimitEndsTheSolveWithItsReason) {
  const Problem pb = LoadSpec(SourcePath("tests/data/specs/anytime/beacon_detour_wall.yaml"));
  Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
  o.seed = 1;
  o.time_limit = 300;
  o.threads = 1;
  const Synthesizer::Result free = Synthesizer(pb, o).Solve();
  ASSERT_TRUE(free.success()) << free.message;
  ASSERT_GT(free.statistics.iterations, 2);
  o.max_iterations = 2;
  const Synthesizer::Result r = Synthesizer(pb, o).Solve();
  EXPECT_EQ(r.status, Synthesizer::Status::kUnknown);
  EXPECT_EQ(r.message, "iteration limit of 2 reached");
  EXPECT_EQ(r.statistics.iterations, 2);
  o.max_iterations = -1;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("max_iterations"), std::string::npos) << error;
}

}  // namespace
}  // namespace idprtl
