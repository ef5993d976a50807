// Spec loader: every malformed spec in specs/invalid/ is rejected with the message its first
// line announces (library and CLI), and valid specs load into the right Problem.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "idprtl/belief.h"
#include "idprtl/error.h"
#include "idprtl/spec.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::RunCli;
using testing::SourcePath;
using testing::SpecFromText;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The message a spec file in specs/invalid/ must produce, from its first line
// `# expect: MESSAGE` (the what() without the leading `PATH: `).
std::string ExpectedMessage(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  const std::string prefix = "# expect: ";
  if (line.rfind(prefix, 0) != 0) return "";
  return line.substr(prefix.size());
}

std::vector<std::string> InvalidSpecNames() {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(SourcePath("specs/invalid")))
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string InvalidPath(const std::string& name) {
  return SourcePath("specs/invalid/" + name + ".yaml");
}

// The error message of LoadSpec / ParseSpec, or "" if it did not throw SpecError.
template <typename F>
std::string ErrorOf(F&& load) {
  try {
    load();
  } catch (const SpecError& e) {
    return e.what();
  }
  return "";
}

TEST(InvalidSpecs, ThereAreAtLeastThirtyFiveEachWithAnExpectedMessage) {
  const auto names = InvalidSpecNames();
  EXPECT_GE(names.size(), 35u);
  for (const auto& name : names) EXPECT_NE(ExpectedMessage(InvalidPath(name)), "") << name;
}

class InvalidSpec : public ::testing::TestWithParam<std::string> {};

TEST_P(InvalidSpec, IsRejectedByTheLibraryWithItsMessage) {
  const std::string path = InvalidPath(GetParam());
  const std::string expected = ExpectedMessage(path);
  ASSERT_NE(expected, "");
  EXPECT_EQ(ErrorOf([&] { LoadSpec(path); }), path + ": " + expected);
  // Same from text, with the file name the caller gives.
  EXPECT_EQ(ErrorOf([&] { ParseSpec(ReadFile(path), "spec.yaml"); }), "spec.yaml: " + expected);
}

TEST_P(InvalidSpec, IsRejectedByCheckWithOneStderrLineAndExitStatusTwo) {
  const std::string path = InvalidPath(GetParam());
  const std::string expected = ExpectedMessage(path);
  testing::CommandResult r = RunCli("check '" + path + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, path + ": " + expected + "\n");
}

INSTANTIATE_TEST_SUITE_P(SpecsInvalid, InvalidSpec, ::testing::ValuesIn(InvalidSpecNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

// A small valid spec; tests replace one line at a time.
const char* kSmallSpec = R"(name: small
system:
  states: [x, v]
  inputs: [a]
  A: [[1, 0.1], [0, 1]]
  B: [[0.005], [0.1]]
  C: [[1, 0]]
  disturbance: {diagonal: [0.0001, 0.0002]}
  noise: [[0.01]]
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [-10, -2], upper: [10, 2]}
initial:
  mean: [0, 0]
  covariance: {diagonal: [0.01, 0.01]}
eps: 0.05
predicates:
  goal: {box: {x: [4, 5]}}
  slow: {h: [0, 1], a: 0.5}
formula: "F goal & G slow"
)";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string SmallWith(const std::string& from, const std::string& to) {
  return Replace(kSmallSpec, from, to);
}

TEST(LoadSpec, QuadrotorExampleHasTheDocumentedDimensionsAndAtoms) {
  Problem pb = LoadSpec(SourcePath("specs/quadrotor_inspection.yaml"));
  EXPECT_EQ(pb.name, "quadrotor-inspection");
  EXPECT_EQ(pb.system.n(), 6);
  EXPECT_EQ(pb.system.m(), 3);
  EXPECT_EQ(pb.system.p(), 3);
  EXPECT_EQ(pb.system.state_names, (std::vector<std::string>{"px", "py", "pz", "vx", "vy", "vz"}));
  EXPECT_EQ(pb.system.input_names, (std::vector<std::string>{"ax", "ay", "az"}));
  EXPECT_DOUBLE_EQ(pb.system.dt, 0.2);
  EXPECT_DOUBLE_EQ(pb.system.A(0, 3), 0.2);
  EXPECT_DOUBLE_EQ(pb.system.B(0, 0), 0.02);
  EXPECT_DOUBLE_EQ(pb.system.B(3, 0), 0.2);
  EXPECT_DOUBLE_EQ(pb.system.disturbance(0, 0), 0.0004);
  EXPECT_DOUBLE_EQ(pb.system.disturbance(5, 5), 0.0025);
  EXPECT_DOUBLE_EQ(pb.system.disturbance(0, 1), 0.0);
  EXPECT_TRUE(pb.system.noise.state_dependent());
  EXPECT_TRUE(pb.input_bounds.is_box);
  EXPECT_EQ(pb.input_bounds.H.rows(), 6);
  EXPECT_DOUBLE_EQ(pb.state_bounds.upper(2), 6.0);
  EXPECT_DOUBLE_EQ(pb.initial.mean(0), 0.75);
  EXPECT_DOUBLE_EQ(pb.initial.covariance(3, 3), 0.01);

  std::vector<std::string> expected_atoms;
  for (std::string p : {"line", "pline", "pole1", "pole2", "home"})
    for (std::string s : {"px", "py", "pz"})
      for (std::string side : {"lo", "hi"}) expected_atoms.push_back(p + "." + s + "." + side);
  EXPECT_EQ(pb.AtomNames(), expected_atoms);
  ASSERT_EQ(pb.predicates.size(), 5u);
  EXPECT_EQ(pb.predicates[2].name, "pole1");
  EXPECT_EQ(pb.predicates[2].kind, Predicate::Kind::kBox);
  EXPECT_EQ(pb.predicates[2].atoms, (std::vector<int>{12, 13, 14, 15, 16, 17}));
  // pole1.px.lo: -px < -1.8;  pole1.px.hi: px < 2.2.
  const Atom& lo = pb.atoms[12];
  const Atom& hi = pb.atoms[13];
  EXPECT_EQ(lo.h, (Eigen::VectorXd(6) << -1, 0, 0, 0, 0, 0).finished());
  EXPECT_DOUBLE_EQ(lo.a, -1.8);
  EXPECT_EQ(hi.h, (Eigen::VectorXd(6) << 1, 0, 0, 0, 0, 0).finished());
  EXPECT_DOUBLE_EQ(hi.a, 2.2);
  for (const Atom& a : pb.atoms) {
    EXPECT_DOUBLE_EQ(a.eps, 0.05);
    EXPECT_NEAR(a.q, 1.6448536269514722, 1e-12);  // Phi^-1(0.95)
  }
  EXPECT_TRUE(pb.warnings.empty());
  EXPECT_FALSE(pb.solver.seed.has_value());
}

TEST(LoadSpec, BothPolesExampleLoads) {
  Problem pb = LoadSpec(SourcePath("specs/quadrotor_inspection_both.yaml"));
  EXPECT_EQ(pb.system.n(), 6);
  EXPECT_EQ(pb.atoms.size(), 30u);
  EXPECT_EQ(pb.warnings, (std::vector<std::string>{"predicate 'pline' is not used by the formula"}));
}

TEST(LoadSpec, DefaultNamesAreNumbered) {
  std::string text = SmallWith("  states: [x, v]\n", "");
  text = Replace(text, "  inputs: [a]\n", "");
  text = Replace(text, "{box: {x: [4, 5]}}", "{box: {x0: [4, 5]}}");
  Problem pb = SpecFromText(text);
  EXPECT_EQ(pb.system.state_names, (std::vector<std::string>{"x0", "x1"}));
  EXPECT_EQ(pb.system.input_names, (std::vector<std::string>{"u0"}));
  EXPECT_EQ(pb.AtomNames(), (std::vector<std::string>{"goal.x0.lo", "goal.x0.hi", "slow"}));
  EXPECT_DOUBLE_EQ(pb.system.dt, 1.0);
}

TEST(LoadSpec, PerPredicateEpsOverridesTheDefaultAndSetsQ) {
  Problem pb = SpecFromText(SmallWith("slow: {h: [0, 1], a: 0.5}", "slow: {h: [0, 1], a: 0.5, eps: 0.01}"));
  ASSERT_EQ(pb.atoms.size(), 3u);
  EXPECT_DOUBLE_EQ(pb.atoms[0].eps, 0.05);
  EXPECT_NEAR(pb.atoms[0].q, 1.6448536269514722, 1e-12);
  EXPECT_EQ(pb.atoms[2].name, "slow");
  EXPECT_DOUBLE_EQ(pb.atoms[2].eps, 0.01);
  EXPECT_NEAR(pb.atoms[2].q, 2.3263478740408408, 1e-12);  // Phi^-1(0.99)
  EXPECT_DOUBLE_EQ(pb.predicates[1].eps, 0.01);
  EXPECT_EQ(pb.predicates[1].kind, Predicate::Kind::kHalfSpace);
  EXPECT_EQ(pb.atoms[2].h, Eigen::Vector2d(0, 1));
  EXPECT_DOUBLE_EQ(pb.atoms[2].a, 0.5);
  EXPECT_EQ(pb.atoms[2].predicate, 1);
}

TEST(LoadSpec, GlobalEpsIsTheDefaultOfEveryPredicate) {
  Problem pb = SpecFromText(SmallWith("eps: 0.05", "eps: 0.1"));
  for (const Atom& a : pb.atoms) {
    EXPECT_DOUBLE_EQ(a.eps, 0.1);
    EXPECT_NEAR(a.q, 1.2815515655446004, 1e-12);  // Phi^-1(0.9)
  }
}

TEST(LoadSpec, BoxFacesAreFiniteOnlyAndInStateOrder) {
  Problem pb = SpecFromText(
      SmallWith("goal: {box: {x: [4, 5]}}", "goal: {box: {v: [-.inf, 1], x: [4, .inf]}}"));
  EXPECT_EQ(pb.AtomNames(), (std::vector<std::string>{"goal.x.lo", "goal.v.hi", "slow"}));
  EXPECT_TRUE(std::isinf(pb.predicates[0].box_upper(0)));
  EXPECT_DOUBLE_EQ(pb.predicates[0].box_lower(0), 4.0);
  EXPECT_DOUBLE_EQ(pb.predicates[0].box_upper(1), 1.0);
}

TEST(LoadSpec, WarnsAboutAPredicateTheFormulaDoesNotUse) {
  Problem pb = SpecFromText(SmallWith("formula: \"F goal & G slow\"", "formula: \"F goal\""));
  EXPECT_EQ(pb.warnings, (std::vector<std::string>{"predicate 'slow' is not used by the formula"}));
}

TEST(LoadSpec, WarnsAboutABoxWithOnlyInfiniteBounds) {
  Problem pb = SpecFromText(SmallWith("goal: {box: {x: [4, 5]}}", "goal: {box: {x: [-.inf, .inf]}}"));
  EXPECT_EQ(pb.warnings,
            (std::vector<std::string>{"predicate 'goal' has only infinite bounds: it always holds"}));
  EXPECT_TRUE(pb.predicates[0].atoms.empty());
}

TEST(LoadSpec, DiagonalFormEqualsTheFullMatrix) {
  Problem diag = SpecFromText(kSmallSpec);
  Problem full = SpecFromText(SmallWith("disturbance: {diagonal: [0.0001, 0.0002]}",
                                        "disturbance: [[0.0001, 0], [0, 0.0002]]"));
  EXPECT_EQ(diag.system.disturbance, full.system.disturbance);
  Eigen::Matrix2d expected;
  expected << 0.0001, 0, 0, 0.0002;
  EXPECT_EQ(diag.system.disturbance, Eigen::MatrixXd(expected));
  EXPECT_EQ(diag.initial.covariance, Eigen::MatrixXd(Eigen::Vector2d(0.01, 0.01).asDiagonal()));
}

TEST(LoadSpec, ConstantDiagonalNoiseIsAConstantMatrix) {
  std::string text = SmallWith("  C: [[1, 0]]", "  C: [[1, 0], [0, 1]]");
  text = Replace(text, "noise: [[0.01]]", "noise: {diagonal: [0.01, 0.04]}");
  Problem pb = SpecFromText(text);
  EXPECT_FALSE(pb.system.noise.state_dependent());
  EXPECT_EQ(pb.system.noise.Evaluate(Eigen::Vector2d(3, 1)),
            Eigen::MatrixXd(Eigen::Vector2d(0.01, 0.04).asDiagonal()));
}

TEST(LoadSpec, ReadsSolverSettings) {
  Problem pb = SpecFromText(std::string(kSmallSpec) +
                            "solver:\n  seed: 7\n  time_limit: 2.5\n  max_bound: 12\n  samples: 300\n");
  EXPECT_EQ(pb.solver.seed, 7u);
  EXPECT_EQ(pb.solver.time_limit, 2.5);
  EXPECT_EQ(pb.solver.max_bound, 12);
  EXPECT_EQ(pb.solver.samples, 300);
  Problem some = SpecFromText(std::string(kSmallSpec) + "solver:\n  max_bound: 3\n");
  EXPECT_FALSE(some.solver.seed.has_value());
  EXPECT_FALSE(some.solver.time_limit.has_value());
  EXPECT_EQ(some.solver.max_bound, 3);
  EXPECT_FALSE(some.solver.samples.has_value());
}

TEST(LoadSpec, ReadsAPolytopeOfInputs) {
  Problem pb = SpecFromText(SmallWith("input_bounds: {lower: [-1], upper: [1]}",
                                      "input_bounds: {H: [[2], [-1]], c: [1, 3]}"));
  EXPECT_FALSE(pb.input_bounds.is_box);
  EXPECT_EQ(pb.input_bounds.H, Eigen::MatrixXd(Eigen::Vector2d(2, -1)));
  EXPECT_EQ(pb.input_bounds.c, Eigen::VectorXd(Eigen::Vector2d(1, 3)));
  EXPECT_TRUE(pb.input_bounds.Contains(Eigen::VectorXd::Constant(1, 0.5)));
  EXPECT_FALSE(pb.input_bounds.Contains(Eigen::VectorXd::Constant(1, 0.6)));
}

// Regression (found by running crafted inputs through fuzz_spec): GLPK aborted the process
// with "invalid scale factor" on polytopes whose coefficients span hundreds of orders of
// magnitude. The check now normalizes the rows first.
TEST(LoadSpec, BadlyScaledInputPolytopesAreCheckedWithoutAborting) {
  auto with = [](const std::string& bounds) {
    return SmallWith("input_bounds: {lower: [-1], upper: [1]}", "input_bounds: " + bounds);
  };
  // u <= 1, -u <= 1, 1e-200 u <= 1, 1e200 u <= 1: the interval [-1, 1e-200].
  Problem pb = SpecFromText(with("{H: [[1], [-1], [1e-200], [1e200]], c: [1, 1, 1, 1]}"));
  EXPECT_FALSE(pb.input_bounds.is_box);
  EXPECT_EQ(pb.input_bounds.H.rows(), 4);
  EXPECT_EQ(pb.input_bounds.H(3, 0), 1e200);  // the spec's own H is kept as written
  // |u| <= 1e-300: not full-dimensional.
  EXPECT_EQ(ErrorOf([&] { SpecFromText(with("{H: [[1e300], [-1e300]], c: [1, 1]}")); }),
            "test.yaml: system.input_bounds: the input polytope H u <= c is not full-dimensional");
  // |u| <= 1e600: beyond the doubles, so unbounded.
  EXPECT_EQ(ErrorOf([&] { SpecFromText(with("{H: [[1e-300], [-1e-300]], c: [1e300, 1e300]}")); }),
            "test.yaml: system.input_bounds: the input polytope H u <= c is unbounded: input 'a' "
            "has no lower bound");
  // Two inputs, one coefficient negligible next to the other.
  std::string two = SmallWith("  B: [[0.005], [0.1]]", "  B: [[0.005, 0], [0.1, 0]]");
  two = Replace(two, "inputs: [a]", "inputs: [a, b]");
  two = Replace(two, "input_bounds: {lower: [-1], upper: [1]}",
                "input_bounds: {H: [[1, 1e-300], [-1, 0], [0, 1e300], [0, -1e300]], c: [1, 1, 1e300, 1e300]}");
  Problem pb2 = SpecFromText(two);
  EXPECT_EQ(pb2.input_bounds.H.cols(), 2);
}

TEST(LoadSpec, ReportsAFileThatCannotBeOpened) {
  EXPECT_EQ(ErrorOf([] { LoadSpec("/nonexistent/spec.yaml"); }),
            "/nonexistent/spec.yaml: cannot open file");
}

TEST(LoadSpec, CheckCommandPrintsTheSummaryOfAValidSpec) {
  const std::string path = SourcePath("specs/quadrotor_inspection.yaml");
  testing::CommandResult r = RunCli("check '" + path + "'");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("states  (n = 6): px py pz vx vy vz"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pole1 [box, eps 0.05]: pole1.px.lo pole1.px.hi pole1.py.lo pole1.py.hi "
                       "pole1.pz.lo pole1.pz.hi"),
            std::string::npos)
      << r.out;
}

// Regression: names were matched with std::regex, whose recursion overflowed the stack
// (a segmentation fault) on names of about 100,000 characters.
TEST(LoadSpec, VeryLongNamesDoNotCrash) {
  // YAML limits implicit keys to 1024 characters; an explicit key (`? KEY`) has no limit.
  const std::string long_name(200000, 'p');
  const std::string slow = "  slow: {h: [0, 1], a: 0.5}";
  const std::string body = "\n  : {h: [0, 1], a: 0.5}";
  const std::string text = Replace(SmallWith(slow, "  ? " + long_name + body), "G slow",
                                   "G " + long_name);
  Problem pb = SpecFromText(text);
  EXPECT_EQ(pb.predicates[1].name, long_name);
  EXPECT_EQ(pb.atoms[2].name, long_name);
  EXPECT_TRUE(pb.warnings.empty());
  const std::string bad = long_name + "-";
  EXPECT_EQ(ErrorOf([&] { SpecFromText(SmallWith(slow, "  ? " + bad + body)); }),
            "test.yaml: predicates." + bad + ": '" + bad + "' is not a name ([A-Za-z_][A-Za-z0-9_]*)");
}

// A short text must not make the loader build huge matrices: rows given by a YAML alias.
TEST(LoadSpec, RejectsAHugeMatrixMadeOfAliasedRows) {
  std::string row = "&r [0";
  for (int i = 1; i < 600; ++i) row += ", 0";
  row += "]";
  std::string rows = row;
  for (int i = 1; i < 600; ++i) rows += ", *r";
  EXPECT_EQ(ErrorOf([&] { SpecFromText(SmallWith("  A: [[1, 0.1], [0, 1]]", "  A: [" + rows + "]")); }),
            "test.yaml: system.A: matrix is 600 x 600; at most 500 rows and columns are supported");
}

TEST(LoadSpec, DeeplyNestedYamlFailsCleanly) {
  const std::string text = "name: " + std::string(100000, '[') + std::string(100000, ']') + "\n";
  const std::string message = ErrorOf([&] { SpecFromText(text); });
  EXPECT_EQ(message.rfind("test.yaml: line 1, column ", 0), 0u) << message;
  EXPECT_NE(message.find(": YAML syntax error: nested deeper than 500 levels"), std::string::npos)
      << message;
}

TEST(LoadSpec, DeeplyNestedFormulaFailsCleanly) {
  const std::string deep = std::string(100000, '(') + "goal" + std::string(100000, ')');
  EXPECT_EQ(ErrorOf([&] { SpecFromText(SmallWith("\"F goal & G slow\"", "\"" + deep + "\"")); }),
            "test.yaml: formula: formula nested deeper than 500 levels at column 501");
}

// --- Noise expressions -------------------------------------------------------------------------

std::string WithNoise(const std::string& C, const std::string& noise) {
  std::string text = SmallWith("  C: [[1, 0]]", "  C: " + C);
  return Replace(text, "noise: [[0.01]]", "noise: " + noise);
}

TEST(NoiseModel, QuadrotorCameraModelValues) {
  Problem pb = LoadSpec(SourcePath("specs/quadrotor_inspection.yaml"));
  const NoiseModel& w = pb.system.noise;
  ASSERT_EQ(w.dim(), 3);
  Eigen::VectorXd at_line(6), far(6), near(6);
  at_line << 2, 5, 3, 0, 0, 0;
  far << 0.75, 0.75, 0.75, 0, 0, 0;
  near << 2, 5.5, 3.5, 0, 0, 0;
  Eigen::MatrixXd W = w.Evaluate(at_line);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(W(i, i), 0.0004, 1e-15);
  EXPECT_EQ(W(0, 1), 0.0);
  W = w.Evaluate(far);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(W(i, i), 0.25);
  W = w.Evaluate(near);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(W(i, i), 2 * std::pow(0.5, 4) + 0.0004, 1e-15);
  EXPECT_EQ(w.expressions().size(), 3u);
  EXPECT_EQ(w.expressions()[0], "min(0.25, (py-5)^4 + (pz-3)^4 + 0.0004)");
}

TEST(NoiseModel, SharedAndDistinctExpressionsGiveTheirOwnEntries) {
  // Entries 0 and 2 share one compiled expression; entry 1 and the number are their own.
  Problem pb = SpecFromText(WithNoise("[[1, 0], [0, 1], [1, 1], [1, 0]]",
                                      "{diagonal: [\"x^2 + 1\", \"2 * v + 3\", \"x^2 + 1\", 0.5]}"));
  ASSERT_EQ(pb.system.noise.dim(), 4);
  EXPECT_TRUE(pb.system.noise.state_dependent());
  Eigen::MatrixXd W = pb.system.noise.Evaluate(Eigen::Vector2d(3, 1));
  EXPECT_EQ(W, Eigen::MatrixXd(Eigen::Vector4d(10, 5, 10, 0.5).asDiagonal()));
  W = pb.system.noise.Evaluate(Eigen::Vector2d(-1, 0.5));
  EXPECT_EQ(W, Eigen::MatrixXd(Eigen::Vector4d(2, 4, 2, 0.5).asDiagonal()));
}

TEST(NoiseModel, KnowsTheContractsFunctions) {
  Problem pb = SpecFromText(
      WithNoise("[[1, 0], [0, 1], [1, 1]]",
                "{diagonal: [\"max(abs(x), 0.5) + sqrt(4)\", \"exp(0) + log(1)\", \"min(x, v) + 3\"]}"));
  Eigen::MatrixXd W = pb.system.noise.Evaluate(Eigen::Vector2d(-2, 1));
  EXPECT_DOUBLE_EQ(W(0, 0), 4.0);
  EXPECT_DOUBLE_EQ(W(1, 1), 1.0);
  EXPECT_DOUBLE_EQ(W(2, 2), 1.0);
}

TEST(NoiseModel, CopiesEvaluateIndependently) {
  Problem pb = SpecFromText(WithNoise("[[1, 0]]", "{diagonal: [\"x + 1\"]}"));
  auto copy = std::make_unique<NoiseModel>(pb.system.noise);
  NoiseModel assigned;
  assigned = *copy;
  copy.reset();
  EXPECT_DOUBLE_EQ(assigned.Evaluate(Eigen::Vector2d(2, 0))(0, 0), 3.0);
  EXPECT_DOUBLE_EQ(pb.system.noise.Evaluate(Eigen::Vector2d(4, 0))(0, 0), 5.0);
}

TEST(NoiseModel, NonPositiveVarianceAtAStateNamesTheExpressionAndTheState) {
  Problem pb = SpecFromText(WithNoise("[[1, 0]]", "{diagonal: [\"x + 1\"]}"));
  EXPECT_EQ(ErrorOf([&] { pb.system.noise.Evaluate(Eigen::Vector2d(-1.5, 0.25)); }),
            "test.yaml: system.noise.diagonal[0]: expression 'x + 1' gives variance -0.5 (not "
            "positive) at state (x=-1.5, v=0.25)");
  EXPECT_EQ(ErrorOf([&] { pb.system.noise.Evaluate(Eigen::Vector2d(-1, 0)); }),
            "test.yaml: system.noise.diagonal[0]: expression 'x + 1' gives variance 0 (not "
            "positive) at state (x=-1, v=0)");
}

TEST(NoiseModel, NonFiniteVarianceAtAStateIsAnError) {
  Problem pb = SpecFromText(
      WithNoise("[[1, 0], [0, 1]]", "{diagonal: [\"0.1\", \"sqrt(x) + 1\"]}"));
  EXPECT_EQ(ErrorOf([&] { pb.system.noise.Evaluate(Eigen::Vector2d(-4, 1)); }),
            "test.yaml: system.noise.diagonal[1]: expression 'sqrt(x) + 1' gives variance nan (not "
            "finite) at state (x=-4, v=1)");
}

TEST(NoiseModel, ExpressionThatFailsAtTheInitialMeanIsRejectedAtLoad) {
  EXPECT_EQ(ErrorOf([] { SpecFromText(WithNoise("[[1, 0]]", "{diagonal: [\"x - 1\"]}")); }),
            "test.yaml: system.noise.diagonal[0]: expression 'x - 1' gives variance -1 (not "
            "positive) at state (x=0, v=0)");
}

TEST(NoiseModel, LongExpressionsAreCutInMessages) {
  const std::string expression = "x + " + std::string(100, 'y');
  EXPECT_EQ(ErrorOf([&] { SpecFromText(WithNoise("[[1, 0]]", "{diagonal: [\"" + expression + "\"]}")); }),
            "test.yaml: system.noise.diagonal[0]: bad expression 'x + " + std::string(56, 'y') +
                "...' (104 characters): unknown variable '" + std::string(100, 'y') +
                "' (variables are the state names)");
}

TEST(NoiseModel, ComparisonsAreNotMistakenForAssignments) {
  Problem pb = SpecFromText(WithNoise("[[1, 0]]", "{diagonal: [\"(x <= 1) + (x >= 1) + (x == 5) + (x != 2)\"]}"));
  EXPECT_DOUBLE_EQ(pb.system.noise.Evaluate(Eigen::Vector2d(5, 0))(0, 0), 3.0);
}

TEST(NoiseModel, CompoundAssignmentIsRejected) {
  EXPECT_EQ(ErrorOf([] { SpecFromText(WithNoise("[[1, 0]]", "{diagonal: [\"v *= 2\"]}")); }),
            "test.yaml: system.noise.diagonal[0]: bad expression 'v *= 2': assignment ('*=') is "
            "not allowed");
}

}  // namespace
}  // namespace idprtl
