// `simulate` on a closed-loop plan with constant noise: every certified (atom, position) pair
// holds in execution with probability 1 - eps or more, within its 95% interval.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "idprtl/simulate.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::SourcePath;

TEST(SimulateClosedLoop, EveryCertifiedPairHoldsWithItsChanceUnderConstantNoise) {
  Problem pb = LoadSpec(SourcePath("tests/data/specs/closed_loop_2d.yaml"));
  ASSERT_TRUE(pb.execution.closed_loop());
  Synthesizer::Options so = Synthesizer::Options::FromProblem(pb);
  so.seed = 0;
  Synthesizer synthesizer(pb, so);
  Synthesizer::Result r = synthesizer.Solve();
  ASSERT_EQ(r.status, Synthesizer::Status::kFeasible) << r.message;
  ASSERT_TRUE(VerifyPlan(pb, *r.plan).valid);
  SimulateOptions opt;
  opt.runs = 20000;
  opt.threads = 4;
  opt.worst_positions = 1000000;  // every required pair
  opt.sample_paths = 0;
  SimulationResult s = Simulate(pb, *r.plan, opt);
  EXPECT_TRUE(s.certified_controller);
  ASSERT_GT(s.worst.size(), 100u);
  for (const PositionFigures& p : s.worst)
    EXPECT_GE(p.on_true.high, p.target)
        << p.literal << " at step " << p.step << " lap " << p.lap << ": " << p.on_true.fraction();
  // The acceptance figures over every pair agree with the pairs themselves.
  int below = 0;
  double worst = 1.0;
  for (const PositionFigures& p : s.worst) {
    if (p.on_true.fraction() < p.target - 3.0 * std::sqrt(p.target * (1 - p.target) / opt.runs)) ++below;
    worst = std::min(worst, p.on_true.fraction());
  }
  EXPECT_EQ(s.worst.size(), s.required.size());
  EXPECT_EQ(s.pairs_below_3se, below);
  EXPECT_EQ(s.pairs_below_090, 0);
  EXPECT_DOUBLE_EQ(s.worst_pair_fraction, worst);
  EXPECT_LE(s.pairs_below_3se, static_cast<int>(s.required.size() / 100));
  // The same plan flown by another controller is said to be one.
  opt.runs = 10;
  opt.state_weight = 5.0;
  SimulationResult other = Simulate(pb, *r.plan, opt);
  EXPECT_FALSE(other.certified_controller);
  EXPECT_EQ(other.controller_note,
            "LQR with the command-line weights: a different controller than the one certified");
}

// Under state-dependent noise S + D assumes W at the nominal means. The diagnostic execution
// that draws the noise (and runs the filter) with W at the nominal mean and does not saturate
// the inputs is the model S + D describes exactly: every certified pair holds at 1 - eps.
TEST(SimulateClosedLoop, DiagnosticExecutionWithNominalNoiseIsTheCertifiedModel) {
  Problem pb = LoadSpec(SourcePath("tests/data/specs/closed_loop_2d_beacon.yaml"));
  ASSERT_TRUE(pb.system.noise.state_dependent());
  Synthesizer::Options so = Synthesizer::Options::FromProblem(pb);
  so.seed = 0;
  so.convex_stage = false;
  Synthesizer synthesizer(pb, so);
  Synthesizer::Result r = synthesizer.Solve();
  ASSERT_EQ(r.status, Synthesizer::Status::kFeasible) << r.message;
  SimulateOptions opt;
  opt.runs = 10000;
  opt.threads = 4;
  opt.worst_positions = 1000000;
  opt.sample_paths = 0;
  opt.saturate = false;
  opt.noise_at_nominal = true;
  SimulationResult s = Simulate(pb, *r.plan, opt);
  EXPECT_EQ(s.diagnostic_note,
            "diagnostic run, not the real execution: executed inputs not projected onto the input "
            "bounds; measurement noise and filter with W at the nominal mean");
  ASSERT_GT(s.worst.size(), 100u);
  for (const PositionFigures& p : s.worst)
    EXPECT_GE(p.on_true.high, p.target)
        << p.literal << " at step " << p.step << " lap " << p.lap << ": " << p.on_true.fraction();
  // The real execution says nothing of a diagnostic.
  opt.runs = 10;
  opt.saturate = true;
  opt.noise_at_nominal = false;
  EXPECT_TRUE(Simulate(pb, *r.plan, opt).diagnostic_note.empty());
}

}  // namespace
}  // namespace idprtl
