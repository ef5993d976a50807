// Plan files (idprtl-plan/1) with nlohmann-json. Numbers are written with %.17g so that
// they round-trip exactly; non-finite numbers are refused on reading.

#include <sys/stat.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "idprtl/belief.h"
#include "idprtl/control.h"
#include "idprtl/covariance_tests.h"
#include "idprtl/error.h"
#include "idprtl/plan.h"

namespace idprtl {

using nlohmann::json;

const char* ToString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kFeasible: return "feasible";
    case PlanStatus::kInfeasible: return "infeasible";
    case PlanStatus::kUnknown: return "unknown";
  }
  return "unknown";
}

std::vector<Belief> SimulatePlan(const Problem& problem, const std::vector<Eigen::VectorXd>& inputs) {
  return SimulatePlan(BeliefDynamics(problem), problem.initial, inputs);
}

std::vector<Belief> SimulatePlan(const BeliefDynamics& dynamics, const Belief& initial,
                                 const std::vector<Eigen::VectorXd>& inputs) {
  std::vector<Belief> out;
  out.reserve(inputs.size() + 1);
  out.push_back(initial);
  for (const auto& u : inputs) out.push_back(dynamics.Step(out.back(), u));
  return out;
}

namespace {

// Writes JSON by hand for the numeric arrays, so every double is printed as %.17g prints it:
// std::to_chars with precision 17 in the general format is specified "as if by printf" with
// %.17g in the C locale, the same characters, several times faster (a 128-state team's 54 MB
// plan file took about 2 s with snprintf).
class Writer {
 public:
  std::string Number(double v) {
    std::string s;
    Append(&s, v);
    return s;
  }
  std::string Vec(const Eigen::VectorXd& v) {
    std::string s;
    AppendVec(&s, v.data(), v.size(), 1);
    return s;
  }
  std::string Mat(const Eigen::MatrixXd& m) {
    std::string s = "[";
    s.reserve(static_cast<size_t>(m.size()) * 24 + 4 * static_cast<size_t>(m.rows()) + 2);
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (i) s += ", ";
      AppendVec(&s, m.data() + i, m.cols(), m.rows());  // column-major: row i's stride is rows()
    }
    return s + "]";
  }

 private:
  static void Append(std::string* s, double v) {
    if (!std::isfinite(v)) {
      *s += "null";
      return;
    }
    char buf[40];
    const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
    s->append(buf, r.ptr);
  }
  static void AppendVec(std::string* s, const double* data, Eigen::Index size, Eigen::Index stride) {
    *s += "[";
    for (Eigen::Index i = 0; i < size; ++i) {
      if (i) *s += ", ";
      Append(s, data[i * stride]);
    }
    *s += "]";
  }
};

std::string Str(const std::string& s) { return json(s).dump(); }

}  // namespace

std::string PlanFileToJson(const PlanFile& f) {
  Writer w;
  std::ostringstream os;
  os << "{\n";
  os << "  \"format\": " << Str(f.format) << ",\n";
  os << "  \"spec\": " << Str(f.spec) << ",\n";
  os << "  \"status\": " << Str(ToString(f.status)) << ",\n";
  os << "  \"reason\": " << Str(f.reason) << ",\n";
  if (!f.proof.empty()) {
    os << "  \"proof\": " << Str(f.proof) << ",\n";
    os << "  \"proof_detail\": " << Str(f.proof_detail) << ",\n";
  }
  os << "  \"formula\": " << Str(f.formula) << ",\n";
  os << "  \"discrete_path\": {\n    \"cells\": [";
  for (size_t i = 0; i < f.discrete_cells.size(); ++i) {
    os << (i ? ",\n      " : "\n      ") << json(f.discrete_cells[i]).dump();
  }
  os << (f.discrete_cells.empty() ? "" : "\n    ") << "],\n";
  os << "    \"loop\": " << (f.discrete_loop ? std::to_string(*f.discrete_loop) : "null") << "\n  },\n";
  if (f.plan) {
    const Plan& p = *f.plan;
    os << "  \"plan\": {\n";
    os << "    \"steps\": " << p.steps() << ",\n";
    os << "    \"loop_start\": " << (p.loop_start ? std::to_string(*p.loop_start) : "null") << ",\n";
    os << "    \"inputs\": [";
    for (size_t i = 0; i < p.inputs.size(); ++i) os << (i ? ",\n      " : "\n      ") << w.Vec(p.inputs[i]);
    os << (p.inputs.empty() ? "" : "\n    ") << "],\n";
    if (!p.beliefs.empty()) {  // the stated beliefs are optional: omitted when not known
      os << "    \"means\": [";
      for (size_t i = 0; i < p.beliefs.size(); ++i) os << (i ? ",\n      " : "\n      ") << w.Vec(p.beliefs[i].mean);
      os << "\n    ],\n";
      os << "    \"covariances\": [";
      for (size_t i = 0; i < p.beliefs.size(); ++i)
        os << (i ? ",\n      " : "\n      ") << w.Mat(p.beliefs[i].covariance);
      os << "\n    ],\n";
    }
    if (p.feedback_gain) os << "    \"feedback_gain\": " << w.Mat(*p.feedback_gain) << ",\n";
    auto matrices = [&](const char* key, const std::vector<Eigen::MatrixXd>& list) {
      if (list.empty()) return;
      os << "    \"" << key << "\": [";
      for (size_t i = 0; i < list.size(); ++i) os << (i ? ",\n      " : "\n      ") << w.Mat(list[i]);
      os << "\n    ],\n";
    };
    matrices("estimate_covariances", p.estimates);
    matrices("expected_covariances", p.expected_covariances);
    matrices("expected_estimate_covariances", p.expected_estimates);
    os << "    \"cells\": " << json(p.cells).dump() << "\n";
    os << "  },\n";
  }
  const PlanStats& s = f.stats;
  os << "  \"stats\": {\"bound\": " << s.bound << ", \"iterations\": " << s.iterations
     << ", \"tree_nodes\": " << s.tree_nodes << ", \"bmc_seconds\": " << w.Number(s.bmc_seconds)
     << ", \"search_seconds\": " << w.Number(s.search_seconds)
     << ", \"total_seconds\": " << w.Number(s.total_seconds);
  if (!s.stage.empty()) os << ", \"stage\": " << json(s.stage).dump();
  if (!s.convex_program.empty()) os << ", \"convex_program\": " << json(s.convex_program).dump();
  if (s.horizon_milps > 0) os << ", \"horizon_milps\": " << s.horizon_milps;
  if (s.convex_seconds > 0) os << ", \"convex_seconds\": " << w.Number(s.convex_seconds);
  if (s.refinements > 0) os << ", \"refinements\": " << s.refinements;
  if (s.emptiness_seconds > 0) os << ", \"emptiness_seconds\": " << w.Number(s.emptiness_seconds);
  if (s.restarts > 0) os << ", \"restarts\": " << s.restarts;
  if (s.retried_paths > 0) os << ", \"retried_paths\": " << s.retried_paths;
  if (s.proof_thread_seconds > 0) os << ", \"proof_thread_seconds\": " << w.Number(s.proof_thread_seconds);
  if (s.certificate_seconds > 0) os << ", \"certificate_seconds\": " << w.Number(s.certificate_seconds);
  if (s.other_seconds > 0) os << ", \"other_seconds\": " << w.Number(s.other_seconds);
  if (s.decomposition_groups > 0)
    os << ", \"decomposition_groups\": " << s.decomposition_groups << ", \"decomposed\": " << (s.decomposed ? "true" : "false");
  os << "}" << (f.certificate ? "," : "") << "\n";
  if (f.certificate) {
    const StatisticalCertificateRecord& c = *f.certificate;
    auto task = [&](const FlownTask& t) {
      return "{\"successes\": " + std::to_string(t.successes) + ", \"trials\": " + std::to_string(t.trials) +
             ", \"ci95\": [" + w.Number(t.low) + ", " + w.Number(t.high) + "]}";
    };
    os << "  \"statistical_certificate\": {\"runs\": " << c.runs << ", \"seed\": " << c.seed
       << ", \"beta\": " << w.Number(c.beta) << ", \"relied_pairs\": " << c.relied_pairs
       << ",\n    \"worst_pair\": {\"literal\": " << Str(c.worst_literal) << ", \"position\": " << c.worst_position
       << ", \"successes\": " << c.worst_successes << "}, \"worst_pair_lower_bound\": "
       << w.Number(c.worst_pair_lower_bound) << ",\n    \"task_success\": {\"laps\": " << c.laps
       << ", \"one_lap\": " << task(c.one_lap) << ", \"all_laps\": " << task(c.all_laps) << "},\n"
       << "    \"rounds\": " << c.rounds << ", \"tightened\": [";
    for (size_t i = 0; i < c.tightened.size(); ++i)
      os << (i ? ", " : "") << "{\"atom\": " << Str(c.tightened[i].first) << ", \"eps\": " << w.Number(c.tightened[i].second) << "}";
    os << "]}\n";
  }
  os << "}\n";
  return os.str();
}

void WriteFileAtomically(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  fs::path target(path);
  fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  // Built by appending: g++ 12 warns (-Wrestrict, a false positive) on "." + std::string&&.
  std::string hidden = ".";
  hidden += target.filename().string();
  hidden += ".tmpXXXXXX";
  std::string tmpl = (dir / hidden).string();
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  int fd = mkstemp(name.data());
  if (fd < 0) throw SpecError(path, "", "cannot write file (cannot create a temporary file in '" + dir.string() + "')");
  const char* p = text.data();
  size_t left = text.size();
  bool ok = true;
  while (left > 0) {
    ssize_t k = ::write(fd, p, left);
    if (k <= 0) { ok = false; break; }
    p += k;
    left -= static_cast<size_t>(k);
  }
  if (::fsync(fd) != 0) ok = false;
  if (::close(fd) != 0) ok = false;
  if (ok) ::chmod(name.data(), 0644);
  if (!ok || std::rename(name.data(), path.c_str()) != 0) {
    std::remove(name.data());
    throw SpecError(path, "", "cannot write file");
  }
}

void WritePlanFile(const PlanFile& file, const std::string& path) {
  WriteFileAtomically(path, PlanFileToJson(file));
}

namespace {

class JsonReader {
 public:
  explicit JsonReader(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void Fail(const std::string& key, const std::string& why) const {
    throw SpecError(file_, key, why);
  }
  double Number(const json& j, const std::string& key) const {
    if (!j.is_number()) Fail(key, "expected a number");
    double v = j.get<double>();
    if (!std::isfinite(v)) Fail(key, "expected a finite number");
    return v;
  }
  Eigen::VectorXd Vec(const json& j, const std::string& key, int size) const {
    if (!j.is_array()) Fail(key, "expected a list of numbers");
    if (size >= 0 && static_cast<int>(j.size()) != size)
      Fail(key, "expected " + std::to_string(size) + " numbers, got " + std::to_string(j.size()));
    Eigen::VectorXd v(j.size());
    for (size_t i = 0; i < j.size(); ++i) v(i) = Number(j[i], key + "[" + std::to_string(i) + "]");
    return v;
  }
  Eigen::MatrixXd Mat(const json& j, const std::string& key, int rows, int cols) const {
    if (!j.is_array() || static_cast<int>(j.size()) != rows)
      Fail(key, "expected a " + std::to_string(rows) + " x " + std::to_string(cols) + " matrix");
    // The shape first: rows x cols is allocated only when the text holds that many numbers
    // (a list of n empty rows would otherwise ask for n x n doubles from 3 n bytes of text).
    for (int i = 0; i < rows; ++i) (void)Vec(j[i], key + "[" + std::to_string(i) + "]", cols);
    Eigen::MatrixXd m(rows, cols);
    for (int i = 0; i < rows; ++i) m.row(i) = Vec(j[i], key + "[" + std::to_string(i) + "]", cols).transpose();
    return m;
  }
  std::optional<int> OptIndex(const json& j, const std::string& key) const {
    if (j.is_null()) return std::nullopt;
    if (!j.is_number_integer()) Fail(key, "expected an integer or null");
    long long v = j.get<long long>();
    if (v < 0 || v > (1LL << 30)) Fail(key, "out of range");
    return static_cast<int>(v);
  }

 private:
  std::string file_;
};

// Plan format 1.1, `statistical_certificate` (plan.h): every key required, of its type and range.
StatisticalCertificateRecord ReadCertificate(const JsonReader& rd, const json& c, const PlanFile& f) {
  const std::string base = "statistical_certificate";
  if (!c.is_object()) rd.Fail(base, "expected an object");
  if (f.status != PlanStatus::kFeasible) rd.Fail(base, "present, but the status is not feasible");
  auto get = [&](const json& o, const std::string& k, const std::string& path) -> const json& {
    if (!o.contains(k)) rd.Fail(path + "." + k, "missing");
    return o[k];
  };
  auto integer = [&](const json& v, const std::string& key, long long lo, long long hi) {
    if (!v.is_number_integer()) rd.Fail(key, "expected an integer");
    const bool out = v.is_number_unsigned()
                         ? v.get<unsigned long long>() > static_cast<unsigned long long>(hi) ||
                               (lo > 0 && v.get<unsigned long long>() < static_cast<unsigned long long>(lo))
                         : (v.get<long long>() < lo || v.get<long long>() > hi);
    if (out)
      rd.Fail(key, "out of range (" + std::to_string(lo) + ".." + std::to_string(hi) + ")");
    return v.get<long long>();
  };
  auto fraction = [&](const json& v, const std::string& key) {
    const double x = rd.Number(v, key);
    if (x < 0.0 || x > 1.0) rd.Fail(key, "expected a number in [0, 1]");
    return x;
  };
  StatisticalCertificateRecord r;
  r.runs = static_cast<int>(integer(get(c, "runs", base), base + ".runs", 100, 1000000));
  const json& seed = get(c, "seed", base);
  if (!seed.is_number_unsigned() && !(seed.is_number_integer() && seed.get<long long>() >= 0))
    rd.Fail(base + ".seed", "expected a non-negative integer");
  r.seed = seed.get<std::uint64_t>();
  r.beta = rd.Number(get(c, "beta", base), base + ".beta");
  if (!(r.beta > 0.0 && r.beta < 0.5)) rd.Fail(base + ".beta", "expected a number in (0, 0.5)");
  r.relied_pairs = static_cast<int>(integer(get(c, "relied_pairs", base), base + ".relied_pairs", 0, 1LL << 30));
  const json& w = get(c, "worst_pair", base);
  const std::string wk = base + ".worst_pair";
  if (!w.is_object()) rd.Fail(wk, "expected an object");
  const json& lit = get(w, "literal", wk);
  if (!lit.is_string()) rd.Fail(wk + ".literal", "expected text");
  r.worst_literal = lit.get<std::string>();
  r.worst_position = static_cast<int>(integer(get(w, "position", wk), wk + ".position", -1, 1LL << 30));
  r.worst_successes = integer(get(w, "successes", wk), wk + ".successes", 0, r.runs);
  r.worst_pair_lower_bound = fraction(get(c, "worst_pair_lower_bound", base), base + ".worst_pair_lower_bound");
  const json& t = get(c, "task_success", base);
  const std::string tk = base + ".task_success";
  if (!t.is_object()) rd.Fail(tk, "expected an object");
  r.laps = static_cast<int>(integer(get(t, "laps", tk), tk + ".laps", 0, 1LL << 30));
  auto task = [&](const std::string& k) {
    const json& o = get(t, k, tk);
    const std::string ok = tk + "." + k;
    if (!o.is_object()) rd.Fail(ok, "expected an object");
    FlownTask ft;
    ft.trials = integer(get(o, "trials", ok), ok + ".trials", 1, r.runs);
    if (ft.trials != r.runs) rd.Fail(ok + ".trials", "expected the runs (" + std::to_string(r.runs) + ")");
    ft.successes = integer(get(o, "successes", ok), ok + ".successes", 0, ft.trials);
    const json& ci = get(o, "ci95", ok);
    if (!ci.is_array() || ci.size() != 2) rd.Fail(ok + ".ci95", "expected [low, high]");
    ft.low = fraction(ci[0], ok + ".ci95[0]");
    ft.high = fraction(ci[1], ok + ".ci95[1]");
    if (ft.low > ft.high) rd.Fail(ok + ".ci95", "low above high");
    return ft;
  };
  r.one_lap = task("one_lap");
  r.all_laps = task("all_laps");
  r.rounds = static_cast<int>(integer(get(c, "rounds", base), base + ".rounds", 1, 1000));
  const json& tl = get(c, "tightened", base);
  if (!tl.is_array()) rd.Fail(base + ".tightened", "expected a list");
  for (size_t i = 0; i < tl.size(); ++i) {
    const std::string ik = base + ".tightened[" + std::to_string(i) + "]";
    if (!tl[i].is_object()) rd.Fail(ik, "expected an object");
    const json& a = get(tl[i], "atom", ik);
    if (!a.is_string()) rd.Fail(ik + ".atom", "expected text");
    const double e = rd.Number(get(tl[i], "eps", ik), ik + ".eps");
    if (!(e > 0.0 && e < 1.0)) rd.Fail(ik + ".eps", "expected a number in (0, 1)");
    r.tightened.emplace_back(a.get<std::string>(), e);
  }
  return r;
}

}  // namespace

PlanFile ParsePlanFile(const std::string& text, const std::string& file_name) {
  JsonReader rd(file_name);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw SpecError(file_name, "", std::string("JSON syntax error: ") + e.what());
  } catch (const json::exception& e) {  // out_of_range.406: a number beyond double, 1e400
    throw SpecError(file_name, "", std::string("malformed JSON: ") + e.what());
  }
  try {
    if (!j.is_object()) rd.Fail("", "expected a JSON object");
    PlanFile f;
    if (!j.contains("format") || !j["format"].is_string()) rd.Fail("format", "missing or not text");
    f.format = j["format"].get<std::string>();
    if (f.format != "idprtl-plan/1") rd.Fail("format", "unsupported format '" + f.format + "' (expected idprtl-plan/1)");
    if (j.contains("spec") && j["spec"].is_string()) f.spec = j["spec"].get<std::string>();
    if (!j.contains("status") || !j["status"].is_string()) rd.Fail("status", "missing or not text");
    const std::string st = j["status"].get<std::string>();
    if (st == "feasible") f.status = PlanStatus::kFeasible;
    else if (st == "infeasible") f.status = PlanStatus::kInfeasible;
    else if (st == "unknown") f.status = PlanStatus::kUnknown;
    else rd.Fail("status", "unknown status '" + st + "'");
    if (j.contains("reason") && j["reason"].is_string()) f.reason = j["reason"].get<std::string>();
    if (j.contains("proof") && j["proof"].is_string()) f.proof = j["proof"].get<std::string>();
    if (j.contains("proof_detail") && j["proof_detail"].is_string())
      f.proof_detail = j["proof_detail"].get<std::string>();
    if (j.contains("formula") && j["formula"].is_string()) f.formula = j["formula"].get<std::string>();
    if (j.contains("discrete_path") && j["discrete_path"].is_object()) {
      const json& d = j["discrete_path"];
      if (d.contains("cells") && d["cells"].is_array())
        for (size_t i = 0; i < d["cells"].size(); ++i) {
          const json& c = d["cells"][i];
          if (!c.is_array()) rd.Fail("discrete_path.cells[" + std::to_string(i) + "]", "expected a list of names");
          std::vector<std::string> names;
          for (const json& s : c) {
            if (!s.is_string()) rd.Fail("discrete_path.cells[" + std::to_string(i) + "]", "expected a list of names");
            names.push_back(s.get<std::string>());
          }
          f.discrete_cells.push_back(std::move(names));
        }
      if (d.contains("loop")) f.discrete_loop = rd.OptIndex(d["loop"], "discrete_path.loop");
    }
    if (j.contains("plan") && !j["plan"].is_null()) {
      const json& p = j["plan"];
      if (!p.is_object()) rd.Fail("plan", "expected an object");
      Plan plan;
      if (!p.contains("inputs") || !p["inputs"].is_array()) rd.Fail("plan.inputs", "missing or not a list");
      const json& in = p["inputs"];
      int m = -1;
      for (size_t i = 0; i < in.size(); ++i) {
        Eigen::VectorXd u = rd.Vec(in[i], "plan.inputs[" + std::to_string(i) + "]", m);
        m = static_cast<int>(u.size());
        plan.inputs.push_back(std::move(u));
      }
      const int H = static_cast<int>(plan.inputs.size());
      if (p.contains("steps") && !p["steps"].is_null()) {
        if (!p["steps"].is_number_integer() || p["steps"].get<long long>() != H)
          rd.Fail("plan.steps", "does not match the number of inputs (" + std::to_string(H) + ")");
      }
      if (p.contains("loop_start")) plan.loop_start = rd.OptIndex(p["loop_start"], "plan.loop_start");
      // The stated beliefs: optional, but when present they must be well formed.
      // Both empty lists: not stated (what 1.0 writers wrote for a plan without beliefs).
      const bool both_empty = p.contains("means") && p.contains("covariances") &&
                              p["means"].is_array() && p["means"].empty() &&
                              p["covariances"].is_array() && p["covariances"].empty();
      const bool has_means = p.contains("means") && !both_empty;
      const bool has_covs = p.contains("covariances") && !both_empty;
      if (has_means || has_covs) {
        if (!has_means) rd.Fail("plan.means", "missing (the plan states covariances)");
        if (!has_covs) rd.Fail("plan.covariances", "missing (the plan states means)");
        const json& ms = p["means"];
        const json& cs = p["covariances"];
        if (!ms.is_array()) rd.Fail("plan.means", "expected a list of " + std::to_string(H + 1) + " rows (steps + 1)");
        if (!cs.is_array()) rd.Fail("plan.covariances", "expected a list of " + std::to_string(H + 1) + " matrices (steps + 1)");
        if (static_cast<int>(ms.size()) != H + 1) rd.Fail("plan.means", "expected " + std::to_string(H + 1) + " rows (steps + 1), got " + std::to_string(ms.size()));
        if (cs.size() != ms.size()) rd.Fail("plan.covariances", "expected " + std::to_string(H + 1) + " matrices (steps + 1), got " + std::to_string(cs.size()));
        int n = -1;
        for (size_t i = 0; i < ms.size(); ++i) {
          Belief b;
          b.mean = rd.Vec(ms[i], "plan.means[" + std::to_string(i) + "]", n);
          n = static_cast<int>(b.mean.size());
          if (n == 0) rd.Fail("plan.means[" + std::to_string(i) + "]", "expected at least one number");
          b.covariance = rd.Mat(cs[i], "plan.covariances[" + std::to_string(i) + "]", n, n);
          plan.beliefs.push_back(std::move(b));
        }
      }
      if (p.contains("feedback_gain")) {
        const json& g = p["feedback_gain"];
        if (!g.is_array() || g.empty() || !g[0].is_array() || g[0].empty())
          rd.Fail("plan.feedback_gain", "expected a matrix (a list of rows)");
        plan.feedback_gain = rd.Mat(g, "plan.feedback_gain", static_cast<int>(g.size()),
                                    static_cast<int>(g[0].size()));
      }
      // Lists of H + 1 square matrices (D, and S~ and D~ of the expected noise).
      auto matrices = [&](const std::string& key, std::vector<Eigen::MatrixXd>* out) {
        if (!p.contains(key)) return;
        const json& ds = p[key];
        if (!ds.is_array() || static_cast<int>(ds.size()) != H + 1)
          rd.Fail("plan." + key, "expected a list of " + std::to_string(H + 1) + " matrices (steps + 1)");
        int n = plan.beliefs.empty() ? -1 : static_cast<int>(plan.beliefs[0].mean.size());
        if (n < 0) n = ds[0].is_array() ? static_cast<int>(ds[0].size()) : 0;
        if (n == 0) rd.Fail("plan." + key + "[0]", "expected a square matrix");
        for (size_t i = 0; i < ds.size(); ++i)
          out->push_back(rd.Mat(ds[i], "plan." + key + "[" + std::to_string(i) + "]", n, n));
      };
      matrices("estimate_covariances", &plan.estimates);
      matrices("expected_covariances", &plan.expected_covariances);
      matrices("expected_estimate_covariances", &plan.expected_estimates);
      if (p.contains("cells") && p["cells"].is_array())
        for (size_t i = 0; i < p["cells"].size(); ++i) {
          const json& c = p["cells"][i];
          if (!c.is_number_integer()) rd.Fail("plan.cells[" + std::to_string(i) + "]", "expected an integer");
          const bool fits = c.is_number_unsigned() ? c.get<unsigned long long>() <= 2147483647ULL
                                                   : c.get<long long>() >= -2147483648LL &&
                                                         c.get<long long>() <= 2147483647LL;
          if (!fits) rd.Fail("plan.cells[" + std::to_string(i) + "]", "out of range");
          plan.cells.push_back(c.get<int>());
        }
      f.plan = std::move(plan);
    }
    if (j.contains("stats") && j["stats"].is_object()) {
      const json& s = j["stats"];
      auto num = [&](const char* k, double d) { return s.contains(k) && s[k].is_number() ? s[k].get<double>() : d; };
      // Counts: a number outside the integer type is out of range (its cast would be undefined).
      auto count = [&](const char* k, double limit) {
        const double v = num(k, 0);
        if (!(std::abs(v) < limit)) rd.Fail(std::string("stats.") + k, "out of range");
        return v;
      };
      constexpr double kInt = 2147483648.0, kLongLong = 9223372036854775808.0;
      f.stats.bound = static_cast<int>(count("bound", kInt));
      f.stats.iterations = static_cast<int>(count("iterations", kInt));
      f.stats.tree_nodes = static_cast<long long>(count("tree_nodes", kLongLong));
      f.stats.bmc_seconds = num("bmc_seconds", 0);
      f.stats.search_seconds = num("search_seconds", 0);
      f.stats.total_seconds = num("total_seconds", 0);
      if (s.contains("stage") && s["stage"].is_string()) f.stats.stage = s["stage"].get<std::string>();
      f.stats.convex_seconds = num("convex_seconds", 0);
      if (s.contains("convex_program") && s["convex_program"].is_string())
        f.stats.convex_program = s["convex_program"].get<std::string>();
      f.stats.horizon_milps = static_cast<int>(count("horizon_milps", kInt));
      f.stats.refinements = static_cast<int>(count("refinements", kInt));
      f.stats.emptiness_seconds = num("emptiness_seconds", 0);
      f.stats.restarts = static_cast<int>(count("restarts", kInt));
      f.stats.retried_paths = static_cast<int>(count("retried_paths", kInt));
      f.stats.proof_thread_seconds = num("proof_thread_seconds", 0);
      f.stats.certificate_seconds = num("certificate_seconds", 0);
      f.stats.other_seconds = num("other_seconds", 0);
      f.stats.decomposition_groups = static_cast<int>(count("decomposition_groups", kInt));
      if (s.contains("decomposed") && s["decomposed"].is_boolean()) f.stats.decomposed = s["decomposed"].get<bool>();
    }
    if (j.contains("statistical_certificate")) f.certificate = ReadCertificate(rd, j["statistical_certificate"], f);
    return f;
  } catch (const json::exception& e) {
    throw SpecError(file_name, "", std::string("malformed plan file: ") + e.what());
  }
}

namespace {

double RelDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

std::string Num6(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

}  // namespace

void AttachEstimates(const Problem& problem, Plan* plan) {
  const ChanceModel chance(problem);
  plan->feedback_gain = chance.gain();
  if (plan->beliefs.empty()) plan->beliefs = SimulatePlan(problem, plan->inputs);
  plan->estimates = chance.EstimateCovariances(plan->beliefs);
  ExpectedNoiseCovariances expected = ComputeExpectedNoiseCovariances(problem, plan->beliefs);
  plan->expected_covariances = std::move(expected.S);
  plan->expected_estimates = std::move(expected.D);
}

void CheckPlanFitsProblem(const Problem& pb, const Plan& plan, const std::string& file) {
  const int H = plan.steps(), m = pb.system.m(), n = pb.system.n();
  for (int k = 0; k < H; ++k) {
    const std::string key = "plan.inputs[" + std::to_string(k) + "]";
    if (plan.inputs[k].size() != m)
      throw SpecError(file, key,
                      "expected " + std::to_string(m) + " inputs (the spec's), got " +
                          std::to_string(plan.inputs[k].size()));
    if (!plan.inputs[k].allFinite()) throw SpecError(file, key, "not finite");
  }
  if (!plan.beliefs.empty()) {
    if (static_cast<int>(plan.beliefs.size()) != H + 1)
      throw SpecError(file, "plan.means", "expected " + std::to_string(H + 1) + " rows (steps + 1)");
    for (int k = 0; k <= H; ++k) {
      const Belief& b = plan.beliefs[k];
      if (b.mean.size() != n)
        throw SpecError(file, "plan.means[" + std::to_string(k) + "]",
                        "expected " + std::to_string(n) + " states (the spec's), got " +
                            std::to_string(b.mean.size()));
      if (b.covariance.rows() != n || b.covariance.cols() != n)
        throw SpecError(file, "plan.covariances[" + std::to_string(k) + "]",
                        "expected a " + std::to_string(n) + " x " + std::to_string(n) + " matrix");
      if (!b.mean.allFinite())
        throw SpecError(file, "plan.means[" + std::to_string(k) + "]", "not finite");
      if (!b.covariance.allFinite())
        throw SpecError(file, "plan.covariances[" + std::to_string(k) + "]", "not finite");
    }
  }
  if (plan.feedback_gain && (plan.feedback_gain->rows() != m || plan.feedback_gain->cols() != n))
    throw SpecError(file, "plan.feedback_gain",
                    "expected a " + std::to_string(m) + " x " + std::to_string(n) + " matrix");
  auto shapes = [&](const std::string& key, const std::vector<Eigen::MatrixXd>& list) {
    if (list.empty()) return;
    if (static_cast<int>(list.size()) != H + 1)
      throw SpecError(file, "plan." + key, "expected " + std::to_string(H + 1) + " matrices (steps + 1)");
    for (int k = 0; k <= H; ++k)
      if (list[k].rows() != n || list[k].cols() != n || !list[k].allFinite())
        throw SpecError(file, "plan." + key + "[" + std::to_string(k) + "]",
                        "expected a finite " + std::to_string(n) + " x " + std::to_string(n) +
                            " matrix");
  };
  shapes("estimate_covariances", plan.estimates);
  shapes("expected_covariances", plan.expected_covariances);
  shapes("expected_estimate_covariances", plan.expected_estimates);
  if (!pb.execution.closed_loop()) return;
  // closed_loop: the plan must carry F and D, and they must be the recomputed ones.
  const ChanceModel chance(pb);
  if (!plan.feedback_gain)
    throw SpecError(file, "plan.feedback_gain",
                    "missing (the spec's execution.chance is closed_loop: the plan must carry F)");
  const double dF = RelDiff(*plan.feedback_gain, chance.gain());
  if (!(dF <= 1e-6))
    throw SpecError(file, "plan.feedback_gain",
                    "differs from the spec's LQR gain (relative " + Num6(dF) + " > 1e-06)");
  if (plan.estimates.empty())
    throw SpecError(file, "plan.estimate_covariances",
                    "missing (the spec's execution.chance is closed_loop: the plan must carry D)");
  std::vector<Belief> beliefs;
  try {
    beliefs = SimulatePlan(pb, plan.inputs);
  } catch (const SpecError& e) {
    throw SpecError(file, "plan", std::string("the belief dynamics fail along the plan: ") + e.what());
  }
  auto agree = [&](const std::string& key, const std::vector<Eigen::MatrixXd>& stated,
                   const std::vector<Eigen::MatrixXd>& recomputed, const char* what) {
    for (int k = 0; k <= H; ++k) {
      const double d = ScaledChange(stated[k], recomputed[k]);  // scale-free, covariance_tests.h
      if (!(d <= 1e-6))
        throw SpecError(file, "plan." + key + "[" + std::to_string(k) + "]",
                        std::string("differs from the ") + what + " recomputed from the inputs (scaled " +
                            Num6(d) + " > 1e-06)");
    }
  };
  agree("estimate_covariances", plan.estimates, chance.EstimateCovariances(beliefs), "D");
  if (!chance.expected_noise()) return;
  // execution.noise: expected: S~ and D~ of the expected noise must be there and agree.
  auto present = [&](const std::string& key, const std::vector<Eigen::MatrixXd>& list) {
    if (list.empty())
      throw SpecError(file, "plan." + key,
                      "missing (the spec's execution.noise is expected: the plan must carry S~ and D~)");
  };
  present("expected_covariances", plan.expected_covariances);
  present("expected_estimate_covariances", plan.expected_estimates);
  ExpectedNoiseCovariances expected;
  try {
    expected = ComputeExpectedNoiseCovariances(pb, beliefs);
  } catch (const SpecError& e) {
    throw SpecError(file, "plan", std::string("the expected-noise covariances fail along the plan: ") + e.what());
  }
  agree("expected_covariances", plan.expected_covariances, expected.S, "S~");
  agree("expected_estimate_covariances", plan.expected_estimates, expected.D, "D~");
}

PlanFile ReadPlanFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SpecError(path, "", "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParsePlanFile(ss.str(), path);
}

}  // namespace idprtl
