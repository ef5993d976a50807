#pragma once
// Watching a long C++ call from Python (module.cc): Ctrl-C, a cancel token, and Python
// callbacks (progress) from inside the call. Included by module.cc only.
//
// Ctrl-C on the main thread. Python runs its signal handlers only on the main thread, and
// only between bytecodes, so nothing would notice a Ctrl-C while the call runs.
//  - Python's handler for SIGINT is its default one (KeyboardInterrupt; scripts, notebooks):
//    for the call, a C handler takes SIGINT over and raises the call's stop flag (as `idprtl
//    solve` does). The caller then raises KeyboardInterrupt (with the partial result on it).
//  - Python has another handler for it (a program's own): the call runs on a second thread
//    while this one calls PyErr_CheckSignals every 20 ms (so every Python handler runs in
//    time); an exception a handler raises stops the call and is raised after it.
//  - SIGINT ignored or at its system default, or not the main thread: nothing to watch.
// A cancel token (any object with is_set()) is polled every 20 ms the same way: the call then
// runs on a second thread, whatever SIGINT's handler is.

#include <pybind11/pybind11.h>

#include <signal.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

namespace idprtl::python {

namespace py = pybind11;

inline unsigned long g_main_thread = 0;  // threading.main_thread().ident, set at import

inline std::atomic<bool>* volatile g_sigint_stop = nullptr;
inline volatile sig_atomic_t g_sigint_seen = 0;
extern "C" inline void OnSigint(int) {
  g_sigint_seen = 1;
  if (std::atomic<bool>* stop = g_sigint_stop) stop->store(true);
}

enum class SigintWatch { kNone, kTakeOver, kPoll };

inline SigintWatch HowToWatchSigint() {
  if (PyThread_get_thread_ident() != g_main_thread) return SigintWatch::kNone;
  static py::object* signal_module = new py::object(py::module_::import("signal"));  // leaked
  const py::object handler = signal_module->attr("getsignal")(signal_module->attr("SIGINT"));
  if (handler.is(signal_module->attr("default_int_handler"))) return SigintWatch::kTakeOver;
  if (handler.is_none() || handler.is(signal_module->attr("SIG_IGN")) ||
      handler.is(signal_module->attr("SIG_DFL")))
    return SigintWatch::kNone;
  return SigintWatch::kPoll;
}

// A Python exception caught where it cannot be raised (a callback on a C++ thread, a cancel
// token's is_set): kept, with the GIL, and raised later by the caller. Only touched with the
// GIL held.
struct PendingError {
  py::object type, value, trace;
  explicit operator bool() const { return static_cast<bool>(type); }
  void Catch(py::error_already_set& e) {
    if (type) return;  // the first one wins
    type = e.type();
    value = e.value();
    trace = e.trace();
  }
  void CatchCurrent() {  // from the error indicator (PyErr_Occurred)
    PyObject *t = nullptr, *v = nullptr, *tb = nullptr;
    PyErr_Fetch(&t, &v, &tb);
    if (type) {
      Py_XDECREF(t), Py_XDECREF(v), Py_XDECREF(tb);
      return;
    }
    type = py::reinterpret_steal<py::object>(t);
    value = py::reinterpret_steal<py::object>(v);
    trace = py::reinterpret_steal<py::object>(tb);
  }
  [[noreturn]] void Raise() {
    PyErr_Restore(type.release().ptr(), value.release().ptr(), trace.release().ptr());
    throw py::error_already_set();
  }
  bool Is(PyObject* kind) const { return type && PyErr_GivenExceptionMatches(type.ptr(), kind); }
};

// How a watched call ended, besides its value.
struct Watched {
  bool sigint = false;     // a Ctrl-C (SIGINT taken over, or a KeyboardInterrupt from a handler)
  bool cancelled = false;  // the cancel token was set
  PendingError error;      // another exception from a handler, a callback or is_set()
};

// Runs `body` (a solve or a simulation that polls `*stop`) with the GIL released, Ctrl-C and
// `cancel` (None: none) watched as above. An exception from the body is rethrown; the others
// are reported in `*w` (the caller raises them).
template <class R, class Body>
R RunWatched(std::atomic<bool>* stop, py::handle cancel, Body body, Watched* w) {
  const SigintWatch watch = HowToWatchSigint();
  const bool poll = watch == SigintWatch::kPoll || !cancel.is_none();
  struct sigaction theirs {};
  struct Restore {  // also when the body throws
    bool active = false;
    struct sigaction* theirs;
    ~Restore() {
      if (!active) return;
      sigaction(SIGINT, theirs, nullptr);
      g_sigint_stop = nullptr;
    }
  } restore{false, &theirs};
  if (watch == SigintWatch::kTakeOver) {
    struct sigaction ours {};
    ours.sa_handler = OnSigint;
    sigemptyset(&ours.sa_mask);
    g_sigint_seen = 0;
    g_sigint_stop = stop;
    sigaction(SIGINT, &ours, &theirs);
    restore.active = true;
  }
  R result;
  if (!poll) {
    {
      py::gil_scoped_release release;
      result = body();
    }
    w->sigint = watch == SigintWatch::kTakeOver && g_sigint_seen;
    return result;
  }
  std::exception_ptr failure;
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;
  py::object is_set = cancel.is_none() ? py::object() : cancel.attr("is_set");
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
      if (watch == SigintWatch::kPoll && PyErr_CheckSignals() != 0) {
        if (PyErr_ExceptionMatches(PyExc_KeyboardInterrupt)) {
          PyErr_Clear();
          w->sigint = true;
        } else {
          w->error.CatchCurrent();
        }
        stop->store(true);
      } else if (is_set) {
        try {
          if (py::bool_(is_set())) {
            w->cancelled = true;
            stop->store(true);
          }
        } catch (py::error_already_set& e) {
          w->error.Catch(e);
          stop->store(true);
        }
      }
      state = PyEval_SaveThread();
      lock.lock();
    }
  }
  worker.join();
  PyEval_RestoreThread(state);
  if (watch == SigintWatch::kTakeOver && g_sigint_seen) w->sigint = true;
  if (failure) std::rethrow_exception(failure);
  return result;
}

}  // namespace idprtl::python
