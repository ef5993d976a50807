// The execution controller (control.h): the LQR gain of the DARE, stabilizability, the
// closed-loop covariance recursion D against a direct Monte Carlo of the closed loop, the
// chance covariance and the input back-off, and the lap unrolling.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <thread>

#include "idprtl/belief.h"
#include "idprtl/control.h"
#include "idprtl/plan.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::ClosedLoopDouble;

TEST(SolveLqr, ScalarIntegratorGainIsMinusOneOverTheGoldenRatio) {
  // P = 1 + P - P^2 / (1 + P) gives P^2 = P + 1, P = phi; F = -P / (1 + P) = -1 / phi.
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(1, 1);
  std::optional<LqrController> c = SolveLqr(I, I, I, I);
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->gain(0, 0), -2.0 / (1.0 + std::sqrt(5.0)), 1e-12);
  EXPECT_NEAR(c->riccati(0, 0), (1.0 + std::sqrt(5.0)) / 2.0, 1e-12);
  EXPECT_NEAR(c->closed_loop(0, 0), 1.0 - 2.0 / (1.0 + std::sqrt(5.0)), 1e-12);
}

TEST(SolveLqr, UncontrollableUnstableSystemHasNoGain) {
  EXPECT_FALSE(SolveLqr(Eigen::MatrixXd::Constant(1, 1, 2.0), Eigen::MatrixXd::Zero(1, 1),
                        Eigen::MatrixXd::Identity(1, 1), Eigen::MatrixXd::Identity(1, 1))
                   .has_value());
  std::string why;
  EXPECT_FALSE(IsStabilizable(Eigen::MatrixXd::Constant(1, 1, 2.0), Eigen::MatrixXd::Zero(1, 1), &why));
  EXPECT_EQ(why,
            "(A, B) is not stabilizable: the mode of A with eigenvalue 2 (|lambda| >= 1) cannot be "
            "moved by the inputs");
}

TEST(SolveLqr, ZeroStateWeightOnAMarginalModeHasNoStabilizingSolution) {
  // A = B = 1, Q = 0: P = 0 solves the DARE, but F = 0 leaves A + B F = 1 (not stable).
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(1, 1);
  EXPECT_FALSE(SolveLqr(I, I, Eigen::MatrixXd::Zero(1, 1), I).has_value());
  EXPECT_TRUE(IsStabilizable(I, I));
}

TEST(SolveLqr, UncontrollableStableModeIsStabilizable) {
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 1, 0, 0, 0.5;
  B << 1, 0;
  EXPECT_TRUE(IsStabilizable(A, B));
  std::optional<LqrController> c =
      SolveLqr(A, B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1));
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->gain(0, 1), 0.0, 1e-12);
}


TEST(ChanceModel, EstimateCovariancesMatchADirectMonteCarloOfTheClosedLoop) {
  Problem pb = ClosedLoopDouble();
  const ChanceModel chance(pb);
  ASSERT_TRUE(chance.closed_loop());
  const int H = 12, n = 2;
  std::vector<Eigen::VectorXd> inputs;
  for (int k = 0; k < H; ++k) inputs.push_back(Eigen::VectorXd::Constant(1, k < 6 ? 0.5 : -0.5));
  const std::vector<Belief> b = SimulatePlan(pb, inputs);
  const std::vector<Eigen::MatrixXd> D = chance.EstimateCovariances(b);
  ASSERT_EQ(D.size(), b.size());
  EXPECT_EQ(D[0].norm(), 0.0);
  // Kalman gains of the plan (constant noise: the executed filter's gains are these).
  const LinearSystem& s = pb.system;
  const Eigen::MatrixXd W = s.noise.Evaluate(b[0].mean);
  std::vector<Eigen::MatrixXd> gains;
  for (int k = 0; k < H; ++k) {
    const Eigen::MatrixXd G = s.A * b[k].covariance * s.A.transpose() + s.disturbance;
    gains.push_back(G * s.C.transpose() * (s.C * G * s.C.transpose() + W).inverse());
  }
  const Eigen::MatrixXd F = chance.gain();
  // 20,000 runs in 4 threads, each run from its own seed; sums of the deviations' products.
  const int runs = 20000, threads = 4;
  std::vector<std::vector<Eigen::MatrixXd>> est(threads), tru(threads);
  auto work = [&](int t) {
    est[t].assign(H + 1, Eigen::MatrixXd::Zero(n, n));
    tru[t].assign(H + 1, Eigen::MatrixXd::Zero(n, n));
    const Eigen::MatrixXd L0 = pb.initial.covariance.llt().matrixL();
    const Eigen::MatrixXd LR = s.disturbance.llt().matrixL();
    const double sv = std::sqrt(W(0, 0));
    for (int r = t; r < runs; r += threads) {
      std::mt19937_64 rng(1000003ull * r + 17);
      std::normal_distribution<double> N01;
      Eigen::VectorXd z(n);
      for (int i = 0; i < n; ++i) z(i) = N01(rng);
      Eigen::VectorXd x = b[0].mean + L0 * z, mhat = b[0].mean;
      for (int k = 0;; ++k) {
        const Eigen::VectorXd e = mhat - b[k].mean, d = x - b[k].mean;
        est[t][k] += e * e.transpose();
        tru[t][k] += d * d.transpose();
        if (k == H) break;
        const Eigen::VectorXd u = inputs[k] + F * e;
        for (int i = 0; i < n; ++i) z(i) = N01(rng);
        x = s.A * x + s.B * u + LR * z;
        const double y = (s.C * x)(0) + sv * N01(rng);
        const Eigen::VectorXd pred = s.A * mhat + s.B * u;
        mhat = pred + gains[k] * (y - (s.C * pred)(0));
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(work, t);
  for (auto& th : pool) th.join();
  for (int k = 1; k <= H; ++k) {
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, n), T = Eigen::MatrixXd::Zero(n, n);
    for (int t = 0; t < threads; ++t) E += est[t][k], T += tru[t][k];
    E /= runs;
    T /= runs;
    const Eigen::MatrixXd predicted_true = b[k].covariance + D[k];
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        // Standard error of a sample covariance entry of a Gaussian: sqrt((s_ii s_jj + s_ij^2) / N).
        const double se_D = std::sqrt((D[k](i, i) * D[k](j, j) + D[k](i, j) * D[k](i, j)) / runs);
        const double se_T = std::sqrt((predicted_true(i, i) * predicted_true(j, j) +
                                       predicted_true(i, j) * predicted_true(i, j)) / runs);
        EXPECT_NEAR(E(i, j), D[k](i, j), 4.5 * se_D) << "D, step " << k << " entry " << i << j;
        EXPECT_NEAR(T(i, j), predicted_true(i, j), 4.5 * se_T)
            << "S + D, step " << k << " entry " << i << j;
      }
  }
  // D is not negligible here: the closed-loop spread exceeds the MLO one.
  EXPECT_GT(D[H](0, 0), 0.2 * b[H].covariance(0, 0));
}

TEST(ChanceModel, MloEvaluatesOnSAndClosedLoopOnSPlusD) {
  Problem pb = ClosedLoopDouble();
  Eigen::MatrixXd S = Eigen::MatrixXd::Identity(2, 2), D = 0.5 * Eigen::MatrixXd::Identity(2, 2);
  EXPECT_TRUE(ChanceModel(pb).Covariance(S, D).isApprox(1.5 * S));
  pb.execution.chance = ExecutionSettings::Chance::kMlo;
  EXPECT_TRUE(ChanceModel(pb).Covariance(S, D).isApprox(S));
}

TEST(ChanceModel, InputBackoffIsTheQuantileOfTheFeedbackSpread) {
  Problem pb = ClosedLoopDouble();
  const ChanceModel chance(pb);
  const Eigen::MatrixXd D = (Eigen::MatrixXd(2, 2) << 0.04, 0.01, 0.01, 0.09).finished();
  const double sd = std::sqrt((chance.gain() * D * chance.gain().transpose())(0, 0));
  const double q = ChanceQuantile(0.05);
  const Eigen::VectorXd backoff = chance.InputBackoff(D);
  ASSERT_EQ(backoff.size(), 2);
  EXPECT_NEAR(backoff(0), q * sd, 1e-12);
  EXPECT_NEAR(backoff(1), q * sd, 1e-12);
  const Eigen::VectorXd inside = Eigen::VectorXd::Constant(1, 2.0 - q * sd - 1e-6);
  const Eigen::VectorXd outside = Eigen::VectorXd::Constant(1, 2.0 - q * sd + 1e-6);
  EXPECT_TRUE(chance.InputsHold(inside, D));
  int row = -1;
  double violation = 0;
  EXPECT_FALSE(chance.InputsHold(outside, D, &row, &violation));
  EXPECT_EQ(row, 0);
  EXPECT_NEAR(violation, 1e-6, 1e-9);
}

// EstimateStep works on workspaces; its output may be one of its inputs (the convex stage
// steps D in place) and gives the same matrix.
TEST(ChanceModel, EstimateStepInPlaceEqualsOutOfPlace) {
  Problem pb = ClosedLoopDouble();
  const ChanceModel chance(pb);
  const Eigen::MatrixXd D = (Eigen::MatrixXd(2, 2) << 0.04, 0.01, 0.01, 0.09).finished();
  const Eigen::MatrixXd S = (Eigen::MatrixXd(2, 2) << 0.2, 0.03, 0.03, 0.1).finished();
  const Eigen::MatrixXd S2 = (Eigen::MatrixXd(2, 2) << 0.15, 0.02, 0.02, 0.08).finished();
  Eigen::MatrixXd out;
  chance.EstimateStep(D, S, S2, &out);
  const Eigen::MatrixXd M = chance.closed_loop_matrix();
  const Eigen::MatrixXd expected = M * D * M.transpose() + pb.system.A * S * pb.system.A.transpose() +
                                   pb.system.disturbance - S2;
  EXPECT_TRUE(out.isApprox(0.5 * (expected + expected.transpose()), 1e-14));
  Eigen::MatrixXd in_place = D;
  chance.EstimateStep(in_place, S, S2, &in_place);
  EXPECT_EQ(in_place, out);
  Eigen::MatrixXd s_in_place = S;
  chance.EstimateStep(D, s_in_place, S2, &s_in_place);
  EXPECT_EQ(s_in_place, out);
}

TEST(LapStartsNoLessCertain, IsThePsdOrder) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(2, 2), b = 0.5 * a;
  EXPECT_TRUE(LapStartsNoLessCertain(a, b));
  EXPECT_FALSE(LapStartsNoLessCertain(b, a));
  Eigen::MatrixXd c(2, 2);
  c << 1.2, 0, 0, 0.4;  // neither order
  EXPECT_FALSE(LapStartsNoLessCertain(a, c));
}

}  // namespace
}  // namespace idprtl
