// Plan files 1.1: feedback_gain and estimate_covariances round trip, closed-loop plans must
// carry the recomputed D, and malformed stated beliefs are bad input.
#include <gtest/gtest.h>

#include "idprtl/error.h"
#include "idprtl/plan.h"
#include "idprtl/plot.h"
#include "idprtl/spec.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::ClosedLoopDouble;
using testing::SpecErrorOf;


PlanFile Feasible(const Problem& pb) {
  PlanFile f;
  f.spec = pb.name;
  f.status = PlanStatus::kFeasible;
  Plan plan;
  for (int k = 0; k < 6; ++k) plan.inputs.push_back(Eigen::VectorXd::Constant(1, 0.3 - 0.1 * k));
  AttachEstimates(pb, &plan);
  f.plan = plan;
  return f;
}


TEST(PlanEstimates, FeedbackGainAndEstimateCovariancesRoundTripExactly) {
  Problem pb = ClosedLoopDouble();
  PlanFile f = Feasible(pb);
  PlanFile back = ParsePlanFile(PlanFileToJson(f), "p.json");
  ASSERT_TRUE(back.plan);
  ASSERT_TRUE(back.plan->feedback_gain);
  EXPECT_EQ(*back.plan->feedback_gain, *f.plan->feedback_gain);
  ASSERT_EQ(back.plan->estimates.size(), 7u);
  for (int k = 0; k <= 6; ++k) EXPECT_EQ(back.plan->estimates[k], f.plan->estimates[k]);
  EXPECT_EQ(SpecErrorOf([&] { CheckPlanFitsProblem(pb, *back.plan, "p.json"); }), "");
}

TEST(PlanEstimates, ClosedLoopPlanWithoutOrWithWrongDIsBadInput) {
  Problem pb = ClosedLoopDouble();
  PlanFile f = Feasible(pb);
  Plan no_d = *f.plan;
  no_d.estimates.clear();
  EXPECT_EQ(SpecErrorOf([&] { CheckPlanFitsProblem(pb, no_d, "p.json"); }),
            "p.json: plan.estimate_covariances: missing (the spec's execution.chance is "
            "closed_loop: the plan must carry D)");
  Plan wrong = *f.plan;
  wrong.estimates[3](0, 0) *= 1.001;
  EXPECT_EQ(SpecErrorOf([&] { CheckPlanFitsProblem(pb, wrong, "p.json"); })
                .rfind("p.json: plan.estimate_covariances[3]: differs from the D recomputed", 0),
            0u);
  Plan gain = *f.plan;
  (*gain.feedback_gain)(0, 0) += 0.01;
  EXPECT_EQ(SpecErrorOf([&] { CheckPlanFitsProblem(pb, gain, "p.json"); })
                .rfind("p.json: plan.feedback_gain: differs from the spec's LQR gain", 0),
            0u);
  // Under mlo they are informative only.
  Problem mlo = pb;
  mlo.execution.chance = ExecutionSettings::Chance::kMlo;
  EXPECT_EQ(SpecErrorOf([&] { CheckPlanFitsProblem(mlo, no_d, "p.json"); }), "");
}

TEST(PlanEstimates, MalformedStatedBeliefsAreBadInput) {
  Problem pb = ClosedLoopDouble();
  const std::string good = PlanFileToJson(Feasible(pb));
  auto with = [&](const std::string& key, const std::string& value) {
    // Replace the value of "key": [...] (up to the matching bracket) by `value`.
    const std::string tag = "\"" + key + "\": ";
    size_t a = good.find(tag) + tag.size(), depth = 0, b = a;
    for (; b < good.size(); ++b) {
      if (good[b] == '[') ++depth;
      if (good[b] == ']' && --depth == 0) break;
    }
    return good.substr(0, a) + value + good.substr(b + 1);
  };
  auto parse = [&](const std::string& text) {
    return SpecErrorOf([&] { ParsePlanFile(text, "p.json"); });
  };
  EXPECT_EQ(parse(with("means", "0")), "p.json: plan.means: expected a list of 7 rows (steps + 1)");
  EXPECT_EQ(parse(with("means", "true")), "p.json: plan.means: expected a list of 7 rows (steps + 1)");
  EXPECT_EQ(parse(with("means", "null")), "p.json: plan.means: expected a list of 7 rows (steps + 1)");
  EXPECT_EQ(parse(with("means", "[[0, 0]]")), "p.json: plan.means: expected 7 rows (steps + 1), got 1");
  EXPECT_EQ(parse(with("covariances", "[[[1, 0], [0, null]]]")),
            "p.json: plan.covariances: expected 7 matrices (steps + 1), got 1");
  {
    // A null inside the first covariance matrix.
    const size_t c = good.find("\"covariances\": [");
    const size_t first = good.find("[[", c) + 2;
    const size_t comma = good.find(',', first);
    std::string t = good.substr(0, first) + "null" + good.substr(comma);
    EXPECT_EQ(parse(t), "p.json: plan.covariances[0][0][0]: expected a number");
  }
  EXPECT_NE(parse(with("means", "NaN")), "");  // not JSON at all
  // Means emptied while covariances are stated.
  {
    std::string t = with("means", "[]");
    EXPECT_EQ(parse(t), "p.json: plan.means: expected 7 rows (steps + 1), got 0");
  }
  EXPECT_EQ(parse(good), "");
}

TEST(PlanEstimates, PlotDrawsAPrioriAndLighterMloEllipsesUnderClosedLoop) {
  Problem pb = ClosedLoopDouble();
  PlanFile f = Feasible(pb);
  PlotOptions opt;
  opt.ellipse_every = 1;
  const std::string closed = PlotSvg(pb, &*f.plan, opt);
  auto count = [](const std::string& s, const std::string& what) {
    size_t n = 0;
    for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count(closed, "<ellipse"), 2u * 7u);  // S + D and S at each of the 7 beliefs
  EXPECT_EQ(count(closed, "stroke-dasharray"), 7u);
  EXPECT_NE(closed.find("a-priori covariance S + D"), std::string::npos);
  Problem mlo = pb;
  mlo.execution.chance = ExecutionSettings::Chance::kMlo;
  const std::string plain = PlotSvg(mlo, &*f.plan, opt);
  EXPECT_EQ(count(plain, "<ellipse"), 7u);
  EXPECT_EQ(count(plain, "stroke-dasharray"), 0u);
}

}  // namespace
}  // namespace idprtl
