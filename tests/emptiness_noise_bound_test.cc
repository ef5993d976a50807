// The proven lower bound on state-dependent measurement noise (covariance_bound.cc): interval
// evaluation of the noise expressions (abstraction/interval_expr.h) must contain every value
// muParser computes in the box, and the bound it gives must prove an impossible target.
#include <gtest/gtest.h>
#include <muParser.h>

#include <cmath>
#include <cstring>
#include <random>
#include <sstream>

#include "abstraction/interval_expr.h"
#include "idprtl/emptiness.h"
#include "idprtl/plan.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"
#include "test_util.h"

namespace idprtl {
namespace {

using internal::Interval;
using internal::IntervalExpression;
using testing::SpecFromText;

// muParser's value at (x, y), NaN if it cannot parse.
struct MuParser {
  double x = 0, y = 0;
  mu::Parser p;
  bool ok = false;
  // literal: without muParser's optimizer (which rewrites a*x + b forms and folds constants,
  // changing signed zeros and NaNs), to compare the parse trees exactly.
  explicit MuParser(const std::string& text, bool literal = false) {
    if (literal) p.EnableOptimizer(false);
    p.DefineVar("x", &x);
    p.DefineVar("y", &y);
    try {
      p.SetExpr(text);
      p.Eval();
      ok = p.GetNumResults() == 1;
    } catch (const mu::Parser::exception_type&) {
      ok = false;
    }
  }
  double At(double a, double b) {
    x = a, y = b;
    return p.Eval();
  }
};

bool Contains(const Interval& i, double v) {
  if (std::isnan(v)) return i.nan;
  return i.lo <= v && v <= i.hi;
}

// Checks the interval over [x0, x1] x [y0, y1] against muParser at corners, the centre and
// random points (with muParser's optimizer, as the noise model runs it), and the evaluator's
// own point values against muParser's literal evaluation.
void CheckAgainstMuParser(const std::string& text, double x0, double x1, double y0, double y1, std::mt19937_64& rng,
                          int* points) {
  MuParser mp(text), lit(text, true);
  ASSERT_TRUE(mp.ok && lit.ok) << text;
  std::string why;
  const auto e = IntervalExpression::Parse(text, {"x", "y"}, &why);
  ASSERT_TRUE(e) << text << ": " << why;
  const Interval box_value = e->Evaluate({{x0, x1, false}, {y0, y1, false}});
  std::uniform_real_distribution<double> ux(x0, x1), uy(y0, y1);
  std::vector<std::pair<double, double>> pts = {{x0, y0}, {x0, y1}, {x1, y0}, {x1, y1}, {0.5 * (x0 + x1), 0.5 * (y0 + y1)}};
  for (int i = 0; i < 40; ++i) pts.push_back({ux(rng), uy(rng)});
  for (auto [a, b] : pts) {
    const double v = mp.At(a, b), l = lit.At(a, b);
    const double mine = e->EvaluatePoint({a, b});
    // The same tree: the same values as muParser's literal evaluation (to rounding: its log2
    // and log10 are not the C library's).
    if (std::isnan(l)) EXPECT_TRUE(std::isnan(mine)) << text << " at " << a << ", " << b;
    else if (std::isinf(l)) EXPECT_EQ(mine, l) << text << " at " << a << ", " << b;
    else EXPECT_NEAR(mine, l, 1e-13 * (1 + std::abs(l))) << text << " at " << a << ", " << b;
    EXPECT_TRUE(Contains(box_value, v)) << text << " over [" << x0 << ", " << x1 << "] x [" << y0 << ", " << y1
                                        << "]: [" << box_value.lo << ", " << box_value.hi << "] nan " << box_value.nan
                                        << " misses " << v << " at " << a << ", " << b;
    ++*points;
  }
  // The batch evaluations (the expected noise's quadrature) give the recursive ones' doubles,
  // bit for bit, the branch ones with the branch taken at the box's centre.
  std::vector<double> flat, values(pts.size()), branch(pts.size()), work;
  for (auto [a, b] : pts) flat.push_back(a), flat.push_back(b);
  const std::vector<double> ref = {0.5 * (x0 + x1), 0.5 * (y0 + y1)};
  std::vector<int> choices;
  e->BranchChoices(ref, &choices);
  auto same = [](double u, double v) { return (std::isnan(u) && std::isnan(v)) || std::memcmp(&u, &v, sizeof u) == 0; };
  e->EvaluatePoints(flat.data(), 2, static_cast<int>(pts.size()), values.data(), &work);
  for (size_t j = 0; j < pts.size(); ++j) {
    const double at = e->EvaluatePoint({pts[j].first, pts[j].second});
    EXPECT_TRUE(same(values[j], at)) << text << " at point " << j << ": " << values[j] << " vs " << at;
  }
  e->EvaluateWithBranchPoints(flat.data(), 2, static_cast<int>(pts.size()), choices, values.data(), branch.data(),
                              &work);
  for (size_t j = 0; j < pts.size(); ++j) {
    const std::vector<double> x = {pts[j].first, pts[j].second};
    double v = 0, b = 0;
    e->EvaluateWithBranch(x, choices, &v, &b);
    EXPECT_TRUE(same(values[j], v)) << text << " at point " << j;
    EXPECT_TRUE(same(branch[j], b)) << text << " at point " << j << ": " << branch[j] << " vs " << b;
    EXPECT_TRUE(same(branch[j], e->EvaluateOnBranch(x, ref))) << text << " at point " << j;
  }
}

TEST(NoiseBound, IntervalsContainMuParsersValuesOnHandWrittenExpressions) {
  std::mt19937_64 rng(1);
  int points = 0;
  const std::vector<std::string> exprs = {
      "0.1 + x^2", "min(0.25, (x-5)^4 + (y-3)^4 + 0.0025)", "-x^2 + 3", "2^-x^2", "x^-2", "(x-1)^3 * y",
      "sqrt(abs(x)) + exp(-y)", "log(1 + x^2) / (2 + y^2)", "ln(2 + x) - log10(3 + y) * log2(4 + x^2)",
      "max(0.01, sqrt(x))", "min(1, sqrt(x))", "min(sqrt(x), 1)", "sum(x, y, 1) / avg(2, 3 + y^2)",
      "x^0.5 + y^1.5", "x / y", "(x + y)^y", "2^3^x", "-x^-y", "x*-y", "1e-3 + .5*x - 5.*y", "1.5E+2 * x",
      "0.25", "abs(x - y) * exp(x) - x", "x^y", "1/(x - 0.5)"};
  const std::vector<std::array<double, 4>> boxes = {
      {-2, 2, -1, 3}, {0, 5, 0, 5}, {0.1, 0.2, 0.3, 0.4}, {-3, -1, 1, 2}, {0.5, 0.5, -1, 1}, {-10, 10, -10, 10}};
  for (const std::string& t : exprs)
    for (const auto& b : boxes) CheckAgainstMuParser(t, b[0], b[1], b[2], b[3], rng, &points);
  EXPECT_GT(points, 6000);
}

// Random expressions over the grammar (precedence left to the parsers: parentheses only
// sometimes), random boxes; every value muParser computes must lie in the interval.
std::string RandomExpr(std::mt19937_64& rng, int depth) {
  auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
  static const char* kNums[] = {"0.5", "2", "1e-3", "3.25", "1", "0", "10", "0.1"};
  if (depth == 0 || pick(4) == 0) {
    switch (pick(3)) {
      case 0: return "x";
      case 1: return "y";
      default: return kNums[pick(8)];
    }
  }
  const std::string a = RandomExpr(rng, depth - 1), b = RandomExpr(rng, depth - 1);
  auto paren = [&](const std::string& s) { return pick(2) ? "(" + s + ")" : s; };
  switch (pick(12)) {
    case 0: return paren(a) + " + " + paren(b);
    case 1: return paren(a) + "-" + paren(b);
    case 2: return paren(a) + "*" + paren(b);
    case 3: return paren(a) + " / " + paren(b);
    case 4: return "(" + a + ")^" + (pick(2) ? std::string(kNums[pick(8)]) : std::to_string(pick(5) - 2));
    case 5: return "-" + paren(a);
    case 6: return std::string(pick(2) ? "min(" : "max(") + a + ", " + b + (pick(2) ? ", " + RandomExpr(rng, 0) : "") + ")";
    case 7: return "abs(" + a + ")";
    case 8: return "sqrt(" + a + ")";
    case 9: return std::string(pick(2) ? "exp(" : "log(") + a + ")";
    case 10: return std::string(pick(2) ? "sum(" : "avg(") + a + ", " + b + ")";
    default: return "(" + a + ")^(" + b + ")";
  }
}

TEST(NoiseBound, IntervalsContainMuParsersValuesOnRandomExpressions) {
  std::mt19937_64 rng(7);
  int points = 0, tested = 0;
  std::uniform_real_distribution<double> c(-4, 4), w(0, 3);
  for (int i = 0; i < 2000; ++i) {
    const std::string t = RandomExpr(rng, 1 + i % 4);
    if (!MuParser(t).ok) continue;
    const double x0 = c(rng), y0 = c(rng);
    CheckAgainstMuParser(t, x0, x0 + w(rng), y0, y0 + w(rng), rng, &points);
    if (HasFatalFailure() || HasFailure()) break;
    ++tested;
  }
  EXPECT_GT(tested, 1500);
}

TEST(NoiseBound, UnsupportedExpressionsGiveNoBound) {
  for (const std::string t : {"0.1 + sin(x)", "x > 1 ? 1 : 2", "_pi * x", "0.1 + tanh(x)", "z + 1"}) {
    std::string why;
    EXPECT_FALSE(IntervalExpression::Parse(t, {"x", "y"}, &why)) << t;
    EXPECT_FALSE(why.empty()) << t;
  }
}

// A 2-D single integrator on [0, 5]^2 with state-dependent sensing.
std::string Spec(const std::string& noise, const std::string& target) {
  std::ostringstream s;
  s << "name: t\nsystem:\n  states: [px, py]\n  A: [[1, 0], [0, 1]]\n  B: [[1, 0], [0, 1]]\n  C: [[1, 0], [0, 1]]\n"
    << "  disturbance: {diagonal: [0.0001, 0.0001]}\n  noise: {diagonal: [\"" << noise << "\", \"" << noise << "\"]}\n"
    << "  input_bounds: {lower: [-1, -1], upper: [1, 1]}\n"
    << "  state_bounds: {lower: [0, 0], upper: [5, 5]}\n"
    << "initial:\n  mean: [1, 1]\n  covariance: {diagonal: [1, 1]}\n"
    << "predicates:\n  target: {box: {px: [" << target << "], py: [" << target << "]}}\nformula: \"F target\"\n";
  return s.str();
}

TEST(NoiseBound, LowerBoundOfTheNoiseIsProvenAndTight) {
  std::string how;
  // The bound of 0.25 + 0.1 (px - 2.5)^2 over [0, 5] is 0.25 (at px = 2.5).
  const Problem pb = SpecFromText(Spec("0.25 + 0.1*(px-2.5)^2", "3, 3.2"));
  const auto lb = NoiseLowerBound(pb, &how);
  ASSERT_TRUE(lb) << how;
  EXPECT_NE(how.find("interval evaluation"), std::string::npos) << how;
  for (int i = 0; i < 2; ++i) {
    EXPECT_LE((*lb)(i), 0.25);
    EXPECT_GT((*lb)(i), 0.25 * (1 - 1e-12));
  }
  // Two coordinates: 0.2 + (px - py)^2 >= 0.2.
  const Problem two = SpecFromText(Spec("0.2 + (px - py)^2", "3, 3.2"));
  const auto l2 = NoiseLowerBound(two, &how);
  ASSERT_TRUE(l2) << how;
  EXPECT_LE((*l2)(0), 0.2);
  EXPECT_GT((*l2)(0), 0.2 * (1 - 1e-12));
  // Unbounded workspace: 0.1 + px^2 is still >= 0.1.
  // (Specs have a finite workspace; the bound does not need one.)
  Problem open = SpecFromText(Spec("0.1 + px^2", "3, 3.2"));
  open.state_bounds.lower.setConstant(-INFINITY);
  open.state_bounds.upper.setConstant(INFINITY);
  const auto l3 = NoiseLowerBound(open, &how);
  ASSERT_TRUE(l3) << how;
  EXPECT_LE((*l3)(0), 0.1);
  EXPECT_GT((*l3)(0), 0.1 * (1 - 1e-12));
  // No positive bound, or a function it does not bound: none (and no tightening).
  EXPECT_FALSE(NoiseLowerBound(SpecFromText(Spec("0.01 + px - 1", "3, 3.2")), &how));
  EXPECT_NE(how.find("no positive lower bound"), std::string::npos) << how;
  EXPECT_FALSE(NoiseLowerBound(SpecFromText(Spec("0.3 + 0.1*sin(px)", "3, 3.2")), &how));
  EXPECT_NE(how.find("sin"), std::string::npos) << how;
  const CovarianceLowerBound none = ComputeCovarianceLowerBound(SpecFromText(Spec("0.3 + 0.1*sin(px)", "3, 3.2")));
  for (double v : none.all) EXPECT_EQ(v, 0.0);
}

// The bound holds for plans measuring where the noise is smallest and elsewhere.
TEST(NoiseBound, CovarianceBoundHoldsForPlansWithStateDependentNoise) {
  const Problem pb = SpecFromText(Spec("0.25 + 0.1*(px-2.5)^2 + 0.05*py", "3, 3.2"));
  const CovarianceLowerBound b = ComputeCovarianceLowerBound(pb);
  ASSERT_FALSE(b.at.empty()) << b.how;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::VectorXd> inputs;
    Eigen::Vector2d m(1, 1);
    for (int k = 0; k < 40; ++k) {
      Eigen::Vector2d step(u(rng), u(rng));
      if (trial == 0) step = (Eigen::Vector2d(2.5, 0) - m).cwiseMax(-1).cwiseMin(1);  // to the best place
      step = ((m + step).cwiseMax(0).cwiseMin(5) - m).eval();
      m += step;
      inputs.push_back(step);
    }
    const std::vector<Belief> beliefs = SimulatePlan(pb, inputs);
    for (int k = 1; k <= 40; ++k)
      for (size_t i = 0; i < pb.atoms.size(); ++i) {
        const Eigen::VectorXd& h = pb.atoms[i].h;
        const double sd = std::sqrt(h.dot(beliefs[k].covariance * h));
        const double bound = k <= static_cast<int>(b.at.size()) ? b.at[k - 1][i] : b.rest[i];
        EXPECT_LE(bound, sd) << "trial " << trial << " step " << k;
        EXPECT_LE(b.all[i], sd);
      }
  }
}

// An impossible target under state-dependent sensing (variance >= 0.25 everywhere): proved.
TEST(NoiseBound, StateDependentTightTargetIsProvedInfeasible) {
  const Problem pb = SpecFromText(Spec("0.25 + 0.1*(px-2.5)^2", "3, 3.2"));
  const EmptinessResult r = CheckEmptiness(pb);
  ASSERT_EQ(r.status, EmptinessResult::Status::kEmpty) << r.message;
  EXPECT_EQ(r.proof, "covariance-lower-bound");
  EXPECT_NE(r.proof_detail.find("state-dependent noise: W >= diag(0.25"), std::string::npos) << r.proof_detail;
  EXPECT_NE(r.proof_detail.find("`target` holds at no belief"), std::string::npos) << r.proof_detail;
  const Synthesizer::Result s = Synthesizer(pb, Synthesizer::Options::FromProblem(pb)).Solve();
  EXPECT_EQ(s.status, Synthesizer::Status::kInfeasible) << s.message;
  EXPECT_EQ(s.proof, "covariance-lower-bound");

  // Where the sensing is good near the target, the same target is feasible: no proof.
  const Problem good = SpecFromText(Spec("0.0004 + 0.1*(px-3.1)^2", "3, 3.2"));
  EXPECT_EQ(CheckEmptiness(good).status, EmptinessResult::Status::kNonEmpty);
  const Synthesizer::Result g = Synthesizer(good, Synthesizer::Options::FromProblem(good)).Solve();
  ASSERT_EQ(g.status, Synthesizer::Status::kFeasible) << g.message;
  EXPECT_TRUE(VerifyPlan(good, *g.plan).valid);
}

}  // namespace
}  // namespace idprtl
