// Metamorphic tests of units (issue 25; spec-format.md: "A verdict must not change when a
// state is rescaled"). A spec is rewritten exactly in other units, x' = T x with T diagonal:
// A' = T A T^-1, B' = T B, C' = C T^-1, R' = T R T, the initial belief, the state bounds, the
// predicates, the noise expressions (each state name x becomes (x / s)) and the LQR state
// weight (Q' = T^-1 Q T^-1) are transformed; inputs and outputs keep their units. Under `mlo`
// a variant also gains a state that is never measured nor moved, with variance 1e12.
//
// For every spec of specs/, specs/examples/ and tests/data/specs/ (and its scale/ cases),
// with the original's verdict and plan at seed 0:
//  - the original plan's inputs are a valid plan of every variant (the verifier is
//    scale-free), also at the inexact scales 1e3 / 1e-3;
//  - `infeasible` stays `infeasible` with the same proof tag;
//  - `feasible` never becomes `infeasible`, and every plan a variant's solve returns is valid
//    for the original too (its inputs, mapped back).
// Scales: 2^10 / 2^-10 alternately (about 1e3), 2^13 / 2^-13 (about 1e4, 1e-4), exact in
// binary; and 1e3 / 1e-3 for the verifier.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>

#include "idprtl/plan.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"
#include "search/search_units.h"
#include "test_util.h"

namespace idprtl {
namespace {

namespace fs = std::filesystem;

// Reads a matrix node (list of rows or {diagonal: [...]}) as rows x cols.
Eigen::MatrixXd Matrix(const YAML::Node& node, int rows, int cols) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(rows, cols);
  if (node.IsMap()) {
    const YAML::Node d = node["diagonal"];
    for (int i = 0; i < rows; ++i) M(i, i) = d[i].as<double>();
  } else {
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) M(i, j) = node[i][j].as<double>();
  }
  return M;
}

YAML::Node Rows(const Eigen::MatrixXd& M) {
  YAML::Node out(YAML::NodeType::Sequence);
  for (int i = 0; i < M.rows(); ++i) {
    YAML::Node row(YAML::NodeType::Sequence);
    for (int j = 0; j < M.cols(); ++j) row.push_back(M(i, j));
    row.SetStyle(YAML::EmitterStyle::Flow);
    out.push_back(row);
  }
  return out;
}

struct Rescaling {
  std::vector<double> s;  // x'_i = s_i x_i
  bool add_unmeasured = false;
};

// The spec text of `spec` in the units of `r` (see the file comment).
std::string Rescale(const std::string& path, const Rescaling& r) {
  YAML::Node spec = YAML::Clone(YAML::LoadFile(path));
  YAML::Node sys = spec["system"];
  const int n = static_cast<int>(sys["A"].IsMap() ? sys["A"]["diagonal"].size() : sys["A"].size());
  const int m = static_cast<int>(sys["B"].IsMap() ? sys["B"]["diagonal"].size() : sys["B"][0].size());
  const int p = static_cast<int>(sys["C"].IsMap() ? sys["C"]["diagonal"].size() : sys["C"].size());
  std::vector<std::string> names;
  if (sys["states"])
    for (const auto& x : sys["states"]) names.push_back(x.as<std::string>());
  else
    for (int i = 0; i < n; ++i) names.push_back("x" + std::to_string(i));
  Eigen::VectorXd s(n);
  for (int i = 0; i < n; ++i) s(i) = r.s[i % r.s.size()];
  const Eigen::MatrixXd T = s.asDiagonal(), Ti = s.cwiseInverse().asDiagonal();
  const int n2 = n + (r.add_unmeasured ? 1 : 0);
  auto grow = [&](const Eigen::MatrixXd& M, bool rows, bool cols, double corner) {
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(M.rows() + (rows ? 1 : 0), M.cols() + (cols ? 1 : 0));
    G.topLeftCorner(M.rows(), M.cols()) = M;
    if (rows && cols) G(M.rows(), M.cols()) = corner;
    return G;
  };
  const bool add = r.add_unmeasured;
  sys["A"] = Rows(grow(T * Matrix(sys["A"], n, n) * Ti, add, add, 1.0));
  sys["B"] = Rows(grow(T * Matrix(sys["B"], n, m), add, false, 0.0));
  sys["C"] = Rows(grow(Matrix(sys["C"], p, n) * Ti, false, add, 0.0));
  sys["disturbance"] = Rows(grow(T * Matrix(sys["disturbance"], n, n) * T, add, add, 0.0));
  if (add) {
    names.push_back("unmeasured_x");
    YAML::Node st(YAML::NodeType::Sequence);
    for (const auto& x : names) st.push_back(x);
    st.SetStyle(YAML::EmitterStyle::Flow);
    sys["states"] = st;
  }
  // Noise expressions: each state name x -> (x/s).
  if (sys["noise"].IsMap())
    for (std::size_t k = 0; k < sys["noise"]["diagonal"].size(); ++k) {
      YAML::Node e = sys["noise"]["diagonal"][k];
      std::string text = e.as<std::string>();
      double v;
      std::istringstream is(text);
      if (is >> v && is.eof()) continue;  // a number
      for (int i = 0; i < n; ++i) {
        std::ostringstream rep;
        rep.precision(17);
        rep << "(" << names[i] << "/" << s(i) << ")";
        text = std::regex_replace(text, std::regex("\\b" + names[i] + "\\b"), rep.str());
      }
      sys["noise"]["diagonal"][k] = text;
    }
  auto scale_vector = [&](YAML::Node node, double extra) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (int i = 0; i < n; ++i) out.push_back(s(i) * node[i].as<double>());
    if (add) out.push_back(extra);
    out.SetStyle(YAML::EmitterStyle::Flow);
    return out;
  };
  sys["state_bounds"]["lower"] = scale_vector(sys["state_bounds"]["lower"], -1e6);
  sys["state_bounds"]["upper"] = scale_vector(sys["state_bounds"]["upper"], 1e6);
  YAML::Node init = spec["initial"];
  init["mean"] = scale_vector(init["mean"], 0.0);
  init["covariance"] = Rows(grow(T * Matrix(init["covariance"], n, n) * T, add, add, 1e12));
  for (auto it = spec["predicates"].begin(); it != spec["predicates"].end(); ++it) {
    YAML::Node pr = it->second;
    if (pr["box"]) {
      for (auto f = pr["box"].begin(); f != pr["box"].end(); ++f) {
        const std::string name = f->first.as<std::string>();
        const int i = static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
        YAML::Node iv(YAML::NodeType::Sequence);
        iv.push_back(s(i) * f->second[0].as<double>());
        iv.push_back(s(i) * f->second[1].as<double>());
        iv.SetStyle(YAML::EmitterStyle::Flow);
        pr["box"][name] = iv;
      }
    } else {
      YAML::Node h(YAML::NodeType::Sequence);
      for (int i = 0; i < n; ++i) h.push_back(pr["h"][i].as<double>() / s(i));
      if (add) h.push_back(0.0);
      h.SetStyle(YAML::EmitterStyle::Flow);
      pr["h"] = h;
    }
  }
  if (spec["execution"] && spec["execution"]["state_weight"]) {
    YAML::Node q = spec["execution"]["state_weight"];
    Eigen::MatrixXd Q = q.IsScalar() ? Eigen::MatrixXd(q.as<double>() * Eigen::MatrixXd::Identity(n, n))
                                     : Matrix(q, n, n);
    spec["execution"]["state_weight"] = Rows(grow(Ti * Q * Ti, add, add, 0.0));
  } else if (spec["execution"]) {
    // The default weight is I in the spec's units: state it, so that the variant means the same.
    spec["execution"]["state_weight"] = Rows(grow(Ti * Ti, add, add, 0.0));
  }
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << spec;
  return out.c_str();
}

bool ClosedLoop(const std::string& path) {
  const YAML::Node spec = YAML::LoadFile(path);
  return spec["execution"] && spec["execution"]["chance"] && spec["execution"]["chance"].as<std::string>() == "closed_loop";
}

// `limit`: seconds. A proof returns as soon as it is found, so the variants of an infeasible
// spec get a generous limit (a loaded CI machine must not turn a proof into `unknown`).
Synthesizer::Result Solve(const Problem& pb, double limit) {
  Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
  o.seed = 0;
  o.time_limit = limit;
  Synthesizer s(pb, o);
  return s.Solve();
}

// Only the inputs and the loop: the verifier recomputes the rest in the problem's own units.
Plan InputsOnly(const Plan& p) {
  Plan q;
  q.inputs = p.inputs;
  q.loop_start = p.loop_start;
  return q;
}

std::vector<std::string> Specs() {
  std::vector<std::string> out;
  for (const char* dir : {"specs", "specs/examples", "tests/data/specs", "tests/data/specs/scale"})
    for (const auto& e : fs::directory_iterator(testing::SourcePath(dir)))
      if (e.path().extension() == ".yaml") out.push_back(fs::relative(e.path(), testing::SourcePath("")).string());
  std::sort(out.begin(), out.end());
  return out;
}

class Units : public ::testing::TestWithParam<std::string> {};

// The checks of the file comment on one spec file; `name` labels it in messages.
void CheckVerdictsInOtherUnits(const std::string& path, const std::string& name);

TEST_P(Units, VerdictsAndPlansDoNotDependOnUnits) {
  CheckVerdictsInOtherUnits(testing::SourcePath(GetParam()), GetParam());
}

void CheckVerdictsInOtherUnits(const std::string& path, const std::string& name) {
  const Problem original = LoadSpec(path);
  Synthesizer::Result r0 = Solve(original, 6.0);
  std::vector<std::pair<std::string, Rescaling>> variants = {
      {"2^10/2^-10", {{1024.0, 1.0 / 1024}, false}},
      {"2^-13/2^13", {{1.0 / 8192, 8192.0}, false}}};
  if (!ClosedLoop(path)) variants.push_back({"2^10/2^-10 + unmeasured 1e12", {{1024.0, 1.0 / 1024}, true}});
  for (const auto& [label, rescaling] : variants) {
    SCOPED_TRACE(label);
    const std::string text = Rescale(path, rescaling);
    if (const char* dump = std::getenv("IDPRTL_METAMORPHIC_DUMP")) {  // the variants, to run by hand
      std::string file = name + "." + label + ".yaml";
      for (char& c : file)
        if (c == '/' || c == ' ' || c == '^' || c == '+') c = '_';
      std::ofstream(std::string(dump) + "/" + file) << text;
    }
    const Problem scaled = ParseSpec(text, name + " (" + label + ")");
    if (r0.plan) {
      const VerifyResult v = VerifyPlan(scaled, InputsOnly(*r0.plan));
      EXPECT_TRUE(v.valid) << "the original plan in other units: " << v.message;
    }
    const Synthesizer::Result r = Solve(scaled, r0.status == Synthesizer::Status::kInfeasible ? 60.0 : 6.0);
    // A variant proved infeasible: the original gets the same generous limit before the two are
    // compared (its proof can take longer than 6 s on a loaded machine: the belief stepping
    // stones' took 5.5 s at load 10).
    if (r.status == Synthesizer::Status::kInfeasible && r0.status == Synthesizer::Status::kUnknown)
      r0 = Solve(original, 60.0);
    if (r0.status == Synthesizer::Status::kInfeasible) {
      EXPECT_EQ(r.status, Synthesizer::Status::kInfeasible) << r.message;
      EXPECT_EQ(r.proof, r0.proof);
    }
    if (r0.status == Synthesizer::Status::kFeasible) EXPECT_NE(r.status, Synthesizer::Status::kInfeasible) << r.message;
    if (r.status == Synthesizer::Status::kInfeasible) EXPECT_EQ(r0.status, Synthesizer::Status::kInfeasible) << r.message;
    if (r.plan) {
      const VerifyResult back = VerifyPlan(original, InputsOnly(*r.plan));
      EXPECT_TRUE(back.valid) << "the variant's plan in the original units: " << back.message;
    }
    std::printf("[metamorphic] %s | %s | original %s%s | variant %s%s\n", name.c_str(), label.c_str(),
                ToString(r0.status), r0.proof.empty() ? "" : (" (" + r0.proof + ")").c_str(), ToString(r.status),
                r.proof.empty() ? "" : (" (" + r.proof + ")").c_str());
  }
  // Inexact units (1e3 / 1e-3): the verifier only.
  if (r0.plan) {
    const Problem scaled = ParseSpec(Rescale(path, {{1e3, 1e-3}, false}), name + " (1e3/1e-3)");
    const VerifyResult v = VerifyPlan(scaled, InputsOnly(*r0.plan));
    EXPECT_TRUE(v.valid) << "1e3/1e-3: " << v.message;
  }
}

INSTANTIATE_TEST_SUITE_P(Specs, Units, ::testing::ValuesIn(Specs()), [](const auto& info) {
  std::string name = info.param;
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
});

// Random specs (issue 25, item 3: "for every example and test spec, and random ones"): 2-D
// double integrators with random timing, disturbance, sensors (constant, or a beacon whose
// noise grows with the distance to it), initial belief, goal and obstacle boxes and one of
// four formulas, some of them infeasible (a goal narrower than the sensor allows, or inside the
// obstacle). Each goes through CheckVerdictsInOtherUnits like the files above.
std::string RandomSpec(std::mt19937_64& rng, int index) {
  auto u = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  const double dt = pick(2) ? 0.2 : 0.25;
  std::ostringstream o;
  o.precision(17);
  o << "name: random-units-" << index << "\n"
    << "system:\n  states: [px, py, vx, vy]\n  inputs: [ax, ay]\n  dt: " << dt << "\n"
    << "  A: [[1, 0, " << dt << ", 0], [0, 1, 0, " << dt << "], [0, 0, 1, 0], [0, 0, 0, 1]]\n"
    << "  B: [[" << dt * dt / 2 << ", 0], [0, " << dt * dt / 2 << "], [" << dt << ", 0], [0, " << dt << "]]\n"
    << "  C: [[1, 0, 0, 0], [0, 1, 0, 0]]\n";
  const double q = u(1e-5, 4e-4);
  o << "  disturbance: {diagonal: [" << q << ", " << q << ", " << 4 * q << ", " << 4 * q << "]}\n";
  if (pick(3) == 0) {
    const double bx = u(2, 8), by = u(2, 8), w0 = u(1e-3, 1e-2), slope = u(0.02, 0.3);
    o << "  noise: {diagonal: [\"" << w0 << " + " << slope << " * ((px - " << bx << ")^2 + (py - " << by
      << ")^2)\", \"" << w0 << " + " << slope << " * ((px - " << bx << ")^2 + (py - " << by << ")^2)\"]}\n";
  } else {
    const double w = u(1e-3, 0.05);
    o << "  noise: {diagonal: [" << w << ", " << w << "]}\n";
  }
  o << "  input_bounds: {lower: [-1, -1], upper: [1, 1]}\n"
    << "  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [10, 10, 1.5, 1.5]}\n";
  const double x0 = u(0.5, 2.5), y0 = u(0.5, 2.5), s0 = u(0.005, 0.1);
  o << "initial:\n  mean: [" << x0 << ", " << y0 << ", 0, 0]\n  covariance: {diagonal: [" << s0 << ", " << s0
    << ", 0.001, 0.001]}\n";
  o << "eps: " << (pick(2) ? 0.05 : 0.1) << "\n";
  const double gx = u(5.5, 8.5), gy = u(5.5, 8.5), gw = pick(4) == 0 ? u(0.05, 0.2) : u(0.6, 1.5);
  const double ox = u(3.5, 4.5), oy = u(2.5, 6.5);
  o << "predicates:\n  goal: {box: {px: [" << gx - gw / 2 << ", " << gx + gw / 2 << "], py: [" << gy - gw / 2
    << ", " << gy + gw / 2 << "]}}\n";
  const bool inside = pick(6) == 0;  // the obstacle covers the goal: infeasible
  if (inside)
    o << "  obstacle: {box: {px: [" << gx - 1 << ", " << gx + 1 << "], py: [" << gy - 1 << ", " << gy + 1 << "]}}\n";
  else
    o << "  obstacle: {box: {px: [" << ox - 0.5 << ", " << ox + 0.5 << "], py: [" << oy - 1.5 << ", " << oy + 1.5
      << "]}}\n";
  o << "  home: {box: {px: [" << x0 - 0.75 << ", " << x0 + 0.75 << "], py: [" << y0 - 0.75 << ", " << y0 + 0.75
    << "]}}\n";
  const char* formulas[] = {"F goal", "G !obstacle & F goal", "!obstacle U goal", "G !obstacle & G F goal & G F home"};
  o << "formula: \"" << formulas[pick(4)] << "\"\n";
  return o.str();
}

TEST(Units, RandomSpecsKeepTheirVerdictsInOtherUnits) {
  std::mt19937_64 rng(20261224);
  const fs::path dir = fs::path(testing::TempDir()) / "idprtl_metamorphic_random";
  fs::create_directories(dir);
  for (int i = 0; i < 8; ++i) {
    const std::string text = RandomSpec(rng, i);
    const std::string path = (dir / ("random_" + std::to_string(i) + ".yaml")).string();
    std::ofstream(path) << text;
    SCOPED_TRACE("random spec " + std::to_string(i) + ":\n" + text);
    CheckVerdictsInOtherUnits(path, "random spec " + std::to_string(i));
  }
}

// Positions in metres times `scale` (1000: mm); px's input gain and disturbance as given (in
// metres) tell it from py.
std::string MapSpec(double width, double height, double scale = 1.0, double b_px = 0.02, double r_px = 1e-4) {
  const double k = scale;
  std::ostringstream o;
  o << "name: map\nsystem:\n  states: [px, py, vx, vy]\n  inputs: [ax, ay]\n  dt: 0.2\n"
    << "  A: [[1, 0, " << 0.2 * k << ", 0], [0, 1, 0, " << 0.2 * k << "], [0, 0, 1, 0], [0, 0, 0, 1]]\n"
    << "  B: [[" << b_px * k << ", 0], [0, " << 0.02 * k << "], [0.2, 0], [0, 0.2]]\n"
    << "  C: [[" << 1 / k << ", 0, 0, 0], [0, " << 1 / k << ", 0, 0]]\n"
    << "  disturbance: {diagonal: [" << r_px * k * k << ", " << 1e-4 * k * k << ", 4.0e-4, 4.0e-4]}\n"
    << "  noise: {diagonal: [0.01, 0.01]}\n"
    << "  input_bounds: {lower: [-1, -1], upper: [1, 1]}\n"
    << "  state_bounds: {lower: [0, 0, -1, -1], upper: [" << width * k << ", " << height * k << ", 1, 1]}\n"
    << "initial:\n  mean: [" << width * k / 10 << ", " << height * k / 2 << ", 0, 0]\n"
    << "  covariance: {diagonal: [" << 0.01 * k * k << ", " << 0.01 * k * k << ", 1.0e-4, 1.0e-4]}\n"
    << "eps: 0.05\npredicates:\n  goal: {box: {px: [" << 0.8 * width * k << ", " << 0.9 * width * k
    << "], py: [" << 0.4 * height * k << ", " << 0.6 * height * k << "]}}\nformula: \"F goal\"\n";
  return o.str();
}

// Twins share one factor (search_units.h): a map of 20 x 10 is one space, searched as the same
// map at 19.99 x 10 is (per state, 20 fell in the next decade and was searched as 2 wide, and
// the held-out OMPL gap took 3.5x as long as at 19.99). A class rewritten alike (both
// positions in mm) keeps its twins; states with other dynamics (px and vx, or px with another
// input gain or disturbance than py), or twins whose ranges lie 100x apart, keep their own
// decades.
TEST(SearchUnits, TwinsShareTheFactorOfTheirRangesGeometricMean) {
  auto factors = [](const std::string& text) {
    return internal::ComputeSearchUnits(ParseSpec(text, "map.yaml")).state_factor;
  };
  const Eigen::Vector4d ones(1, 1, 1, 1);
  EXPECT_EQ(internal::TwinClasses(ParseSpec(MapSpec(20, 10), "map.yaml")), (std::vector<int>{0, 0, 2, 2}));
  EXPECT_EQ(factors(MapSpec(20, 10)), ones);     // per state: 0.1 and 1
  EXPECT_EQ(factors(MapSpec(19.99, 10)), ones);  // one decade: as before
  EXPECT_EQ(factors(MapSpec(36, 7)), ones);      // per state: 0.1 and 1
  EXPECT_EQ(factors(MapSpec(300, 200)), Eigen::Vector4d(0.01, 0.01, 1, 1));
  EXPECT_EQ(factors(MapSpec(1000, 10)), Eigen::Vector4d(0.01, 1, 1, 1));  // 100x apart
  const Problem mm = ParseSpec(MapSpec(20, 10, 1000.0), "map_mm.yaml");
  EXPECT_EQ(internal::TwinClasses(mm), (std::vector<int>{0, 0, 2, 2}));
  EXPECT_EQ(internal::ComputeSearchUnits(mm).state_factor, Eigen::Vector4d(1e-3, 1e-3, 1, 1));
  EXPECT_EQ(factors(MapSpec(20, 10, 1.0, 0.04)), Eigen::Vector4d(0.1, 1, 1, 1));
  EXPECT_EQ(factors(MapSpec(20, 10, 1.0, 0.02, 2e-4)), Eigen::Vector4d(0.1, 1, 1, 1));
}

// The search itself is invariant to units (issue 25, item 2; src/search/search_units.h): its
// distances, LQR weights, vertex cost, sampling windows, equilibria and convex-steering
// objective are taken in coordinates where each state's range is brought into the same decade
// by a power of ten. A spec rewritten in other units by powers of ten (millimetres,
// kilometres) gives the same plan at the same seed: the same number of steps and the same
// loop. Before, the search worked in the spec's units: reach_avoid_active at seed 1 took 99,
// 137, 44 and 64 steps in the units below (99 in each now). closed_loop_2d_beacon at seed 1
// took 858 steps in its own units and in mm but 130 in 1e3/1e-3, until the convex stage's
// disjunct choice compared slacks in the search's units too (trajopt/convex_stage_impl.h).
class SearchUnitsTest : public ::testing::TestWithParam<std::string> {};

TEST_P(SearchUnitsTest, SamePlanAtTheSameSeedInOtherUnits) {
  const std::string path = testing::SourcePath(GetParam());
  const std::vector<std::pair<std::string, Rescaling>> variants = {
      {"1e3/1e-3", {{1e3, 1e-3}, false}},
      {"positions in mm, velocities as they are", {{1e3, 1e3, 1.0, 1.0}, false}},
      {"km", {{1e-3}, false}}};
  for (const unsigned seed : {1u, 2u}) {
    auto solve = [&](const Problem& pb) {
      Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
      o.seed = seed;
      // Far above the solves' time (8 s here, 18 s on a loaded CI machine): the search falls
      // back to the margin-free noise once half the limit has passed (a clock rule), and with
      // a limit of 30 s that switch came at different searches under load (closed_loop_2d_beacon
      // seed 1: 858 steps, and 795 or 752 once a solve passed 15 s; 795 with a 12 s limit).
      o.time_limit = 300.0;
      o.threads = 1;  // no race with the proof thread: the same seed gives the same plan
      return Synthesizer(pb, o).Solve();
    };
    const Synthesizer::Result r0 = solve(LoadSpec(path));
    ASSERT_EQ(r0.status, Synthesizer::Status::kFeasible) << r0.message;
    for (const auto& [label, rescaling] : variants) {
      SCOPED_TRACE(label + ", seed " + std::to_string(seed));
      const Synthesizer::Result r = solve(ParseSpec(Rescale(path, rescaling), GetParam() + " (" + label + ")"));
      ASSERT_EQ(r.status, Synthesizer::Status::kFeasible) << r.message;
      EXPECT_EQ(r.plan->steps(), r0.plan->steps());
      EXPECT_EQ(r.plan->loop_start, r0.plan->loop_start);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Specs, SearchUnitsTest,
                         ::testing::Values("specs/examples/reach_avoid_active.yaml",
                                           "benchmarks/specs/search_beacon_smooth.yaml",
                                           "specs/examples/stepping_stones_active.yaml",
                                           "specs/quadrotor_inspection.yaml",
                                           "tests/data/specs/closed_loop_2d_beacon.yaml"),
                         [](const auto& info) {
                           std::string name = info.param;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

}  // namespace
}  // namespace idprtl
