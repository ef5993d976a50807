// idprtl._idprtl: the pybind11 extension behind the Python package `idprtl` (docs/python.md).
// Only public headers. The pure-Python parts (idprtl/__init__.py, plot.py, sweep.py) wrap it.
//
// Adding a field to a wrapper is one line: a plan-level field (an Eigen matrix or a vector
// of them in idprtl::Plan) is one `.def_property_readonly(...)` with Rows / Matrices below; a
// plan-file-level field (idprtl::PlanFile) the same on Result.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <signal.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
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

namespace py = pybind11;
using namespace pybind11::literals;

namespace idprtl::python {
namespace {

using ProblemPtr = std::shared_ptr<Problem>;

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
  const Plan& plan() const { return *file->plan; }
};

struct PyResult {
  std::shared_ptr<const PlanFile> file;
  Synthesizer::Status status = Synthesizer::Status::kUnknown;
  std::string message, brief;
  Synthesizer::Statistics statistics;
  double wall_seconds = 0.0;  // see RunSolve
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

// The size checks of `idprtl verify` / `simulate`: a plan that does not fit the spec is bad
// input (SpecError), not an invalid plan.
void CheckFits(const Problem& pb, const PyPlan& pp) { CheckPlanFitsProblem(pb, pp.plan(), pp.source); }

// ---------------------------------------------------------------------------- solve

unsigned long g_main_thread = 0;  // threading.main_thread().ident

// Ctrl-C during a solve (or a simulation: the same, but the call then raises KeyboardInterrupt)
// on the main thread. Python runs its signal handlers only on the main
// thread, and only between bytecodes, so nothing would notice a Ctrl-C while the solve runs.
//  - Python's handler for SIGINT is its default one (KeyboardInterrupt; scripts, notebooks):
//    for the solve, a C handler takes SIGINT over and raises the solve's stop flag (as `idprtl
//    solve` does); the solve ends `unknown` / "interrupted". The solve runs on this thread, so
//    the call costs no thread switch. A Ctrl-C that comes when the solve has finished anyway
//    is handed to Python (KeyboardInterrupt, as without idprtl).
//  - Python has another handler for it (a program's own): the solve runs on a second thread
//    while this one calls PyErr_CheckSignals every 20 ms (so every Python handler runs in
//    time); an exception a handler raises stops the solve and is raised after it (a
//    KeyboardInterrupt gives `unknown` / "interrupted" as above).
//  - SIGINT ignored or at its system default, or not the main thread: nothing to watch.
std::atomic<bool>* volatile g_sigint_stop = nullptr;
extern "C" void OnSigint(int) {
  if (std::atomic<bool>* stop = g_sigint_stop) stop->store(true);
}

enum class SigintWatch { kNone, kTakeOver, kPoll };

SigintWatch HowToWatchSigint() {
  if (PyThread_get_thread_ident() != g_main_thread) return SigintWatch::kNone;
  static py::object* signal_module = new py::object(py::module_::import("signal"));  // leaked
  const py::object handler = signal_module->attr("getsignal")(signal_module->attr("SIGINT"));
  if (handler.is(signal_module->attr("default_int_handler"))) return SigintWatch::kTakeOver;
  if (handler.is_none() || handler.is(signal_module->attr("SIG_IGN")) ||
      handler.is(signal_module->attr("SIG_DFL")))
    return SigintWatch::kNone;
  return SigintWatch::kPoll;
}

// Runs `body` (a solve or a simulation that polls `*stop`) with Ctrl-C watched as above, the
// GIL released. `*sigint` tells whether the flag was raised by a Ctrl-C: SIGINT taken over, or
// a KeyboardInterrupt that a program's handler raised. Another exception from such a handler
// is raised after the body ends; an exception from the body is rethrown.
template <class R, class Body>
R RunWatchingSigint(std::atomic<bool>* stop, Body body, bool* sigint) {
  *sigint = false;
  const SigintWatch watch = HowToWatchSigint();
  if (watch == SigintWatch::kNone) {
    py::gil_scoped_release release;
    return body();
  }
  if (watch == SigintWatch::kTakeOver) {
    struct sigaction ours {}, theirs {};
    ours.sa_handler = OnSigint;
    sigemptyset(&ours.sa_mask);
    R r;
    g_sigint_stop = stop;
    sigaction(SIGINT, &ours, &theirs);
    {
      struct Restore {  // also when the body throws
        struct sigaction* theirs;
        ~Restore() {
          sigaction(SIGINT, theirs, nullptr);
          g_sigint_stop = nullptr;
        }
      } restore{&theirs};
      py::gil_scoped_release release;
      r = body();
    }
    *sigint = stop->load();
    return r;
  }
  R result;
  std::exception_ptr failure;
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;
  PyObject *type = nullptr, *value = nullptr, *trace = nullptr;
  PyThreadState* state = PyEval_SaveThread();
  std::thread worker([&] {
    try {
      result = body();
    } catch (...) {
      failure = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mu);
    done = true;
    cv.notify_one();
  });
  {
    std::unique_lock<std::mutex> lock(mu);
    while (!cv.wait_for(lock, std::chrono::milliseconds(20), [&] { return done; })) {
      if (stop->load()) continue;
      lock.unlock();
      PyEval_RestoreThread(state);
      if (PyErr_CheckSignals() != 0) {
        PyErr_Fetch(&type, &value, &trace);
        stop->store(true);
      }
      state = PyEval_SaveThread();
      lock.lock();
    }
  }
  worker.join();
  PyEval_RestoreThread(state);
  if (type && !PyErr_GivenExceptionMatches(type, PyExc_KeyboardInterrupt)) {
    PyErr_Restore(type, value, trace);
    throw py::error_already_set();
  }
  *sigint = type != nullptr;
  Py_XDECREF(type);
  Py_XDECREF(value);
  Py_XDECREF(trace);
  if (failure) std::rethrow_exception(failure);
  return result;
}

// A solve interrupted by Ctrl-C returns `unknown` / "interrupted" (as `idprtl solve` does); a
// Ctrl-C that came when the solve had finished anyway is handed to Python (KeyboardInterrupt,
// as without idprtl).
Synthesizer::Result RunSolve(const Problem& pb, Synthesizer::Options opt, double* wall_seconds) {
  std::atomic<bool> stop{false};
  opt.stop = &stop;
  auto solve = [&] {
    const auto start = std::chrono::steady_clock::now();
    Synthesizer::Result r;
    {
      Synthesizer synth(pb, opt);  // options were checked by the caller
      r = synth.Solve();
    }
    *wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
  };
  bool sigint = false;
  Synthesizer::Result r = RunWatchingSigint<Synthesizer::Result>(&stop, solve, &sigint);
  if (sigint) {
    if (r.status == Synthesizer::Status::kUnknown) r.message = "interrupted";
    else PyErr_SetInterrupt();
  }
  return r;
}

PyResult SolveCall(const ProblemPtr& pb, std::optional<std::uint64_t> seed,
               std::optional<double> time_limit, std::optional<int> max_bound,
               std::optional<int> samples) {
  Synthesizer::Options opt = Synthesizer::Options::FromProblem(*pb);
  if (seed) opt.seed = *seed;
  if (time_limit) opt.time_limit = *time_limit;
  // As on the command line, a given bound is at least 1; None means the spec's or automatic.
  if (max_bound && *max_bound < 1) throw py::value_error("solve: max_bound must be at least 1 (None: automatic)");
  if (max_bound) opt.max_bound = *max_bound;
  if (samples) opt.samples = *samples;
  std::string why;
  if (!opt.IsValid(&why)) throw py::value_error("solve: " + why);
  Private priv;
  double wall = 0.0;
  Synthesizer::Result r = RunSolve(priv.Of(*pb), opt, &wall);
  PyResult out;
  out.file = std::make_shared<PlanFile>(r.ToPlanFile(*pb));
  out.status = r.status;
  out.message = r.message;
  out.brief = r.BriefReport();
  out.statistics = r.statistics;
  out.wall_seconds = wall;
  if (out.file->plan) out.plan = std::make_shared<PyPlan>(PyPlan{out.file, "plan"});
  return out;
}

std::shared_ptr<PyPlan> LoadPlan(const std::string& path) {
  auto file = std::make_shared<PlanFile>(ReadPlanFile(path));
  if (!file->plan)
    throw SpecError(path, "plan",
                    std::string("the file has no plan (status '") + ToString(file->status) + "')");
  return std::make_shared<PyPlan>(PyPlan{file, path});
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
  if (pb->execution.closed_loop()) AttachEstimates(*pb, &plan);  // F and D (plan-format 1.1)
  file->plan = std::move(plan);
  return std::make_shared<PyPlan>(PyPlan{file, "plan"});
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
  // Ctrl-C (watched as for solve) stops the batch; the call then raises KeyboardInterrupt.
  std::atomic<bool> stop{false};
  opt.stop = &stop;
  bool sigint = false;
  const std::string report = RunWatchingSigint<std::string>(
      &stop, [&] { return Simulate(*pb, plan.plan(), opt, plan.file->discrete_cells).ToJson(*pb); }, &sigint);
  if (sigint) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  // Leaked on purpose: a static py::object would be released after the interpreter is gone.
  static py::object* loads = new py::object(py::module_::import("json").attr("loads"));
  return (*loads)(report);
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
  g_main_thread = py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();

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
      .def(py::init(&MakePlan), "problem"_a, "inputs"_a, "loop_start"_a = py::none(),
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
      .def_property_readonly("discrete_cells", [](const PyResult& r) { return r.file->discrete_cells; })
      .def_property_readonly("discrete_loop", [](const PyResult& r) { return r.file->discrete_loop; })
      .def("to_json", [](const PyResult& r) { return PlanFileToJson(*r.file); },
           "the plan file text (as `idprtl solve -o` writes it)")
      .def("__bool__", [](const PyResult& r) { return r.status == Synthesizer::Status::kFeasible; })
      .def("__repr__", [](const PyResult& r) { return "<idprtl.Result " + r.brief + ">"; });

  m.def("load_spec", [](const std::string& path) -> std::shared_ptr<Problem> {
    return std::make_shared<Problem>(LoadSpec(path));
  }, "path"_a, "Reads and checks a spec file (YAML). Raises SpecError.");
  m.def("load_spec_string", [](const std::string& text, const std::string& file_name) -> std::shared_ptr<Problem> {
    return std::make_shared<Problem>(ParseSpec(text, file_name));
  }, "text"_a, "file_name"_a = "<string>", "Same, from text; file_name is used in messages.");
  m.def("solve", &SolveCall, "problem"_a, "seed"_a = 0, "time_limit"_a = 60.0, "max_bound"_a = py::none(),
        "samples"_a = py::none(),
        "Synthesizes a plan. None for an argument: the spec's solver section, else the default.");
  m.def("verify", &VerifyCall, "problem"_a, "plan"_a, "(valid, message) of the independent verifier");
  m.def("simulate", &SimulateCall, "problem"_a, "plan"_a, "runs"_a = 1000, "seed"_a = 0,
        "threads"_a = py::none(), py::kw_only(), "laps"_a = py::none(), "feedback"_a = true,
        "Closed-loop Monte Carlo; the report as a dict (the `simulate --out` JSON)");
  m.def("tune_process_allocator", &TuneProcessAllocator,
        "Process-wide malloc tuning for processes that solve many problems (idprtl/allocator.h); "
        "the sweep's workers call it. True if the C library accepted it.");
  m.def("load_plan", &LoadPlan, "path"_a, "Reads a plan file; SpecError if malformed or without a plan.");
}
