// The statistical certificate (issue 24; include/idprtl/certificate.h): the executed filter of
// `simulate` against a direct Monte Carlo of the contract's filter, the Clopper-Pearson bounds,
// the CEGIS loop on a plan of the code before the check, the plan file's keys, the flags.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "idprtl/certificate.h"
#include "idprtl/error.h"
#include "idprtl/plan.h"
#include "idprtl/simulate.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::RunCli;
using testing::SourcePath;
using testing::SpecErrorOf;

// --- Item 1: simulate flies the filter of spec-format.md "The executed filter". -------------

// A 1-D double integrator with a steep position channel, closed-loop chances on the nominal
// noise; the plan accelerates toward x = 2 and stops there.
const char* kSteepDouble = R"(
name: steep-double
system:
  A: [[1, 0.2], [0, 1]]
  B: [[0.02], [0.2]]
  C: [[1, 0]]
  disturbance: {diagonal: [0.0004, 0.0025]}
  noise: {diagonal: ["0.0004 + 0.5 * (x0 - 1.5)^2"]}
  input_bounds: {lower: [-3], upper: [3]}
  state_bounds: {lower: [-10, -5], upper: [10, 5]}
initial: {mean: [0, 0], covariance: {diagonal: [0.1, 0.01]}}
predicates:
  goal: {box: {x0: [1, 3]}}
formula: "F goal"
execution: {state_weight: 5, input_weight: 1, chance: closed_loop}
)";

// A direct Monte Carlo of the executed filter written apart from the engine (its own random
// numbers): the true state, the measurement noise at the true state, the Kalman gain with W at
// the filter's own prediction, u = u_nom + F (mhat - m), clipped to the input box.
std::vector<std::vector<double>> DirectFlights(const Problem& pb, const Plan& plan, int runs) {
  std::mt19937_64 gen(987654321);
  std::normal_distribution<double> z;
  const LinearSystem& s = pb.system;
  const Eigen::MatrixXd F = *pb.execution.gain;
  const Eigen::MatrixXd L0 = pb.initial.covariance.llt().matrixL();
  const Eigen::MatrixXd LR = s.disturbance.llt().matrixL();
  const int n = s.n(), H = plan.steps();
  std::vector<std::vector<double>> x_at(H + 1);
  Eigen::MatrixXd W(1, 1);
  for (int r = 0; r < runs; ++r) {
    Eigen::VectorXd e0(n), w(n);
    for (int i = 0; i < n; ++i) e0(i) = z(gen);
    Eigen::VectorXd x = pb.initial.mean + L0 * e0, mh = pb.initial.mean;
    Eigen::MatrixXd P = pb.initial.covariance;
    x_at[0].push_back(x(0));
    for (int k = 0; k < H; ++k) {
      Eigen::VectorXd u = plan.inputs[k] + F * (mh - plan.beliefs[k].mean);
      u = u.cwiseMax(pb.input_bounds.lower).cwiseMin(pb.input_bounds.upper);
      for (int i = 0; i < n; ++i) w(i) = z(gen);
      x = s.A * x + s.B * u + LR * w;
      s.noise.Evaluate(x, &W);
      const double y = (s.C * x)(0) + std::sqrt(W(0, 0)) * z(gen);
      const Eigen::VectorXd mp = s.A * mh + s.B * u;
      const Eigen::MatrixXd Pp = s.A * P * s.A.transpose() + s.disturbance;
      s.noise.Evaluate(mp, &W);  // W at the filter's own prediction
      const Eigen::MatrixXd K = Pp * s.C.transpose() / ((s.C * Pp * s.C.transpose())(0, 0) + W(0, 0));
      mh = mp + K * (y - (s.C * mp)(0));
      const Eigen::MatrixXd IKC = Eigen::MatrixXd::Identity(n, n) - K * s.C;
      P = IKC * Pp * IKC.transpose() + K * W * K.transpose();
      x_at[k + 1].push_back(x(0));
    }
  }
  return x_at;
}

TEST(ExecutedFilter, SimulateAgreesWithADirectMonteCarloOfTheContractsFilter) {
  Problem pb = testing::SpecFromText(kSteepDouble);
  Plan plan;
  for (int k = 0; k < 40; ++k) plan.inputs.push_back(Eigen::VectorXd::Constant(1, k < 10 ? 1.0 : k < 20 ? -1.0 : 0.0));
  plan.beliefs = SimulatePlan(pb, plan.inputs);
  AttachEstimates(pb, &plan);
  const int runs = 4000;
  SimulateOptions so;
  so.runs = runs;
  so.seed = 5;
  so.threads = 2;
  so.sample_paths = runs;
  const SimulationResult sim = Simulate(pb, plan, so);
  ASSERT_EQ(static_cast<int>(sim.sample_paths.size()), runs);
  const auto direct = DirectFlights(pb, plan, runs);
  for (int k : {5, 10, 20, 30, 40}) {
    double m1 = 0, v1 = 0, m2 = 0, v2 = 0;
    for (int r = 0; r < runs; ++r) m1 += sim.sample_paths[r][k](0), m2 += direct[k][r];
    m1 /= runs, m2 /= runs;
    for (int r = 0; r < runs; ++r)
      v1 += std::pow(sim.sample_paths[r][k](0) - m1, 2), v2 += std::pow(direct[k][r] - m2, 2);
    v1 /= runs - 1, v2 /= runs - 1;
    // Two independent samples: the means within 5 standard errors of their difference, the
    // variances within 5 of theirs (sd of a sample variance ~ v sqrt(2 / runs), heavier tails
    // allowed for by a factor 2).
    const double se_mean = std::sqrt((v1 + v2) / runs);
    EXPECT_NEAR(m1, m2, 5 * se_mean) << "position " << k;
    EXPECT_NEAR(v1 / v2, 1.0, 5 * 2 * std::sqrt(2.0 * 2.0 / runs)) << "position " << k;
  }
}

// --- The Clopper-Pearson bounds. --------------------------------------------------------------

double BinomialCdf(long long k, long long n, double p) {
  double s = 0;
  for (long long i = 0; i <= k; ++i)
    s += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) + i * std::log(p) +
                  (n - i) * std::log1p(-p));
  return s;
}

TEST(ClopperPearson, BoundsSolveTheirBinomialEquations) {
  EXPECT_EQ(ClopperPearsonUpper(2000, 2000, 1e-3), 1.0);
  EXPECT_EQ(ClopperPearsonLower(0, 2000, 1e-3), 0.0);
  for (long long k : {1850LL, 1890LL, 1900LL, 1990LL}) {
    const double up = ClopperPearsonUpper(k, 2000, 1e-3), lo = ClopperPearsonLower(k, 2000, 1e-3);
    EXPECT_NEAR(BinomialCdf(k, 2000, up), 1e-3, 1e-6) << k;          // P(X <= k; up) = beta
    EXPECT_NEAR(1.0 - BinomialCdf(k - 1, 2000, lo), 1e-3, 1e-6) << k;  // P(X >= k; lo) = beta
    EXPECT_LT(lo, k / 2000.0);
    EXPECT_GT(up, k / 2000.0);
  }
  // 1870 of 2000 (0.935) cannot be called below 0.95 at 99.9%; 1850 (0.925) can.
  EXPECT_GE(ClopperPearsonUpper(1870, 2000, 1e-3), 0.95);
  EXPECT_LT(ClopperPearsonUpper(1850, 2000, 1e-3), 0.95);
}

// --- Item 2: the loop, on a plan of the code before the check. --------------------------------

struct Solved {
  Synthesizer::Result result;
  std::vector<std::vector<std::string>> cells;
};

Solved SolveSpec(const Problem& pb, bool check, std::uint64_t seed) {
  Synthesizer::Options o;
  o.seed = seed;
  o.time_limit = 60;
  o.threads = 2;
  o.statistical_check = check;
  Synthesizer synth(pb, o);
  Solved s{synth.Solve(), {}};
  if (s.result.path)
    for (const auto& cell : s.result.path->required) s.cells.push_back(CellNames(pb, cell));
  return s;
}

TEST(StatisticalCertificate, AFailingReliedPairOfTodaysPlanIsACounterexampleAndTheLoopReturnsAPlanThatPasses) {
  const Problem pb = LoadSpec(SourcePath("tests/data/specs/certificate_steep_range_wide.yaml"));
  ASSERT_TRUE(StatisticalCheckApplies(pb));
  // The code before the check (the check off): the verifier accepts a plan that fails when flown.
  const Solved before = SolveSpec(pb, false, 5);
  ASSERT_TRUE(before.result.success()) << before.result.message;
  EXPECT_FALSE(before.result.certificate);
  const StatisticalCheck flown = RunStatisticalCheck(pb, *before.result.plan, before.cells, 2000, 5, 1e-3);
  ASSERT_FALSE(flown.passed()) << "the plan without the check was expected to fail a relied pair";
  EXPECT_LT(flown.failing[0].upper_bound, flown.failing[0].target);
  // With the check: the failing pair tightens its atom, and the plan returned passes.
  const Solved after = SolveSpec(pb, true, 5);
  ASSERT_TRUE(after.result.success()) << after.result.message;
  ASSERT_TRUE(after.result.certificate);
  const StatisticalCertificateRecord& c = *after.result.certificate;
  EXPECT_GE(c.rounds, 2);
  EXPECT_FALSE(c.tightened.empty());
  EXPECT_EQ(c.runs, 2000);
  EXPECT_EQ(c.seed, 5u);
  const StatisticalCheck again = RunStatisticalCheck(pb, *after.result.plan, after.cells, 2000, 5, 1e-3);
  EXPECT_TRUE(again.passed());
  EXPECT_EQ(again.record.worst_successes, c.worst_successes);
  EXPECT_GE(c.worst_pair_lower_bound, 0.0);
  EXPECT_NE(after.result.BriefReport().find("flown task success"), std::string::npos);
  // The flights' time is named in the statistics (two rounds' checks), not left in "other".
  const Synthesizer::Statistics& st = after.result.statistics;
  EXPECT_GT(st.certificate_seconds, 0.0);
  EXPECT_EQ(before.result.statistics.certificate_seconds, 0.0);
  EXPECT_NEAR(st.StageSeconds() + st.other_seconds, st.total_seconds, 1e-6 * st.total_seconds);
  EXPECT_GE(st.StageSeconds(), st.certificate_seconds + st.search_seconds);

  // The plan file: the keys round-trip, and verify accepts them (a re-run from their seed).
  const std::string dir = testing::TempDir(), plan_path = dir + "/plan.json";
  const PlanFile pf = after.result.ToPlanFile(pb);
  WritePlanFile(pf, plan_path);
  const PlanFile back = ReadPlanFile(plan_path);
  ASSERT_TRUE(back.certificate);
  EXPECT_EQ(back.certificate->all_laps.successes, c.all_laps.successes);
  EXPECT_DOUBLE_EQ(back.stats.certificate_seconds, st.certificate_seconds);
  EXPECT_EQ(SpecErrorOf([&] { CheckStatisticalCertificate(pb, back, plan_path); }), "");
  const std::string spec = SourcePath("tests/data/specs/certificate_steep_range_wide.yaml");
  EXPECT_EQ(RunCli("verify " + spec + " " + plan_path).exit_code, 0);

  // Malformed keys and keys that do not match a re-run: bad input, exit 2, one line.
  const nlohmann::json good = nlohmann::json::parse(PlanFileToJson(pf));
  auto with = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = good;
    edit(j["statistical_certificate"]);
    return j.dump();
  };
  struct Bad {
    std::string key;
    std::function<void(nlohmann::json&)> edit;
  };
  const std::vector<Bad> malformed = {
      {"statistical_certificate.runs", [](nlohmann::json& c) { c["runs"] = 99; }},
      {"statistical_certificate.runs", [](nlohmann::json& c) { c["runs"] = "2000"; }},
      {"statistical_certificate.beta", [](nlohmann::json& c) { c["beta"] = 0.5; }},
      {"statistical_certificate.seed", [](nlohmann::json& c) { c["seed"] = -1; }},
      {"statistical_certificate.worst_pair", [](nlohmann::json& c) { c.erase("worst_pair"); }},
      {"statistical_certificate.worst_pair_lower_bound", [](nlohmann::json& c) { c["worst_pair_lower_bound"] = 1.5; }},
      {"statistical_certificate.task_success.one_lap.successes",
       [](nlohmann::json& c) { c["task_success"]["one_lap"]["successes"] = 2001; }},
      {"statistical_certificate.task_success.all_laps.ci95", [](nlohmann::json& c) { c["task_success"]["all_laps"]["ci95"] = {0.5}; }},
      {"statistical_certificate.tightened[0].eps", [](nlohmann::json& c) { c["tightened"] = {{{"atom", "x"}, {"eps", 2}}}; }},
  };
  for (const Bad& b : malformed) {
    const std::string msg = SpecErrorOf([&] { ParsePlanFile(with(b.edit), "p.json"); });
    EXPECT_NE(msg.find("p.json: " + b.key), std::string::npos) << msg;
  }
  const std::vector<Bad> mismatched = {
      {"statistical_certificate.task_success.one_lap",
       [](nlohmann::json& c) { c["task_success"]["one_lap"]["successes"] = c["task_success"]["one_lap"]["successes"].get<int>() + 1; }},
      {"statistical_certificate", [](nlohmann::json& c) { c["seed"] = 2; }},
  };
  for (const Bad& b : mismatched) {
    const PlanFile edited = ParsePlanFile(with(b.edit), "p.json");
    const std::string msg = SpecErrorOf([&] { CheckStatisticalCertificate(pb, edited, "p.json"); });
    EXPECT_NE(msg.find("p.json: statistical_certificate"), std::string::npos) << msg;
  }
  // At the command line: verify, plot and simulate say bad input (exit 2) in one line.
  {
    std::ofstream(dir + "/bad.json") << with([](nlohmann::json& c) { c["worst_pair"]["successes"] = 0; });
    for (const std::string cmd : {"verify " + spec + " " + dir + "/bad.json",
                                  "plot " + spec + " " + dir + "/bad.json -o " + dir + "/p.svg",
                                  "simulate " + spec + " " + dir + "/bad.json --runs 100 --quiet"}) {
      const auto r = RunCli(cmd);
      EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.out << r.err;
      EXPECT_NE(r.err.find("statistical_certificate.worst_pair"), std::string::npos) << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    std::ofstream(dir + "/bad2.json") << with([](nlohmann::json& c) { c["beta"] = "x"; });
    EXPECT_EQ(RunCli("verify " + spec + " " + dir + "/bad2.json").exit_code, 2);
  }
}

TEST(StatisticalCertificate, NeverRunsForConstantNoiseOrMlo) {
  const Problem pb = testing::ClosedLoopDouble();  // closed_loop, constant noise
  EXPECT_FALSE(StatisticalCheckApplies(pb));
  Synthesizer::Options o;
  o.seed = 0;
  o.threads = 1;
  Synthesizer synth(pb, o);
  const Synthesizer::Result r = synth.Solve();
  ASSERT_TRUE(r.success()) << r.message;
  EXPECT_FALSE(r.certificate);
  EXPECT_EQ(r.BriefReport().find("flown"), std::string::npos);
  const Problem mlo = LoadSpec(SourcePath("specs/quadrotor_inspection.yaml"));
  EXPECT_FALSE(StatisticalCheckApplies(mlo));
}

// --- The flags. --------------------------------------------------------------------------------

TEST(StatisticalCertificateCli, BadFlagValuesAreOneLineAndExitTwo) {
  const std::string spec = SourcePath("tests/data/specs/certificate_steep_range_wide.yaml");
  for (const std::string bad : {"--statistical-runs 99", "--statistical-runs 1000001", "--statistical-runs abc",
                                "--statistical-runs 2.5", "--statistical-beta 0", "--statistical-beta 0.5",
                                "--statistical-beta -0.1", "--statistical-beta nan", "--statistical-beta abc"}) {
    const auto r = RunCli("solve " + spec + " --quiet --time-limit 5 " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << bad << "\n" << r.err;
    EXPECT_NE(r.err.find(bad.substr(0, bad.find_first_of(" ="))), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace idprtl
