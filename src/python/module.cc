// idprtl._idprtl: the pybind11 extension behind the Python package `idprtl` (docs/python.md).
// Only public headers. The pure-Python parts (idprtl/__init__.py, plot.py, sweep.py) wrap it.
//
// Adding a field to a wrapper is one line: a plan-level field (an Eigen matrix or a vector
// of them in idprtl::Plan) is one `.def_property_readonly(...)` with Rows / Matrices below; a
// plan-file-level field (idprtl::PlanFile) the same on Result.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <unordered_set>
#include <vector>

#include "idprtl/allocator.h"
#include "idprtl/belief.h"
#include "idprtl/error.h"
#include "idprtl/plan.h"
#include "idprtl/problem.h"
#include "idprtl/simulate.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"
#include "idprtl/version.h"
#include "watch.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace idprtl::python {
namespace {

using ProblemPtr = std::shared_ptr<Problem>;

// Every Problem handed to Python is one of these: the spec's text is kept for pickling
// (a Problem pickles as its text and source name, idprtl/api.py).
struct PyProblem : Problem {
  PyProblem(Problem p, std::string text) : Problem(std::move(p)), spec_text(std::move(text)) {}
  std::string spec_text;
};
const std::string& SpecText(const Problem& p) { return static_cast<const PyProblem&>(p).spec_text; }

ProblemPtr ProblemFromText(const std::string& text, const std::string& file_name) {
  return std::make_shared<PyProblem>(ParseSpec(text, file_name), text);
}

// LoadSpec (spec.h), keeping the text.
ProblemPtr ProblemFromFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SpecError(path, "", "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw SpecError(path, "", "cannot read file");
  return ProblemFromText(ss.str(), path);
}

// Noise models with expressions must not be evaluated from two threads at once (problem.h),
// and several Python threads may use one Problem (the GIL is released): a call that finds the
// Problem in use by another call works on a private copy (copying the parsers costs about
// 0.2 ms, so the first user takes the Problem itself).
std::mutex g_in_use_mutex;
std::unordered_set<const Problem*> g_in_use;

struct Private {
  const Problem* held = nullptr;
  std::optional<Problem> copy;
  const Problem& Of(const Problem& pb) {
    if (!pb.system.noise.state_dependent()) return pb;
    {
      std::lock_guard<std::mutex> lock(g_in_use_mutex);
      if (g_in_use.insert(&pb).second) return *(held = &pb);
    }
    return copy.emplace(pb);
  }
  ~Private() {
    if (!held) return;
    std::lock_guard<std::mutex> lock(g_in_use_mutex);
    g_in_use.erase(held);
  }
};

// ---------------------------------------------------------------------------- numpy helpers

py::array_t<double> ReadOnly(py::array_t<double> a) {
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array_t<double> Vector(const Eigen::VectorXd& v) {
  py::array_t<double> a(v.size());
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return ReadOnly(a);
}

py::array_t<double> Matrix(const Eigen::MatrixXd& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  auto r = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) r(i, j) = m(i, j);
  return ReadOnly(a);
}

// Rows of equal length as a K x d array (K = 0: 0 x `width`).
py::array_t<double> Rows(const std::vector<Eigen::VectorXd>& rows, Eigen::Index width = 0) {
  const Eigen::Index d = rows.empty() ? width : rows[0].size();
  py::array_t<double> a({static_cast<Eigen::Index>(rows.size()), d});
  auto r = a.mutable_unchecked<2>();
  for (size_t k = 0; k < rows.size(); ++k)
    for (Eigen::Index i = 0; i < d; ++i) r(k, i) = rows[k](i);
  return ReadOnly(a);
}

// Square matrices of equal size as a K x n x n array.
py::array_t<double> Matrices(const std::vector<Eigen::MatrixXd>& ms) {
  const Eigen::Index n = ms.empty() ? 0 : ms[0].rows();
  py::array_t<double> a({static_cast<Eigen::Index>(ms.size()), n, n});
  auto r = a.mutable_unchecked<3>();
  for (size_t k = 0; k < ms.size(); ++k)
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) r(k, i, j) = ms[k](i, j);
  return ReadOnly(a);
}

std::vector<Eigen::VectorXd> ToRows(const py::array_t<double, py::array::forcecast>& a, int width,
                                    const char* what) {
  if (a.ndim() != 2 && !(a.ndim() == 1 && a.shape(0) == 0))
    throw py::value_error(std::string(what) + ": expected a 2-D array (steps x inputs)");
  std::vector<Eigen::VectorXd> rows;
  if (a.ndim() == 1) return rows;
  if (a.shape(1) != width)
    throw py::value_error(std::string(what) + ": expected " + std::to_string(width) +
                          " columns (the spec's inputs), got " + std::to_string(a.shape(1)));
  auto r = a.unchecked<2>();
  for (py::ssize_t k = 0; k < a.shape(0); ++k) {
    Eigen::VectorXd v(width);
    for (int i = 0; i < width; ++i) v(i) = r(k, i);
    if (!v.allFinite())
      throw py::value_error(std::string(what) + ": row " + std::to_string(k) + " is not finite");
    rows.push_back(std::move(v));
  }
  return rows;
}

// ---------------------------------------------------------------------------- wrappers

// A plan with what its plan file says around it (the discrete cells, which `simulate` and the
// plot's legend use). Immutable; shared by a Result and the Plan it hands out.
struct PyPlan {
  std::shared_ptr<const PlanFile> file;  // file->plan is set
  std::string source = "plan";          // the file it came from, for messages
  ProblemPtr problem;                   // the problem it was solved or built for (null: unknown,
                                        // a plan file); Plan._repr_html_ plots over it
  const Plan& plan() const { return *file->plan; }
};

struct PyResult {
  std::shared_ptr<const PlanFile> file;
  Synthesizer::Status status = Synthesizer::Status::kUnknown;
  std::string message, brief;
  Synthesizer::Statistics statistics;
  double wall_seconds = 0.0;  // the C++ solve's wall clock (SolveCall)
  std::shared_ptr<PyPlan> plan;  // null unless feasible
};

py::object Means(const Plan& p) {
  if (p.beliefs.empty()) return py::none();
  std::vector<Eigen::VectorXd> m;
  m.reserve(p.beliefs.size());
  for (const Belief& b : p.beliefs) m.push_back(b.mean);
  return Rows(m);
}

py::object Covariances(const Plan& p) {
  if (p.beliefs.empty()) return py::none();
  std::vector<Eigen::MatrixXd> s;
  s.reserve(p.beliefs.size());
  for (const Belief& b : p.beliefs) s.push_back(b.covariance);
  return Matrices(s);
}

py::dict StatisticsDict(const Synthesizer::Statistics& s, double wall_seconds) {
  py::dict d("wall_seconds"_a = wall_seconds);
  s.Visit([&](const char* name, const auto& value) { d[name] = value; });
  return d;
}

// The checks of `idprtl verify` / `simulate`: a plan that does not fit the spec is bad input
// (SpecError), not an invalid plan. Where the command line warns about a plan made for
// another spec (by name), Python raises: a plan of another spec is a mistake.
void CheckFits(const Problem& pb, const PyPlan& pp) {
  if (!pp.file->spec.empty() && pp.file->spec != pb.name)
    throw SpecError(pp.source, "spec",
                    "the plan was made for spec '" + pp.file->spec + "', not for '" + pb.name + "'");
  CheckPlanFitsProblem(pb, pp.plan(), pp.source);
}

// ---------------------------------------------------------------------------- solve

// ---------------------------------------------------------------------------- solve

[[noreturn]] void RaiseKeyboardInterrupt(const char* attr, py::object value) {
  py::object exc = py::reinterpret_borrow<py::object>(PyExc_KeyboardInterrupt)();
  exc.attr(attr) = std::move(value);
  PyErr_SetObject(PyExc_KeyboardInterrupt, exc.ptr());
  throw py::error_already_set();
}

// An exception kept from a callback, a handler or is_set() is raised; a KeyboardInterrupt
// carries `value` as `attr` (the partial result), as one from Ctrl-C does.
void RaiseWatched(Watched* w, const char* attr, const py::object& value) {
  if (w->error) {
    if (w->error.Is(PyExc_KeyboardInterrupt) && PyExceptionInstance_Check(w->error.value.ptr()))
      w->error.value.attr(attr) = value;
    w->error.Raise();
  }
  if (w->sigint) RaiseKeyboardInterrupt(attr, value);
}

py::dict IterationDict(const Synthesizer::Iteration& it) {
  return py::dict("iteration"_a = it.index, "bound"_a = it.bound, "cells"_a = it.cells,
                  "deepest_cell"_a = it.deepest_cell, "vertices"_a = it.vertices,
                  "success"_a = it.success, "outcome"_a = it.outcome, "path"_a = it.path,
                  "elapsed"_a = it.elapsed);
}

PyResult MakeResult(const ProblemPtr& pb, const Synthesizer::Result& r, double wall) {
  PyResult out;
  out.file = std::make_shared<PlanFile>(r.ToPlanFile(*pb));
  out.status = r.status;
  out.message = r.message;
  out.brief = r.BriefReport();
  out.statistics = r.statistics;
  out.wall_seconds = wall;
  if (out.file->plan) out.plan = std::make_shared<PyPlan>(PyPlan{out.file, "plan", pb});
  return out;
}

// The seconds a time limit may have (a duration in nanoseconds holds 292 years).
constexpr double kMaxTimeLimit = 1e9;

// A Ctrl-C (on the main thread) stops the solve and raises KeyboardInterrupt, its `result` the
// Result so far (usually `unknown` / "interrupted"), also when the solve had just finished. A
// set cancel token ends the solve `unknown` / "cancelled" (returned). `progress` (None: none)
// is called with the GIL after every iteration; an exception from it stops the solve and is
// raised.
py::object SolveCall(const ProblemPtr& pb, std::optional<std::uint64_t> seed,
                     std::optional<double> time_limit, std::optional<int> max_bound,
                     std::optional<int> samples, py::object progress, py::object cancel) {
  Synthesizer::Options opt = Synthesizer::Options::FromProblem(*pb);
  if (seed) opt.seed = *seed;
  if (time_limit && !(*time_limit <= kMaxTimeLimit))
    throw py::value_error("solve: time_limit must be a number of seconds, at most 1e9");
  if (time_limit) opt.time_limit = *time_limit;
  // As on the command line, a given bound is at least 1; None means the spec's or automatic.
  if (max_bound && *max_bound < 1) throw py::value_error("solve: max_bound must be at least 1 (None: automatic)");
  if (max_bound) opt.max_bound = *max_bound;
  if (samples) opt.samples = *samples;
  std::string why;
  if (!opt.IsValid(&why)) throw py::value_error("solve: " + why);
  if (!progress.is_none() && !PyCallable_Check(progress.ptr()))
    throw py::type_error("solve: progress must be callable (or None)");
  if (!cancel.is_none() && !py::hasattr(cancel, "is_set"))
    throw py::type_error("solve: cancel must have an is_set() method (e.g. a threading.Event), or be None");
  std::atomic<bool> stop{false};
  opt.stop = &stop;
  Private priv;
  const Problem& problem = priv.Of(*pb);
  Watched w;
  double wall = 0.0;
  auto solve = [&] {
    const auto start = std::chrono::steady_clock::now();
    Synthesizer::Result r;
    {
      Synthesizer synth(problem, opt);  // options were checked above
      if (!progress.is_none())
        synth.set_progress([&](const Synthesizer::Iteration& it) {
          py::gil_scoped_acquire gil;
          if (w.error) return;
          try {
            progress(IterationDict(it));
          } catch (py::error_already_set& e) {
            w.error.Catch(e);
            stop.store(true);
          }
        });
      r = synth.Solve();
    }
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
  };
  Synthesizer::Result r = RunWatched<Synthesizer::Result>(&stop, cancel, solve, &w);
  if (w.cancelled && !w.sigint && !w.error && r.status == Synthesizer::Status::kUnknown &&
      r.message == "interrupted")
    r.message = "cancelled";
  py::object result = py::cast(MakeResult(pb, r, wall));
  RaiseWatched(&w, "result", result);
  return result;
}

// The pickled state of a Result (idprtl/api.py): its plan file, message, one-line report,
// statistics (a dict, as .statistics gives it) and wall clock.
PyResult ResultFromState(const std::string& json, const std::string& message,
                         const std::string& brief, const py::dict& stats, const ProblemPtr& problem) {
  PyResult out;
  out.file = std::make_shared<PlanFile>(ParsePlanFile(json, "<pickle>"));
  out.status = out.file->status == PlanStatus::kFeasible     ? Synthesizer::Status::kFeasible
               : out.file->status == PlanStatus::kInfeasible ? Synthesizer::Status::kInfeasible
                                                             : Synthesizer::Status::kUnknown;
  out.message = message;
  out.brief = brief;
  // Visit hands out const references to the fields of `out.statistics`, which is not const.
  out.statistics.Visit([&](const char* name, const auto& value) {
    using T = std::decay_t<decltype(value)>;
    if (stats.contains(name)) const_cast<T&>(value) = stats[name].cast<T>();
  });
  if (stats.contains("wall_seconds")) out.wall_seconds = stats["wall_seconds"].cast<double>();
  if (out.file->plan) out.plan = std::make_shared<PyPlan>(PyPlan{out.file, "plan", problem});
  return out;
}

std::shared_ptr<PyPlan> PlanOf(PlanFile pf, const std::string& source) {
  auto file = std::make_shared<PlanFile>(std::move(pf));
  if (!file->plan)
    throw SpecError(source, "plan",
                    std::string("the file has no plan (status '") + ToString(file->status) + "')");
  return std::make_shared<PyPlan>(PyPlan{file, source, nullptr});
}

std::shared_ptr<PyPlan> LoadPlan(const std::string& path) { return PlanOf(ReadPlanFile(path), path); }
std::shared_ptr<PyPlan> LoadPlanString(const std::string& text, const std::string& file_name) {
  return PlanOf(ParsePlanFile(text, file_name), file_name);
}

std::shared_ptr<PyPlan> MakePlan(const ProblemPtr& pb, const py::array_t<double, py::array::forcecast>& inputs,
                                 std::optional<int> loop_start) {
  auto file = std::make_shared<PlanFile>();
  file->spec = pb->name;
  file->status = PlanStatus::kFeasible;
  file->formula = pb->FormulaString();
  Plan plan;
  plan.inputs = ToRows(inputs, pb->system.m(), "Plan: inputs");
  plan.loop_start = loop_start;
  if (loop_start && (*loop_start < 0 || *loop_start >= plan.steps()))
    throw py::value_error("Plan: loop_start must be in [0, " + std::to_string(plan.steps()) + ")");
  plan.beliefs = SimulatePlan(*pb, plan.inputs);
  for (size_t k = 0; k < plan.beliefs.size(); ++k)
    if (!plan.beliefs[k].mean.allFinite() || !plan.beliefs[k].covariance.allFinite())
      throw py::value_error("Plan: inputs: the beliefs overflow at step " + std::to_string(k) +
                            " (not finite); the inputs are too large");
  if (pb->execution.closed_loop()) AttachEstimates(*pb, &plan);  // F and D (plan-format 1.1)
  file->plan = std::move(plan);
  return std::make_shared<PyPlan>(PyPlan{file, "plan", pb});
}

py::tuple VerifyCall(const ProblemPtr& pb, const PyPlan& plan) {
  CheckFits(*pb, plan);
  VerifyResult r;
  {
    py::gil_scoped_release release;
    Private priv;
    r = VerifyPlan(priv.Of(*pb), plan.plan());
  }
  return py::make_tuple(r.valid, r.message);
}

py::object SimulateCall(const ProblemPtr& pb, const PyPlan& plan, int runs, std::uint64_t seed,
                    std::optional<int> threads, std::optional<int> laps, bool feedback) {
  SimulateOptions opt;
  opt.runs = runs;
  opt.seed = seed;
  opt.threads = threads.value_or(0);
  opt.laps = laps;
  opt.feedback = feedback;
  opt.plan_source = plan.source;
  CheckFits(*pb, plan);
  // Ctrl-C (watched as for solve) stops the batch; the call then raises KeyboardInterrupt,
  // its `report` the report over the runs that finished (`"interrupted": true`).
  std::atomic<bool> stop{false};
  opt.stop = &stop;
  Watched w;
  const std::string text = RunWatched<std::string>(
      &stop, py::none(), [&] { return Simulate(*pb, plan.plan(), opt, plan.file->discrete_cells).ToJson(*pb); }, &w);
  // Leaked on purpose: a static py::object would be released after the interpreter is gone.
  static py::object* loads = new py::object(py::module_::import("json").attr("loads"));
  py::object report = (*loads)(text);
  RaiseWatched(&w, "report", report);
  return report;
}

py::list PredicateList(const Problem& pb) {
  py::list out;
  for (const Predicate& p : pb.predicates) {
    py::list atoms;
    for (int a : p.atoms) {
      const Atom& atom = pb.atoms[a];
      atoms.append(py::dict("name"_a = atom.name, "h"_a = Vector(atom.h), "a"_a = atom.a,
                            "eps"_a = atom.eps));
    }
    py::dict d("name"_a = p.name, "kind"_a = p.kind == Predicate::Kind::kBox ? "box" : "halfspace",
               "eps"_a = p.eps, "atoms"_a = atoms);
    if (p.kind == Predicate::Kind::kBox) {
      d["lower"] = Vector(p.box_lower);
      d["upper"] = Vector(p.box_upper);
    }
    out.append(d);
  }
  return out;
}

}  // namespace
}  // namespace idprtl::python

using namespace idprtl;
using namespace idprtl::python;

PYBIND11_MODULE(_idprtl, m) {
  m.doc() = "idprtl: PRTL synthesis over Gaussian beliefs (C++ core; see the idprtl package)";
  m.attr("__version__") = kVersion;
  idprtl::python::g_main_thread = py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();

  // SpecError(ValueError): str() is the CLI's one-line message; .file, .key, .reason.
  // (Leaked on purpose, as `loads` above.)
  static auto* spec_error = new py::exception<SpecError>(m, "SpecError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SpecError& e) {
      py::object err = py::reinterpret_borrow<py::object>(spec_error->ptr())(e.what());
      err.attr("file") = e.file();
      err.attr("key") = e.key();
      err.attr("reason") = e.reason();
      PyErr_SetObject(spec_error->ptr(), err.ptr());
    }
  });

  py::class_<Problem, std::shared_ptr<Problem>>(m, "Problem",
                                                "A spec, loaded and checked (load_spec, load_spec_string)")
      .def_property_readonly("spec_text", &SpecText, "the spec's YAML text, as loaded")
      .def_property_readonly("name", [](const Problem& p) { return p.name; })
      .def_property_readonly("description", [](const Problem& p) { return p.description; })
      .def_property_readonly("source", [](const Problem& p) { return p.source; })
      .def_property_readonly("formula", &Problem::ReadableFormula, "the NNF formula, predicates by name")
      .def_property_readonly("formula_text", [](const Problem& p) { return p.formula_text; })
      .def_property_readonly("state_names", [](const Problem& p) { return p.system.state_names; })
      .def_property_readonly("input_names", [](const Problem& p) { return p.system.input_names; })
      .def_property_readonly("n", [](const Problem& p) { return p.system.n(); })
      .def_property_readonly("m", [](const Problem& p) { return p.system.m(); })
      .def_property_readonly("p", [](const Problem& p) { return p.system.p(); })
      .def_property_readonly("dt", [](const Problem& p) { return p.system.dt; })
      .def_property_readonly("A", [](const Problem& p) { return Matrix(p.system.A); })
      .def_property_readonly("B", [](const Problem& p) { return Matrix(p.system.B); })
      .def_property_readonly("C", [](const Problem& p) { return Matrix(p.system.C); })
      .def_property_readonly("eps", [](const Problem& p) { return p.eps; })
      .def_property_readonly("chance_quantile", [](const Problem& p) { return ChanceQuantile(p.eps); },
                             "q = Phi^-1(1 - eps): the plots' ellipse scale")
      .def_property_readonly("initial_mean", [](const Problem& p) { return Vector(p.initial.mean); })
      .def_property_readonly("initial_covariance", [](const Problem& p) { return Matrix(p.initial.covariance); })
      .def_property_readonly("state_bounds", [](const Problem& p) {
        return py::make_tuple(Vector(p.state_bounds.lower), Vector(p.state_bounds.upper));
      }, "(lower, upper) arrays of the workspace box")
      .def_property_readonly("predicates", &PredicateList,
                             "list of dicts: name, kind ('box' or 'halfspace'), eps, atoms "
                             "(name, h, a, eps) and, for a box, lower and upper")
      .def_property_readonly("warnings", [](const Problem& p) { return p.warnings; })
      .def("__repr__", [](const Problem& p) {
        return "<idprtl.Problem '" + p.name + "': " + std::to_string(p.system.n()) + " states, " +
               std::to_string(p.system.m()) + " inputs, " + p.ReadableFormula() + ">";
      });

  py::class_<PyPlan, std::shared_ptr<PyPlan>>(m, "Plan", "A plan: inputs and its MLO beliefs")
      .def(py::init(&MakePlan), "problem"_a.none(false), "inputs"_a.none(false), "loop_start"_a = py::none(),
           "A plan from inputs (H x m); the beliefs are computed from the problem's initial belief")
      .def_property_readonly("inputs", [](const PyPlan& p) { return Rows(p.plan().inputs); }, "H x m")
      .def_property_readonly("means", [](const PyPlan& p) { return Means(p.plan()); }, "H+1 x n (None if the file has none)")
      .def_property_readonly("covariances", [](const PyPlan& p) { return Covariances(p.plan()); }, "H+1 x n x n")
      .def_property_readonly("estimate_covariances", [](const PyPlan& p) -> py::object {
        if (p.plan().estimates.empty()) return py::none();
        return Matrices(p.plan().estimates);
      }, "H+1 x n x n: D, the filter mean's covariance around the nominal mean (closed_loop; else None)")
      .def_property_readonly("expected_covariances", [](const PyPlan& p) -> py::object {
        if (p.plan().expected_covariances.empty()) return py::none();
        return Matrices(p.plan().expected_covariances);
      }, "H+1 x n x n: S~ of the expected noise (execution.noise: expected; else None)")
      .def_property_readonly("expected_estimate_covariances", [](const PyPlan& p) -> py::object {
        if (p.plan().expected_estimates.empty()) return py::none();
        return Matrices(p.plan().expected_estimates);
      }, "H+1 x n x n: D~ of the expected noise; S~ + D~ is what the chances are certified on "
         "(execution.noise: expected; else None)")
      .def_property_readonly("feedback_gain", [](const PyPlan& p) -> py::object {
        if (!p.plan().feedback_gain) return py::none();
        const Eigen::MatrixXd& F = *p.plan().feedback_gain;
        std::vector<Eigen::VectorXd> rows;
        for (Eigen::Index i = 0; i < F.rows(); ++i) rows.push_back(F.row(i).transpose());
        return Rows(rows);
      }, "m x n: the execution controller's gain F (closed_loop; else None)")
      .def_property_readonly("loop_start", [](const PyPlan& p) { return p.plan().loop_start; })
      .def_property_readonly("steps", [](const PyPlan& p) { return p.plan().steps(); })
      .def_property_readonly("cells", [](const PyPlan& p) { return p.plan().cells; },
                             "H+1 indices into discrete_cells (empty if unknown)")
      .def_property_readonly("discrete_cells", [](const PyPlan& p) { return p.file->discrete_cells; },
                             "the discrete path's cells (atom names), as in the plan file")
      .def_property_readonly("discrete_loop", [](const PyPlan& p) { return p.file->discrete_loop; })
      .def_property_readonly("spec", [](const PyPlan& p) { return p.file->spec; }, "the spec's name")
      .def_property_readonly("source", [](const PyPlan& p) { return p.source; })
      .def_property_readonly("problem", [](const PyPlan& p) { return p.problem; },
                             "the Problem it was solved or built for; None for a plan read from a file")
      .def("to_json", [](const PyPlan& p) { return PlanFileToJson(*p.file); }, "the plan file text")
      .def("__repr__", [](const PyPlan& p) {
        return "<idprtl.Plan " + std::to_string(p.plan().steps()) + " steps, " +
               (p.plan().loop_start ? "loop from step " + std::to_string(*p.plan().loop_start) : std::string("no loop")) + ">";
      });

  py::class_<PyResult>(m, "Result", "The outcome of solve()")
      .def_property_readonly("status", [](const PyResult& r) { return ToString(r.status); },
                             "'feasible', 'infeasible' or 'unknown'")
      .def_property_readonly("message", [](const PyResult& r) { return r.message; })
      .def_property_readonly("proof", [](const PyResult& r) { return r.file->proof; },
                             "with 'infeasible': the tag of the proof (plan-format 1.1), else ''")
      .def_property_readonly("proof_detail", [](const PyResult& r) { return r.file->proof_detail; })
      .def_property_readonly("plan", [](const PyResult& r) { return r.plan; }, "a Plan iff feasible, else None")
      .def_property_readonly("statistics", [](const PyResult& r) { return StatisticsDict(r.statistics, r.wall_seconds); },
                             "the plan file's stats, blocked (counterexamples), and wall_seconds: "
                             "the C++ solve's wall clock, clean-up included")
      .def_property_readonly(
          "statistical_certificate",
          [](const PyResult& r) -> py::object {
            if (!r.file->certificate) return py::none();
            const StatisticalCertificateRecord& c = *r.file->certificate;
            auto task = [](const FlownTask& t) {
              return py::dict("successes"_a = t.successes, "trials"_a = t.trials,
                              "fraction"_a = t.trials ? static_cast<double>(t.successes) / t.trials : 0.0,
                              "ci95"_a = py::make_tuple(t.low, t.high));
            };
            return py::dict("runs"_a = c.runs, "seed"_a = c.seed, "beta"_a = c.beta, "relied_pairs"_a = c.relied_pairs,
                            "worst_pair"_a = py::dict("literal"_a = c.worst_literal, "position"_a = c.worst_position,
                                                      "successes"_a = c.worst_successes),
                            "worst_pair_lower_bound"_a = c.worst_pair_lower_bound, "laps"_a = c.laps,
                            "task_success_one_lap"_a = task(c.one_lap), "task_success_all_laps"_a = task(c.all_laps),
                            "rounds"_a = c.rounds);
          },
          "the statistical certificate (closed_loop, state-dependent noise; docs/closed_loop.md): runs, seed, "
          "beta, relied pairs, the worst pair and its lower bound, the flown task success (one lap and all "
          "laps, 95% intervals); None when the check did not run")
      .def_property_readonly("task_success",
                             [](const PyResult& r) -> py::object {
                               if (!r.file->certificate) return py::none();
                               const FlownTask& t = r.file->certificate->one_lap;
                               return py::make_tuple(t.trials ? static_cast<double>(t.successes) / t.trials : 0.0,
                                                     t.low, t.high);
                             },
                             "the flown whole-task success of one lap, (fraction, low, high) with its 95% "
                             "interval, when the statistical check ran; else None")
      .def_property_readonly("discrete_cells", [](const PyResult& r) { return r.file->discrete_cells; })
      .def_property_readonly("discrete_loop", [](const PyResult& r) { return r.file->discrete_loop; })
      .def("to_json", [](const PyResult& r) { return PlanFileToJson(*r.file); },
           "the plan file text (as `idprtl solve -o` writes it)")
      .def("__bool__", [](const PyResult& r) { return r.status == Synthesizer::Status::kFeasible; })
      .def("__repr__", [](const PyResult& r) { return "<idprtl.Result " + r.brief + ">"; });

  // The public functions are idprtl/api.py's wrappers of these (argument checks, paths,
  // docstrings and signatures); these reject None for an object argument, never crash.
  m.def("load_spec", &ProblemFromFile, "path"_a, "Reads and checks a spec file (YAML). Raises SpecError.");
  m.def("load_spec_string", &ProblemFromText, "text"_a, "file_name"_a = "<string>",
        "Same, from text; file_name is used in messages.");
  m.def("solve", &SolveCall, "problem"_a.none(false), "seed"_a = 0, "time_limit"_a = 60.0,
        "max_bound"_a = py::none(), "samples"_a = py::none(), "progress"_a = py::none(),
        "cancel"_a = py::none(),
        "Synthesizes a plan. None for an argument: the spec's solver section, else the default.");
  m.def("verify", &VerifyCall, "problem"_a.none(false), "plan"_a.none(false),
        "(valid, message) of the independent verifier");
  m.def("check_plan", [](const ProblemPtr& pb, const PyPlan& plan) { CheckFits(*pb, plan); },
        "problem"_a.none(false), "plan"_a.none(false),
        "SpecError unless the plan was made for this spec and fits it");
  m.def("simulate", &SimulateCall, "problem"_a.none(false), "plan"_a.none(false), "runs"_a = 1000,
        "seed"_a = 0, "threads"_a = py::none(), py::kw_only(), "laps"_a = py::none(),
        "feedback"_a = true, "Closed-loop Monte Carlo; the report as a dict (the `simulate --out` JSON)");
  m.def("result_from_state", &ResultFromState, "json"_a, "message"_a, "brief"_a, "statistics"_a,
        "problem"_a = py::none());
  // The plan's problem for a plan read from its JSON (unpickling), after the checks of verify.
  m.def("plan_with_problem", [](const PyPlan& plan, const ProblemPtr& pb) {
    if (pb) CheckFits(*pb, plan);
    return std::make_shared<PyPlan>(PyPlan{plan.file, plan.source, pb});
  }, "plan"_a.none(false), "problem"_a = py::none());
  m.def("tune_process_allocator", &TuneProcessAllocator,
        "Process-wide malloc tuning for processes that solve many problems (idprtl/allocator.h); "
        "the sweep's workers call it. True if the C library accepted it.");
  m.def("load_plan", &LoadPlan, "path"_a, "Reads a plan file; SpecError if malformed or without a plan.");
  m.def("load_plan_string", &LoadPlanString, "text"_a, "file_name"_a = "<string>",
        "The same from the plan file's text; file_name is used in messages.");
}
