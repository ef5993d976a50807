// How the expected-noise recursion takes E[W(x)] (src/control/noise_margin.cc, quadrature.cc;
// docs/closed_loop.md, "How E[W] is taken"): exact on polynomials, within 1% of a dense
// reference on a capped steep field where a fixed Gauss-Hermite rule moves by far more than
// 1% between 3 and 21 points, and the rules themselves.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "abstraction/interval_expr.h"
#include "control/noise_margin.h"
#include "control/quadrature.h"
#include "idprtl/control.h"
#include "idprtl/spec.h"

namespace idprtl {
namespace {

// The issue-24 capped channel on a 1-D double integrator: a range sensor that is very good
// within 5 cm of px = 5 and capped at the GPS variance 0.25 elsewhere.
const char* kCapped = R"yaml(
name: capped
system:
  states: [px, vx]
  inputs: [ax]
  A: [[1, 0.25], [0, 1]]
  B: [[0.03125], [0.25]]
  C: [[1, 0]]
  disturbance: {diagonal: [0.0004, 0.0025]}
  noise: {diagonal: ["min(0.25, 0.0004 + 100 * (px - 5)^2)"]}
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [-10, -5], upper: [10, 5]}
initial:
  mean: [5, 0]
  covariance: {diagonal: [0.05, 0.01]}
eps: 0.05
predicates:
  target: {box: {px: [4.8, 5.2]}}
formula: "F target"
execution: {state_weight: 10, input_weight: 1, chance: closed_loop, noise: expected}
)yaml";

double Capped(double px) { return std::min(0.25, 0.0004 + 100 * (px - 5) * (px - 5)); }

// E[Capped(x)], x ~ N(m, v), by Simpson's rule on z in [-10, 10] (h = 1e-4: far below 1e-4
// relative error across the kink).
double Reference(double m, double v) {
  const int steps = 200000;
  const double h = 20.0 / steps, sd = std::sqrt(v);
  double sum = 0;
  for (int i = 0; i <= steps; ++i) {
    const double z = -10 + i * h;
    const double f = Capped(m + sd * z) * std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI);
    sum += f * (i == 0 || i == steps ? 1 : (i % 2 ? 4 : 2));
  }
  return sum * h / 3;
}

double Relative(double a, double b) { return std::abs(a - b) / std::max(std::abs(a), std::abs(b)); }

TEST(ExpectedNoise, CappedSteepFieldIsWithinOnePercentOfADenseReference) {
  const Problem pb = ParseSpec(kCapped, "capped.yaml");
  const internal::NoiseMargin margin(pb, ChanceModel(pb), true);
  ASSERT_TRUE(margin.active());
  double worst_adaptive = 0, worst_fixed = 0;
  for (double m : {4.9, 4.95, 5.0, 5.02, 5.05, 5.1, 5.2, 5.3}) {
    for (double sd : {0.01, 0.02, 0.05, 0.1, 0.2, 0.24, 0.3}) {
      Eigen::Vector2d mean(m, 0.0);
      Eigen::Matrix2d P;
      P << sd * sd, 0.3 * sd * 0.1, 0.3 * sd * 0.1, 0.01;
      const double ref = std::max(Reference(m, sd * sd), Capped(m));
      Eigen::MatrixXd W, W3, W21;
      margin.ExpectedNoise(mean, P, &W);
      margin.ExpectedNoiseGaussHermite(mean, P, 3, &W3);
      margin.ExpectedNoiseGaussHermite(mean, P, 21, &W21);
      EXPECT_LE(Relative(W(0, 0), ref), 0.01) << "m " << m << " sd " << sd << ": " << W(0, 0) << " vs " << ref;
      worst_adaptive = std::max(worst_adaptive, Relative(W(0, 0), ref));
      worst_fixed = std::max(worst_fixed, Relative(W3(0, 0), W21(0, 0)));
    }
  }
  // The fixed rules are what the recursion must not depend on: 3 and 21 points differ by far
  // more than 1% here (the first versions used 3).
  EXPECT_GT(worst_fixed, 0.2);
  EXPECT_LT(worst_adaptive, 0.01);
  EXPECT_GT(margin.counts().halton, 0);
}

// The recursion along a hover at the kink, against the same recursion with the dense E[W].
TEST(ExpectedNoise, CappedHoverSpreadDoesNotDependOnTheQuadrature) {
  const Problem pb = ParseSpec(kCapped, "capped.yaml");
  const ChanceModel chance(pb);
  const internal::NoiseMargin margin(pb, chance, true);
  std::vector<Belief> hover(41, pb.initial);
  const std::vector<Eigen::MatrixXd> sigma = margin.Along(hover);
  const Eigen::MatrixXd A = pb.system.A, C = pb.system.C, R = pb.system.disturbance;
  const Eigen::MatrixXd M = chance.closed_loop_matrix();
  // ref: the dense E[W]; gh3: the 3-point rule (what the first versions computed).
  for (int rule = 0; rule < 2; ++rule) {
    Eigen::MatrixXd S = pb.initial.covariance, D = Eigen::MatrixXd::Zero(2, 2);
    double worst = 0;
    for (size_t k = 1; k < hover.size(); ++k) {
      const Eigen::MatrixXd G = A * S * A.transpose() + R, T = M * D * M.transpose();
      const Eigen::MatrixXd P = T + G;
      Eigen::MatrixXd w(1, 1);
      if (rule == 0) {
        w(0, 0) = std::max(Reference(5.0, P(0, 0)), Capped(5.0));
      } else {
        margin.ExpectedNoiseGaussHermite(hover[k].mean, P, 3, &w);
      }
      const Eigen::MatrixXd CG = C * G;
      const Eigen::MatrixXd corr = CG.transpose() * (CG * C.transpose() + w).inverse() * CG;
      S = G - corr;
      D = T + corr;
      const double spread = std::sqrt(S(0, 0) + D(0, 0));
      worst = std::max(worst, Relative(spread, std::sqrt(margin.State(sigma[k])(0, 0))));
    }
    if (rule == 0) EXPECT_LT(worst, 0.01);  // the recursion's spread is the dense one's
    if (rule == 1) EXPECT_GT(worst, 0.05);  // and the 3-point rule's is not
  }
}

// Two variables: the repository's closed-loop quadrotor, whose camera field is capped,
// min(0.25, 0.5 ((py-5)^2 + (pz-3.4)^2)^2 + 0.0004), against Simpson's rule on a fine grid.
TEST(ExpectedNoise, QuadrotorCappedFieldInTwoVariablesIsCloseToAFineGrid) {
  const Problem pb = LoadSpec(std::string(IDPRTL_SOURCE_DIR) + "/specs/quadrotor_inspection_closed_loop.yaml");
  const internal::NoiseMargin margin(pb, ChanceModel(pb), true);
  auto field = [](double y, double z) {
    const double r2 = (y - 5) * (y - 5) + (z - 3.4) * (z - 3.4);
    return std::min(0.25, 0.5 * r2 * r2 + 0.0004);
  };
  int above = 0, total = 0;
  double worst = 0;
  for (double dy = -1.2; dy <= 1.21; dy += 0.4)
    for (double dz = -1.2; dz <= 1.21; dz += 0.4)
      for (double sd : {0.03, 0.07, 0.15, 0.3}) {
        Eigen::VectorXd m(6);
        m << 2, 5 + dy, 3.4 + dz, 0, 0, 0;
        const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(6, 6) * sd * sd;
        Eigen::MatrixXd W;
        margin.ExpectedNoise(m, P, &W);
        const int N = 400;
        const double L = 8, h = 2 * L / N;
        double sum = 0;
        for (int i = 0; i <= N; ++i)
          for (int j = 0; j <= N; ++j) {
            const double a = -L + i * h, b = -L + j * h;
            const double w = (i == 0 || i == N ? 1 : (i % 2 ? 4 : 2)) * (j == 0 || j == N ? 1 : (j % 2 ? 4 : 2));
            sum += w * field(m(1) + sd * a, m(2) + sd * b) * std::exp(-0.5 * (a * a + b * b)) / (2 * M_PI);
          }
        const double ref = std::max(sum * h * h / 9, field(m(1), m(2)));
        const double rel = Relative(W(0, 0), ref);
        worst = std::max(worst, rel);
        above += rel > 0.01;
        ++total;
        EXPECT_LT(rel, 0.025) << "dy " << dy << " dz " << dz << " sd " << sd << ": " << W(0, 0) << " vs " << ref;
        EXPECT_EQ(W(0, 0), W(1, 1));  // the same expression, the same points
      }
  EXPECT_LE(above, total / 20) << "worst " << worst;
}

// ExpectedNoise keeps its results per instance: the same used variables' mean and covariance
// give the stored bits, which are the rule's own (a fresh instance takes the rule again and
// gets the same bits); inputs that differ there in one bit are taken afresh.
TEST(ExpectedNoise, KeptResultsAreTheRulesOwn) {
  const Problem pb = LoadSpec(std::string(IDPRTL_SOURCE_DIR) + "/specs/quadrotor_inspection_closed_loop.yaml");
  const internal::NoiseMargin kept(pb, ChanceModel(pb), true);
  int taken = 0;
  for (double dy : {-0.9, -0.3, 0.0, 0.4})
    for (double sd : {0.05, 0.2}) {
      Eigen::VectorXd m(6);
      m << 2, 5 + dy, 3.3, 0.1, 0, 0;
      const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(6, 6) * sd * sd;
      Eigen::MatrixXd first, again, fresh, other_unused, nudged;
      kept.ExpectedNoise(m, P, &first);
      ++taken;
      kept.ExpectedNoise(m, P, &again);
      const internal::NoiseMargin once(pb, ChanceModel(pb), true);
      once.ExpectedNoise(m, P, &fresh);
      EXPECT_EQ(0, std::memcmp(first.data(), again.data(), sizeof(double) * first.size()));
      EXPECT_EQ(0, std::memcmp(first.data(), fresh.data(), sizeof(double) * first.size()));
      // px and the velocities are not in the noise expressions: the same result, from the store.
      Eigen::VectorXd m2 = m;
      m2(0) += 1.0, m2(3) = -0.4;
      Eigen::MatrixXd P2 = P;
      P2(0, 0) *= 3, P2(3, 3) *= 2;
      kept.ExpectedNoise(m2, P2, &other_unused);
      EXPECT_EQ(0, std::memcmp(first.data(), other_unused.data(), sizeof(double) * first.size()));
      // One bit of py's variance: taken afresh, as a fresh instance takes it.
      Eigen::MatrixXd P3 = P;
      P3(1, 1) = std::nextafter(P3(1, 1), 1.0);
      kept.ExpectedNoise(m, P3, &nudged);
      ++taken;
      Eigen::MatrixXd nudged_fresh;
      internal::NoiseMargin(pb, ChanceModel(pb), true).ExpectedNoise(m, P3, &nudged_fresh);
      EXPECT_EQ(0, std::memcmp(nudged.data(), nudged_fresh.data(), sizeof(double) * nudged.size()));
    }
  EXPECT_EQ(kept.counts().calls, taken);
  EXPECT_EQ(kept.counts().reused, 16);
}

TEST(ExpectedNoise, PolynomialsStayExact) {
  std::string text = kCapped;
  const std::string field = "[\"min(0.25, 0.0004 + 100 * (px - 5)^2)\"]";
  const std::string quartic = "[\"0.001 + 4 * ((px - 5)^2 + vx^2)^2\"]";
  const std::string octic = "[\"0.001 + ((px - 5)^2 + 0.5 * vx^2)^4\"]";
  for (const std::string& poly : {quartic, octic}) {
    std::string t = text;
    t.replace(t.find(field), field.size(), poly);
    const Problem pb = ParseSpec(t, "poly.yaml");
    const internal::NoiseMargin margin(pb, ChanceModel(pb), true);
    Eigen::Vector2d mean(5.1, 0.2);
    Eigen::Matrix2d P;
    P << 0.04, 0.01, 0.01, 0.03;
    Eigen::MatrixXd W, W3, W33;
    margin.ExpectedNoise(mean, P, &W);
    margin.ExpectedNoiseGaussHermite(mean, P, 3, &W3);
    margin.ExpectedNoiseGaussHermite(mean, P, 33, &W33);  // exact to degree 65
    EXPECT_NEAR(W(0, 0), W33(0, 0), 1e-12 * W33(0, 0)) << poly;
    if (poly == quartic) EXPECT_EQ(W(0, 0), W3(0, 0));  // the first versions' rule, bit for bit
    if (poly == octic) EXPECT_GT(Relative(W3(0, 0), W33(0, 0)), 0.01);  // 3 points are not enough
    EXPECT_EQ(margin.counts().exact, 1) << poly;
    EXPECT_EQ(margin.counts().halton, 0) << poly;
  }
}

TEST(ExpectedNoise, SmoothFieldsRaiseTheOrderUntilTwoAgree) {
  std::string text = kCapped;
  const std::string field = "[\"min(0.25, 0.0004 + 100 * (px - 5)^2)\"]";
  text.replace(text.find(field), field.size(), "[\"0.001 + 0.01 * exp(3 * (px - 5))\"]");
  const Problem pb = ParseSpec(text, "exp.yaml");
  const internal::NoiseMargin margin(pb, ChanceModel(pb), true);
  Eigen::Vector2d mean(5.2, 0);
  Eigen::Matrix2d P = Eigen::Vector2d(0.09, 0.01).asDiagonal();
  Eigen::MatrixXd W;
  margin.ExpectedNoise(mean, P, &W);
  const double exact = 0.001 + 0.01 * std::exp(3 * 0.2 + 4.5 * 0.09);  // E exp(aX) = exp(a m + a^2 v / 2)
  EXPECT_LT(Relative(W(0, 0), exact), 0.01);
  EXPECT_EQ(margin.counts().raised, 1);
  EXPECT_EQ(margin.counts().halton, 0);
}

TEST(ExpressionShape, TellsKinksAndDegreesOverABox) {
  using internal::Interval;
  using internal::IntervalExpression;
  const std::vector<std::string> vars = {"x", "y"};
  auto shape = [&](const std::string& e, double lo, double hi) {
    const auto parsed = IntervalExpression::Parse(e, vars);
    EXPECT_TRUE(parsed.has_value()) << e;
    return parsed->ShapeOver({Interval{lo, hi}, Interval{1.0, 1.0}});
  };
  EXPECT_FALSE(shape("min(0.25, 0.0004 + 100 * (x - 5)^2)", 4.8, 5.2).smooth);
  EXPECT_EQ(shape("min(0.25, 0.0004 + 100 * (x - 5)^2)", 4.99, 5.01).degree, 2);
  EXPECT_EQ(shape("min(0.25, 0.0004 + 100 * (x - 5)^2)", 6, 7).degree, 0);  // the cap
  EXPECT_FALSE(shape("abs(x - 1) + 1", 0, 2).smooth);
  EXPECT_EQ(shape("abs(x - 1) + 1", 2, 3).degree, 1);
  EXPECT_EQ(shape("((x - 1)^2 + y^2)^2 * y", 0, 2).degree, 4);  // y is fixed over the box
  EXPECT_EQ(shape("x^3 * x / 2", 0, 2).degree, 4);
  EXPECT_EQ(shape("exp(x) + 1", 0, 2).degree, -1);
  EXPECT_TRUE(shape("exp(x) + 1", 0, 2).smooth);
  EXPECT_FALSE(shape("sqrt(x)", -1, 2).smooth);
  EXPECT_FALSE(shape("1 / x", -1, 2).smooth);
  EXPECT_EQ(shape("1 / (x + 5)", -1, 2).degree, -1);
}

TEST(Quadrature, GaussHermiteRulesIntegrateTheirDegree) {
  for (int q : {3, 5, 9, 17, 21, 33, 65}) {
    const internal::HermiteRule& rule = internal::GaussHermite(q);
    // E z^(2j) = (2j - 1)!! for 2j <= 2q - 1 (up to 2j = 20, where doubles still hold it).
    double dfact = 1;
    for (int j = 0; 2 * j <= std::min(2 * q - 1, 20); ++j) {
      if (j > 0) dfact *= 2 * j - 1;
      double m = 0, odd = 0;
      for (int i = 0; i < q; ++i) {
        m += rule.weights[i] * std::pow(rule.nodes[i], 2 * j);
        odd += rule.weights[i] * std::pow(rule.nodes[i], 2 * j + 1);
      }
      EXPECT_NEAR(m, dfact, 1e-9 * dfact) << q << " " << 2 * j;
      EXPECT_NEAR(odd, 0, 1e-9 * dfact) << q;
    }
  }
  EXPECT_EQ(internal::ExactGaussHermiteOrder(5), 3);
  EXPECT_EQ(internal::ExactGaussHermiteOrder(8), 5);
  EXPECT_EQ(internal::ExactGaussHermiteOrder(129), 65);
  EXPECT_EQ(internal::ExactGaussHermiteOrder(130), 0);
}

TEST(Quadrature, InverseNormalCdfInvertsTheCdf) {
  for (double p : {1e-12, 1e-6, 0.001, 0.02, 0.0243, 0.1, 0.5, 0.7, 0.975, 0.99999}) {
    const double x = internal::InverseNormalCdf(p);
    EXPECT_NEAR(0.5 * std::erfc(-x / std::sqrt(2.0)), p, 1e-13 * std::max(p, 1e-3)) << p;
  }
}

}  // namespace
}  // namespace idprtl
