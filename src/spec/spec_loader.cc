// Spec loader: YAML (yaml-cpp) -> Problem, checking every rule of spec format v1.
// Every error is a SpecError `FILE: KEY: REASON`, thrown at the first breach found.

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "idprtl/belief.h"
#include "idprtl/control.h"
#include "idprtl/covariance_tests.h"
#include "idprtl/error.h"
#include "idprtl/spec.h"
#include "spec/polytope.h"

namespace idprtl {
namespace {

const std::set<std::string> kKeywords = {"U", "R", "F", "G", "X", "true", "false"};

// [A-Za-z_][A-Za-z0-9_]*, checked by hand: std::regex_match recurses per character and can
// overflow the stack on long names.
bool IsIdentifier(const std::string& s) {
  auto alpha = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; };
  if (s.empty() || !alpha(s[0])) return false;
  for (char c : s)
    if (!alpha(c) && !(c >= '0' && c <= '9')) return false;
  return true;
}

std::string Num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

// "1 row", "3 rows".
std::string Count(Eigen::Index k, const std::string& noun) {
  return std::to_string(k) + " " + noun + (k == 1 ? "" : "s");
}

std::string Shape(Eigen::Index r, Eigen::Index c) {
  return std::to_string(r) + " x " + std::to_string(c);
}

// Reads typed values out of YAML nodes, naming the key path in every error.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& reason) const {
    throw SpecError(file_, key, reason);
  }

  const std::string& file() const { return file_; }

  static std::string Describe(const YAML::Node& n) {
    switch (n.Type()) {
      case YAML::NodeType::Null: return "nothing";
      case YAML::NodeType::Scalar: return "'" + n.Scalar() + "'";
      case YAML::NodeType::Sequence: return "a list";
      case YAML::NodeType::Map: return "a mapping";
      default: return "an undefined value";
    }
  }

  // A mapping with only the allowed keys (unknown and duplicate keys are errors).
  void RequireMap(const YAML::Node& n, const std::string& key,
                  const std::set<std::string>& allowed) const {
    if (!n.IsMap()) Fail(key, "expected a mapping, got " + Describe(n));
    std::set<std::string> seen;
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) Fail(key, "keys must be plain names");
      const std::string k = kv.first.Scalar();
      if (!seen.insert(k).second) Fail(Join(key, k), "duplicate key");
      if (!allowed.empty() && !allowed.count(k)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Fail(Join(key, k), "unknown key (expected one of: " + list + ")");
      }
    }
  }

  static std::string Join(const std::string& a, const std::string& b) {
    return a.empty() ? b : a + "." + b;
  }

  YAML::Node Required(const YAML::Node& map, const std::string& map_key,
                      const std::string& k) const {
    YAML::Node n = map[k];
    if (!n.IsDefined() || n.IsNull()) Fail(Join(map_key, k), "missing required key");
    return n;
  }

  double Number(const YAML::Node& n, const std::string& key, bool allow_infinite = false) const {
    if (!n.IsScalar()) Fail(key, "expected a number, got " + Describe(n));
    double v;
    if (!YAML::convert<double>::decode(n, v) || n.Tag() == "!") {
      // Quoted scalars have tag "!" in yaml-cpp; a number must be written as a number.
      if (n.Tag() != "!") {
        // yaml-cpp does not decode numbers beyond the doubles (1e400); say so.
        const std::string& text = n.Scalar();
        char* end = nullptr;
        errno = 0;
        const double parsed = std::strtod(text.c_str(), &end);
        if (!text.empty() && end == text.c_str() + text.size() && errno == ERANGE &&
            std::isinf(parsed))
          Fail(key, "expected a finite number, got " + Describe(n) + " (beyond the range of doubles)");
      }
      Fail(key, "expected a number, got " + Describe(n));
    }
    if (std::isnan(v)) Fail(key, "expected a finite number, got " + Describe(n));
    if (std::isinf(v) && !allow_infinite) Fail(key, "expected a finite number, got " + Describe(n));
    return v;
  }

  std::string String(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) Fail(key, "expected text, got " + Describe(n));
    return n.Scalar();
  }

  long long Integer(const YAML::Node& n, const std::string& key, long long min,
                    long long max) const {
    double v = Number(n, key);
    if (v != std::floor(v) || v < static_cast<double>(min) || v > static_cast<double>(max))
      Fail(key, "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) +
                    "], got " + Describe(n));
    return static_cast<long long>(v);
  }

  Eigen::VectorXd Vector(const YAML::Node& n, const std::string& key, int expected_size,
                         bool allow_infinite = false) const {
    if (!n.IsSequence()) Fail(key, "expected a list of numbers, got " + Describe(n));
    if (expected_size >= 0 && static_cast<int>(n.size()) != expected_size)
      Fail(key, "expected " + std::to_string(expected_size) + " numbers, got " +
                    std::to_string(n.size()));
    Eigen::VectorXd v(n.size());
    for (size_t i = 0; i < n.size(); ++i)
      v(i) = Number(n[i], key + "[" + std::to_string(i) + "]", allow_infinite);
    return v;
  }

  std::vector<std::string> Names(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence()) Fail(key, "expected a list of names, got " + Describe(n));
    std::vector<std::string> out;
    std::set<std::string> seen;
    for (size_t i = 0; i < n.size(); ++i) {
      const std::string k = key + "[" + std::to_string(i) + "]";
      std::string s = String(n[i], k);
      if (!IsIdentifier(s)) Fail(k, "'" + s + "' is not a name ([A-Za-z_][A-Za-z0-9_]*)");
      if (!seen.insert(s).second) Fail(k, "duplicate name '" + s + "'");
      out.push_back(s);
    }
    if (out.empty()) Fail(key, "expected at least one name");
    return out;
  }

  // A matrix: a list of rows, or {diagonal: [...]}. rows/cols < 0: any.
  Eigen::MatrixXd Matrix(const YAML::Node& n, const std::string& key, int rows, int cols) const {
    Eigen::MatrixXd M;
    if (n.IsMap()) {
      RequireMap(n, key, {"diagonal"});
      YAML::Node d = Required(n, key, "diagonal");
      Eigen::VectorXd v = Vector(d, key + ".diagonal", -1);
      if (v.size() == 0) Fail(key + ".diagonal", "expected at least one number, got an empty list");
      CheckDimension(key, v.size(), v.size());
      M = v.asDiagonal();
    } else if (n.IsSequence()) {
      const size_t r = n.size();
      if (r == 0) Fail(key, "expected a matrix (a list of rows), got an empty list");
      size_t c = 0;
      for (size_t i = 0; i < r; ++i) {
        if (!n[i].IsSequence())
          Fail(key, "expected a matrix (a list of rows), row " + std::to_string(i) + " is " +
                        Describe(n[i]));
        if (i == 0) c = n[i].size();
        if (n[i].size() != c)
          Fail(key, "rows have different lengths (row 0 has " + std::to_string(c) + ", row " +
                        std::to_string(i) + " has " + std::to_string(n[i].size()) + ")");
      }
      if (c == 0) Fail(key, "expected a matrix, got empty rows");
      CheckDimension(key, static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c));
      M.resize(r, c);
      for (size_t i = 0; i < r; ++i)
        for (size_t j = 0; j < c; ++j)
          M(i, j) = Number(n[i][j], key + "[" + std::to_string(i) + "][" + std::to_string(j) + "]");
    } else {
      Fail(key, "expected a matrix (a list of rows or {diagonal: [...]}), got " + Describe(n));
    }
    if ((rows >= 0 && M.rows() != rows) || (cols >= 0 && M.cols() != cols)) {
      std::string want = rows >= 0 && cols >= 0 ? Shape(rows, cols) + " matrix"
                         : rows >= 0            ? "matrix with " + Count(rows, "row")
                                                : "matrix with " + Count(cols, "column");
      Fail(key, "expected " + want + ", got " + Shape(M.rows(), M.cols()));
    }
    return M;
  }

  void CheckDimension(const std::string& key, Eigen::Index rows, Eigen::Index cols) const {
    if (rows > kMaxSpecDimension || cols > kMaxSpecDimension)
      Fail(key, "matrix is " + Shape(rows, cols) + "; at most " + std::to_string(kMaxSpecDimension) +
                    " rows and columns are supported");
  }

  // Symmetric, and positive semidefinite (strict = definite).
  // `given` is the YAML node M was read from: for the {diagonal: [...]} form the offending
  // entry is named.
  void CheckCovariance(const Eigen::MatrixXd& M, const YAML::Node& given, const std::string& key,
                       bool strict) const {
    if (given.IsMap())
      for (Eigen::Index i = 0; i < M.rows(); ++i)
        if (strict ? !(M(i, i) > 0.0) : M(i, i) < 0.0)
          Fail(key + ".diagonal[" + std::to_string(i) + "]",
               std::string("variance must be ") + (strict ? "positive" : "non-negative") +
                   ", got " + Num(M(i, i)));
    // Scale-free (covariance_tests.h): each entry against sqrt(M_ii M_jj), so that a
    // variance of 1e4 beside one of 1e-9 is as definite as diag(1, 1).
    if (ScaledAsymmetry(M) > 1e-9)
      Fail(key, "matrix is not symmetric (max |M - M'| = " + Num((M - M.transpose()).cwiseAbs().maxCoeff()) + ")");
    const double min_eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (M + M.transpose()),
                                                                          Eigen::EigenvaluesOnly)
                               .eigenvalues()
                               .minCoeff();
    if (strict && !IsPositiveDefiniteScaled(M))
      Fail(key, "matrix is not positive definite (smallest eigenvalue " + Num(min_eig) + ")");
    if (!strict && !IsPositiveSemidefiniteScaled(M))
      Fail(key, "matrix is not positive semidefinite (smallest eigenvalue " + Num(min_eig) + ")");
  }

  double Eps(const YAML::Node& n, const std::string& key) const {
    double e = Number(n, key);
    if (!(e > 0.0 && e < 0.5)) Fail(key, "must satisfy 0 < eps < 0.5, got " + Num(e));
    return e;
  }

 private:
  std::string file_;
};

void LoadSystem(const Reader& rd, const YAML::Node& sys, Problem* pb) {
  const std::string K = "system";
  rd.RequireMap(sys, K,
                {"states", "inputs", "dt", "A", "B", "C", "disturbance", "noise", "input_bounds",
                 "state_bounds"});
  LinearSystem& s = pb->system;
  s.A = rd.Matrix(rd.Required(sys, K, "A"), "system.A", -1, -1);
  const int n = static_cast<int>(s.A.rows());
  if (s.A.rows() != s.A.cols())
    rd.Fail("system.A", "expected a square matrix, got " + Shape(s.A.rows(), s.A.cols()));
  if (sys["states"].IsDefined()) {
    s.state_names = rd.Names(sys["states"], "system.states");
    if (static_cast<int>(s.state_names.size()) != n)
      rd.Fail("system.states", "expected " + std::to_string(n) + " names (A is " + Shape(n, n) +
                                   "), got " + std::to_string(s.state_names.size()));
    for (size_t i = 0; i < s.state_names.size(); ++i)
      if (kKeywords.count(s.state_names[i]))
        rd.Fail("system.states[" + std::to_string(i) + "]",
                "'" + s.state_names[i] + "' is a keyword and cannot name a state");
  } else {
    for (int i = 0; i < n; ++i) s.state_names.push_back("x" + std::to_string(i));
  }
  int m = -1;
  if (sys["inputs"].IsDefined()) {
    s.input_names = rd.Names(sys["inputs"], "system.inputs");
    m = static_cast<int>(s.input_names.size());
  }
  if (sys["dt"].IsDefined()) {
    s.dt = rd.Number(sys["dt"], "system.dt");
    if (!(s.dt > 0)) rd.Fail("system.dt", "must be positive, got " + Num(s.dt));
  }
  s.B = rd.Matrix(rd.Required(sys, K, "B"), "system.B", n, m);
  m = static_cast<int>(s.B.cols());
  if (s.input_names.empty())
    for (int i = 0; i < m; ++i) s.input_names.push_back("u" + std::to_string(i));
  s.C = rd.Matrix(rd.Required(sys, K, "C"), "system.C", -1, n);
  const int p = static_cast<int>(s.C.rows());
  const YAML::Node disturbance = rd.Required(sys, K, "disturbance");
  s.disturbance = rd.Matrix(disturbance, "system.disturbance", n, n);
  rd.CheckCovariance(s.disturbance, disturbance, "system.disturbance", false);

  // Noise: a constant SPD matrix, or a diagonal of numbers and expressions.
  YAML::Node noise = rd.Required(sys, K, "noise");
  bool expressions = false;
  if (noise.IsMap() && noise["diagonal"].IsDefined() && noise["diagonal"].IsSequence())
    for (const auto& e : noise["diagonal"]) {
      double v;
      if (e.IsScalar() && (e.Tag() == "!" || !YAML::convert<double>::decode(e, v)))
        expressions = true;  // a quoted entry or text that is not a number
    }
  if (expressions) {
    rd.RequireMap(noise, "system.noise", {"diagonal"});
    YAML::Node d = noise["diagonal"];
    if (static_cast<int>(d.size()) != p)
      rd.Fail("system.noise.diagonal", "expected " + std::to_string(p) + (p == 1 ? " entry" : " entries") +
                                           " (C has " + Count(p, "row") + "), got " +
                                           std::to_string(d.size()));
    std::vector<std::string> exprs;
    for (size_t i = 0; i < d.size(); ++i) {
      const std::string k = "system.noise.diagonal[" + std::to_string(i) + "]";
      std::string e = rd.String(d[i], k);
      double v;
      if (d[i].Tag() != "!" && YAML::convert<double>::decode(d[i], v)) {
        if (!std::isfinite(v)) rd.Fail(k, "expected a finite number, got " + Reader::Describe(d[i]));
        if (!(v > 0)) rd.Fail(k, "variance must be positive, got " + Num(v));
      } else if (e.find_first_not_of(" \t") == std::string::npos) {
        rd.Fail(k, "empty expression");
      }
      exprs.push_back(e);
    }
    s.noise = NoiseModel(exprs, s.state_names, rd.file(), "system.noise.diagonal");
  } else {
    Eigen::MatrixXd W = rd.Matrix(noise, "system.noise", p, p);
    rd.CheckCovariance(W, noise, "system.noise", true);
    s.noise = NoiseModel(W);
  }

  // Input bounds.
  YAML::Node ib = rd.Required(sys, K, "input_bounds");
  InputBounds& in = pb->input_bounds;
  if (ib.IsMap() && (ib["H"].IsDefined() || ib["c"].IsDefined())) {
    rd.RequireMap(ib, "system.input_bounds", {"H", "c"});
    in.is_box = false;
    in.H = rd.Matrix(rd.Required(ib, "system.input_bounds", "H"), "system.input_bounds.H", -1, m);
    in.c = rd.Vector(rd.Required(ib, "system.input_bounds", "c"), "system.input_bounds.c",
                     static_cast<int>(in.H.rows()));
    std::string why;
    if (!CheckInputPolytope(in.H, in.c, s.input_names, &why)) rd.Fail("system.input_bounds", why);
  } else {
    rd.RequireMap(ib, "system.input_bounds", {"lower", "upper"});
    in.is_box = true;
    in.lower = rd.Vector(rd.Required(ib, "system.input_bounds", "lower"),
                         "system.input_bounds.lower", m, true);
    in.upper = rd.Vector(rd.Required(ib, "system.input_bounds", "upper"),
                         "system.input_bounds.upper", m, true);
    for (int i = 0; i < m; ++i) {
      const std::string k = "system.input_bounds";
      if (!std::isfinite(in.lower(i)) || !std::isfinite(in.upper(i)))
        rd.Fail(k, "input '" + s.input_names[i] + "' is unbounded (bounds must be finite)");
      if (!(in.lower(i) < in.upper(i)))
        rd.Fail(k, (in.lower(i) > in.upper(i) ? "inverted" : "empty") + std::string(" bounds for input '") +
                       s.input_names[i] + "': lower " + Num(in.lower(i)) + ", upper " + Num(in.upper(i)));
    }
    in = InputBounds::Box(in.lower, in.upper);
  }

  // State bounds (the workspace): finite, non-empty.
  YAML::Node sb = rd.Required(sys, K, "state_bounds");
  rd.RequireMap(sb, "system.state_bounds", {"lower", "upper"});
  StateBounds& st = pb->state_bounds;
  st.lower = rd.Vector(rd.Required(sb, "system.state_bounds", "lower"), "system.state_bounds.lower", n, true);
  st.upper = rd.Vector(rd.Required(sb, "system.state_bounds", "upper"), "system.state_bounds.upper", n, true);
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(st.lower(i)) || !std::isfinite(st.upper(i)))
      rd.Fail("system.state_bounds", "state '" + s.state_names[i] +
                                         "' is unbounded (the workspace must be a finite box)");
    if (!(st.lower(i) < st.upper(i)))
      rd.Fail("system.state_bounds",
              (st.lower(i) > st.upper(i) ? "inverted" : "empty") + std::string(" bounds for state '") +
                  s.state_names[i] + "': lower " + Num(st.lower(i)) + ", upper " + Num(st.upper(i)));
  }
}

// The formula nodes of a predicate: its atoms' conjunction, and the disjunction of their
// probabilistic negations.
void BuildPredicateNodes(Problem* pb, Predicate* pred) {
  Formula& f = pb->formula;
  int pos = f.True(), neg = f.False();
  for (int a : pred->atoms) {
    pos = f.And(pos, f.Lit({a, false}));
    neg = f.Or(neg, f.Lit({a, true}));
  }
  pred->node = pos;
  pred->negated_node = neg;
}

void LoadPredicates(const Reader& rd, const YAML::Node& preds, Problem* pb) {
  const std::string K = "predicates";
  rd.RequireMap(preds, K, {});
  const LinearSystem& s = pb->system;
  const int n = s.n();
  for (const auto& kv : preds) {
    const std::string name = kv.first.Scalar();
    const std::string key = K + "." + name;
    if (!IsIdentifier(name)) rd.Fail(key, "'" + name + "' is not a name ([A-Za-z_][A-Za-z0-9_]*)");
    if (kKeywords.count(name)) rd.Fail(key, "'" + name + "' is a keyword and cannot name a predicate");
    const YAML::Node& body = kv.second;
    rd.RequireMap(body, key, {"h", "a", "box", "eps"});
    Predicate pred;
    pred.name = name;
    pred.eps = body["eps"].IsDefined() ? rd.Eps(body["eps"], key + ".eps") : pb->eps;
    const double q = ChanceQuantile(pred.eps);
    const int index = static_cast<int>(pb->predicates.size());
    const bool has_box = body["box"].IsDefined();
    const bool has_half = body["h"].IsDefined() || body["a"].IsDefined();
    if (has_box && has_half) rd.Fail(key, "give either 'box' or 'h' and 'a', not both");
    if (!has_box && !has_half) rd.Fail(key, "missing 'box' or 'h' and 'a'");
    if (has_half) {
      pred.kind = Predicate::Kind::kHalfSpace;
      Atom atom;
      atom.name = name;
      atom.h = rd.Vector(rd.Required(body, key, "h"), key + ".h", n);
      atom.a = rd.Number(rd.Required(body, key, "a"), key + ".a");
      if (atom.h.cwiseAbs().maxCoeff() == 0.0) rd.Fail(key + ".h", "must not be all zeros");
      atom.eps = pred.eps;
      atom.q = q;
      atom.predicate = index;
      pred.atoms.push_back(static_cast<int>(pb->atoms.size()));
      pb->atoms.push_back(atom);
    } else {
      pred.kind = Predicate::Kind::kBox;
      const YAML::Node& box = body["box"];
      const std::string bkey = key + ".box";
      if (!box.IsMap()) rd.Fail(bkey, "expected a mapping from state names to [lower, upper], got " + Reader::Describe(box));
      if (box.size() == 0) rd.Fail(bkey, "box is empty (name at least one state)");
      rd.RequireMap(box, bkey, {});
      pred.box_lower = Eigen::VectorXd::Constant(n, -std::numeric_limits<double>::infinity());
      pred.box_upper = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
      // Faces in state order, so that atom names and indices do not depend on key order.
      std::vector<char> given(n, 0);
      for (const auto& side : box) {
        const std::string state = side.first.Scalar();
        const std::string skey = bkey + "." + state;
        const int i = s.StateIndex(state);
        if (i < 0) {
          std::string list;
          for (const auto& sn : s.state_names) list += (list.empty() ? "" : ", ") + sn;
          rd.Fail(skey, "unknown state '" + state + "' (states: " + list + ")");
        }
        Eigen::VectorXd lu = rd.Vector(side.second, skey, 2, true);
        if (std::isinf(lu(0)) && lu(0) > 0) rd.Fail(skey, "lower bound cannot be +inf");
        if (std::isinf(lu(1)) && lu(1) < 0) rd.Fail(skey, "upper bound cannot be -inf");
        if (lu(0) > lu(1)) rd.Fail(skey, "inverted interval [" + Num(lu(0)) + ", " + Num(lu(1)) + "]");
        if (lu(0) == lu(1)) rd.Fail(skey, "empty interval [" + Num(lu(0)) + ", " + Num(lu(1)) + "]");
        pred.box_lower(i) = lu(0);
        pred.box_upper(i) = lu(1);
        given[i] = 1;
      }
      for (int i = 0; i < n; ++i) {
        if (!given[i]) continue;
        for (int hi = 0; hi < 2; ++hi) {
          const double bound = hi ? pred.box_upper(i) : pred.box_lower(i);
          if (std::isinf(bound)) continue;
          Atom atom;
          atom.name = name + "." + s.state_names[i] + (hi ? ".hi" : ".lo");
          atom.h = Eigen::VectorXd::Zero(n);
          atom.h(i) = hi ? 1.0 : -1.0;  // hi: x_i < upper;  lo: -x_i < -lower
          atom.a = hi ? bound : -bound;
          atom.eps = pred.eps;
          atom.q = q;
          atom.predicate = index;
          pred.atoms.push_back(static_cast<int>(pb->atoms.size()));
          pb->atoms.push_back(atom);
        }
      }
      if (pred.atoms.empty())
        pb->warnings.push_back("predicate '" + name +
                               "' has only infinite bounds: it always holds");
    }
    BuildPredicateNodes(pb, &pred);
    pb->predicates.push_back(std::move(pred));
  }
}

void LoadSolver(const Reader& rd, const YAML::Node& sol, Problem* pb) {
  rd.RequireMap(sol, "solver", {"seed", "time_limit", "max_bound", "samples"});
  SolverSettings& s = pb->solver;
  if (sol["seed"].IsDefined())
    s.seed = static_cast<std::uint64_t>(rd.Integer(sol["seed"], "solver.seed", 0, (1LL << 53)));
  if (sol["time_limit"].IsDefined()) {
    s.time_limit = rd.Number(sol["time_limit"], "solver.time_limit");
    if (!(*s.time_limit > 0)) rd.Fail("solver.time_limit", "must be positive, got " + Num(*s.time_limit));
  }
  if (sol["max_bound"].IsDefined())
    s.max_bound = static_cast<int>(rd.Integer(sol["max_bound"], "solver.max_bound", 1, 100000));
  if (sol["samples"].IsDefined())
    s.samples = static_cast<int>(rd.Integer(sol["samples"], "solver.samples", 1, 1000000000));
}

// A weight: a number (times I) or a size x size matrix, symmetric PSD (strict: PD).
Eigen::MatrixXd Weight(const Reader& rd, const YAML::Node& node, const std::string& key, int size,
                       bool strict) {
  if (node.IsScalar()) {
    const double w = rd.Number(node, key);
    if (strict ? !(w > 0.0) : w < 0.0)
      rd.Fail(key, std::string("must be ") + (strict ? "positive" : "non-negative") + ", got " + Num(w));
    return w * Eigen::MatrixXd::Identity(size, size);
  }
  Eigen::MatrixXd M = rd.Matrix(node, key, size, size);
  rd.CheckCovariance(M, node, key, strict);
  return 0.5 * (M + M.transpose());
}

// The `execution` block (spec-format.md, "Execution"), and the controller it names.
void LoadExecution(const Reader& rd, const YAML::Node& node, Problem* pb) {
  ExecutionSettings& e = pb->execution;
  const int n = pb->system.n(), m = pb->system.m();
  e.state_weight = Eigen::MatrixXd::Identity(n, n);
  e.input_weight = Eigen::MatrixXd::Identity(m, m);
  if (node.IsDefined() && !node.IsNull()) {
    e.given = true;
    rd.RequireMap(node, "execution", {"controller", "state_weight", "input_weight", "chance", "noise"});
    if (node["controller"].IsDefined()) {
      const std::string c = rd.String(node["controller"], "execution.controller");
      if (c != "lqr") rd.Fail("execution.controller", "unknown controller '" + c + "' (expected: lqr)");
    }
    if (node["state_weight"].IsDefined())
      e.state_weight = Weight(rd, node["state_weight"], "execution.state_weight", n, false);
    if (node["input_weight"].IsDefined())
      e.input_weight = Weight(rd, node["input_weight"], "execution.input_weight", m, true);
    if (node["chance"].IsDefined()) {
      const std::string c = rd.String(node["chance"], "execution.chance");
      if (c == "mlo") e.chance = ExecutionSettings::Chance::kMlo;
      else if (c == "closed_loop") e.chance = ExecutionSettings::Chance::kClosedLoop;
      else rd.Fail("execution.chance", "unknown chance '" + c + "' (expected: mlo, closed_loop)");
    }
    if (node["noise"].IsDefined()) {
      const std::string w = rd.String(node["noise"], "execution.noise");
      if (w == "nominal") e.noise = ExecutionSettings::Noise::kNominal;
      else if (w == "expected") e.noise = ExecutionSettings::Noise::kExpected;
      else rd.Fail("execution.noise", "unknown noise '" + w + "' (expected: nominal, expected)");
      if (e.noise == ExecutionSettings::Noise::kExpected && !e.closed_loop())
        rd.Fail("execution.noise", "expected needs chance: closed_loop (under mlo the noise is "
                                   "always at the planned means)");
    }
  }
  std::optional<LqrController> lqr =
      SolveLqr(pb->system.A, pb->system.B, e.state_weight, e.input_weight);
  if (lqr) e.gain = lqr->gain;
  if (!lqr && e.closed_loop()) {
    std::string why;
    if (IsStabilizable(pb->system.A, pb->system.B, &why))
      why = "the discrete algebraic Riccati equation has no stabilizing solution for these weights";
    rd.Fail("execution", why + "; closed-loop chances are undefined (use chance: mlo)");
  }
}

Problem Build(const YAML::Node& root, const std::string& file) {
  Reader rd(file);
  if (!root.IsDefined() || root.IsNull()) rd.Fail("", "spec is empty");
  if (!root.IsMap()) rd.Fail("", "expected a mapping at the top level, got " + Reader::Describe(root));
  rd.RequireMap(root, "", {"name", "description", "system", "initial", "eps", "predicates", "formula", "solver",
                           "execution"});
  Problem pb;
  pb.source = file;
  pb.name = rd.String(rd.Required(root, "", "name"), "name");
  if (pb.name.empty()) rd.Fail("name", "must not be empty");
  if (root["description"].IsDefined() && !root["description"].IsNull())
    pb.description = rd.String(root["description"], "description");
  LoadSystem(rd, rd.Required(root, "", "system"), &pb);
  const int n = pb.system.n();

  YAML::Node init = rd.Required(root, "", "initial");
  rd.RequireMap(init, "initial", {"mean", "covariance"});
  pb.initial.mean = rd.Vector(rd.Required(init, "initial", "mean"), "initial.mean", n);
  const YAML::Node covariance = rd.Required(init, "initial", "covariance");
  pb.initial.covariance = rd.Matrix(covariance, "initial.covariance", n, n);
  rd.CheckCovariance(pb.initial.covariance, covariance, "initial.covariance", false);
  pb.initial.covariance = 0.5 * (pb.initial.covariance + pb.initial.covariance.transpose()).eval();
  int out = -1;
  if (!pb.state_bounds.Contains(pb.initial.mean, &out))
    rd.Fail("initial.mean", "state '" + pb.system.state_names[out] + "' = " +
                                Num(pb.initial.mean(out)) + " is outside state_bounds [" +
                                Num(pb.state_bounds.lower(out)) + ", " +
                                Num(pb.state_bounds.upper(out)) + "]");
  // The noise model must be usable at the initial state (catches e.g. a negative constant).
  pb.system.noise.Evaluate(pb.initial.mean);

  if (root["eps"].IsDefined()) pb.eps = rd.Eps(root["eps"], "eps");
  LoadPredicates(rd, rd.Required(root, "", "predicates"), &pb);

  pb.formula_text = rd.String(rd.Required(root, "", "formula"), "formula");
  FormulaParseError err;
  auto lookup = [&pb](const std::string& name, bool negated, Formula&) {
    int i = pb.PredicateIndex(name);
    if (i < 0) return -1;
    return negated ? pb.predicates[i].negated_node : pb.predicates[i].node;
  };
  if (!ParseFormula(pb.formula_text, lookup, &pb.formula, &err)) rd.Fail("formula", err.message);

  // Warnings: predicates that the formula does not use.
  std::set<int> used_atoms;
  for (const Literal& l : pb.formula.LiteralsUnder(pb.formula.root())) used_atoms.insert(l.atom);
  for (const Predicate& p : pb.predicates) {
    bool used = false;
    for (int a : p.atoms) used = used || used_atoms.count(a);
    if (!used && !p.atoms.empty())
      pb.warnings.push_back("predicate '" + p.name + "' is not used by the formula");
  }
  // Warning: state units far apart (docs/semantics.md, "Units"). The verdicts stay sound, but
  // the search works in the spec's units: with the widths of the state bounds 1e16 or more
  // apart, benchmarks/units_limit.py measured solve failing to find plans it finds otherwise.
  {
    double lo = INFINITY, hi = 0.0;
    int ilo = -1, ihi = -1;
    for (int i = 0; i < pb.system.n(); ++i) {
      const double w = pb.state_bounds.upper(i) - pb.state_bounds.lower(i);
      if (!(w > 0) || !std::isfinite(w)) continue;
      if (w < lo) lo = w, ilo = i;
      if (w > hi) hi = w, ihi = i;
    }
    if (ilo >= 0 && hi / lo >= 1e16)
      pb.warnings.push_back("the widths of the state bounds of '" + pb.system.state_names[ihi] + "' and '" +
                            pb.system.state_names[ilo] + "' are " + Num(hi / lo) +
                            " apart: the search may not find plans in such units (docs/semantics.md, \"Units\")");
  }
  if (root["solver"].IsDefined() && !root["solver"].IsNull()) LoadSolver(rd, root["solver"], &pb);
  LoadExecution(rd, root["execution"], &pb);
  return pb;
}

}  // namespace

Problem ParseSpec(const std::string& yaml_text, const std::string& file_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp's own message for this is "bad file".
    throw SpecError(file_name, "line " + std::to_string(e.mark.line + 1) + ", column " +
                                   std::to_string(e.mark.column + 1),
                    "YAML syntax error: nested deeper than " + std::to_string(e.depth()) +
                        " levels");
  } catch (const YAML::ParserException& e) {
    throw SpecError(file_name, "line " + std::to_string(e.mark.line + 1) + ", column " +
                                   std::to_string(e.mark.column + 1),
                    "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw SpecError(file_name, "", "YAML error: " + e.msg);
  }
  try {
    return Build(root, file_name);
  } catch (const YAML::Exception& e) {
    // Defensive: yaml-cpp throws on some malformed structures during access.
    throw SpecError(file_name, e.mark.is_null() ? "" : "line " + std::to_string(e.mark.line + 1),
                    "malformed YAML: " + e.msg);
  }
}

Problem LoadSpec(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SpecError(path, "", "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw SpecError(path, "", "cannot read file");
  return ParseSpec(ss.str(), path);
}

}  // namespace idprtl
