"""The public functions of ``idprtl`` (docs/python.md): thin Python wrappers of the C++
extension ``idprtl._idprtl`` that check their arguments, accept ``os.PathLike`` paths, and carry
docstrings and signatures (``help()``, ``inspect.signature``).

Every wrong argument raises ``TypeError`` (wrong type) or ``ValueError`` / ``SpecError`` (wrong
value), with the function's and the parameter's name; none crashes the interpreter.
"""
import json
import math
import numbers
import os
import re

from . import _idprtl
from ._idprtl import Plan, Problem, Result, SpecError

_UINT64_MAX = 2 ** 64 - 1
_INT_MAX = 2 ** 31 - 1


# ------------------------------------------------------------------------- argument checks

def _type_name(value):
    return type(value).__name__


def _check_problem(func, value, name="problem"):
    if not isinstance(value, Problem):
        raise TypeError("%s: %s must be an idprtl.Problem (load_spec, load_spec_string), not %s"
                        % (func, name, _type_name(value)))
    return value


def _check_plan(func, value, name="plan"):
    if not isinstance(value, Plan):
        raise TypeError("%s: %s must be an idprtl.Plan (Result.plan, load_plan, Plan(...)), not %s"
                        % (func, name, _type_name(value)))
    return value


def _check_int(func, name, value, minimum=None, maximum=_INT_MAX, allow_none=False):
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError("%s: %s must be an int%s, not %s"
                        % (func, name, " or None" if allow_none else "", _type_name(value)))
    value = int(value)
    if minimum is not None and value < minimum:
        raise ValueError("%s: %s must be at least %d, got %d" % (func, name, minimum, value))
    if maximum is not None and value > maximum:
        raise ValueError("%s: %s must be at most %d, got %d" % (func, name, maximum, value))
    return value


def _check_float(func, name, value, allow_none=False):
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError("%s: %s must be a number%s, not %s"
                        % (func, name, " or None" if allow_none else "", _type_name(value)))
    value = float(value)
    if not math.isfinite(value):
        raise ValueError("%s: %s must be finite, got %r" % (func, name, value))
    return value


def _check_bool(func, name, value):
    if not isinstance(value, (bool, numbers.Integral)) or value not in (0, 1):
        raise TypeError("%s: %s must be True or False, not %r" % (func, name, value))
    return bool(value)


def _check_str(func, name, value):
    if not isinstance(value, str):
        raise TypeError("%s: %s must be a str, not %s" % (func, name, _type_name(value)))
    if "\0" in value:
        raise ValueError("%s: %s contains a NUL character" % (func, name))
    return value


def _check_path(func, name, value):
    """A str, bytes or os.PathLike path, as a str."""
    try:
        path = os.fsdecode(os.fspath(value))
    except TypeError:
        raise TypeError("%s: %s must be a path (str or os.PathLike), not %s"
                        % (func, name, _type_name(value))) from None
    if "\0" in path:
        raise ValueError("%s: %s contains a NUL character" % (func, name))
    return path


# ------------------------------------------------------------------------- loading

def load_spec(path):
    """Reads and checks a spec file (YAML; str or os.PathLike) and returns a Problem.

    Raises SpecError (a ValueError) with the command line's one-line message
    ``FILE: KEY: REASON``."""
    return _idprtl.load_spec(_check_path("load_spec", "path", path))


def load_spec_string(text, file_name="<string>"):
    """A Problem from the spec's YAML text; ``file_name`` is used in messages."""
    return _idprtl.load_spec_string(_check_str("load_spec_string", "text", text),
                                    _check_str("load_spec_string", "file_name", file_name))


def load_plan(path):
    """Reads a plan file (str or os.PathLike). SpecError if malformed or without a plan."""
    return _idprtl.load_plan(_check_path("load_plan", "path", path))


def load_plan_string(text, file_name="<string>"):
    """A Plan from a plan file's JSON text (``Plan.to_json()``, ``Result.to_json()``);
    ``file_name`` is used in messages. SpecError if malformed or without a plan."""
    return _idprtl.load_plan_string(_check_str("load_plan_string", "text", text),
                                    _check_str("load_plan_string", "file_name", file_name))


# ------------------------------------------------------------------------- solving

def solve(problem, seed=0, time_limit=60.0, max_bound=None, samples=None, *, progress=None,
          cancel=None):
    """Synthesizes a plan for ``problem`` and returns a Result.

    seed, time_limit (seconds), max_bound, samples: None means the spec's ``solver:`` value,
    else the default (0, 60, automatic, 2000); given values win over the spec's, as the
    command-line flags do. Same seed, same plan.

    progress: None, or a callable called after every iteration with a dict: ``iteration``,
    ``bound``, ``cells``, ``deepest_cell``, ``elapsed`` (seconds), ``vertices``, ``success``,
    ``outcome`` and ``path`` (the readable abstract path). An exception it raises stops the
    solve and propagates.

    cancel: None, or any object with ``is_set()`` (a threading.Event, ...), polled every
    20 ms; once it is set the solve ends ``unknown`` with the message ``"cancelled"``.

    Ctrl-C (on the main thread) stops the solve within a fraction of a second and raises
    KeyboardInterrupt; the Result so far is its attribute ``result``."""
    _check_problem("solve", problem)
    seed = _check_int("solve", "seed", seed, 0, _UINT64_MAX, allow_none=True)
    time_limit = _check_float("solve", "time_limit", time_limit, allow_none=True)
    if time_limit is not None and not 0 < time_limit <= 1e9:
        raise ValueError("solve: time_limit must be positive and at most 1e9 s, got %r" % time_limit)
    max_bound = _check_int("solve", "max_bound", max_bound, 1, allow_none=True)
    samples = _check_int("solve", "samples", samples, 1, allow_none=True)
    if progress is not None and not callable(progress):
        raise TypeError("solve: progress must be callable or None, not %s" % _type_name(progress))
    if cancel is not None and not callable(getattr(cancel, "is_set", None)):
        raise TypeError("solve: cancel must have an is_set() method (e.g. a threading.Event) or be "
                        "None, not %s" % _type_name(cancel))
    return _idprtl.solve(problem, seed, time_limit, max_bound, samples, progress, cancel)


def verify(problem, plan):
    """``(valid, message)`` of the independent verifier: the verdict of ``idprtl verify``.

    A plan made for another spec, or one that does not fit this spec's sizes, raises
    SpecError (bad input, not an invalid plan)."""
    return _idprtl.verify(_check_problem("verify", problem), _check_plan("verify", plan))


def simulate(problem, plan, runs=1000, seed=0, threads=None, *, laps=None, feedback=True):
    """Closed-loop Monte Carlo of ``plan`` (``idprtl simulate``); the report as a dict (the
    JSON of ``idprtl simulate --out``).

    runs >= 1; seed: the batch's seed (the result depends on (seed, runs) only); threads:
    None (all CPUs) or >= 1; laps: None (until the loop settles) or >= 1; feedback: the
    spec's LQR feedback (False: open loop). Ctrl-C stops the batch and raises
    KeyboardInterrupt; the report over the runs that finished is its attribute ``report``."""
    _check_problem("simulate", problem)
    _check_plan("simulate", plan)
    runs = _check_int("simulate", "runs", runs, 1)
    seed = _check_int("simulate", "seed", seed, 0, _UINT64_MAX)
    threads = _check_int("simulate", "threads", threads, 1, 1024, allow_none=True)
    laps = _check_int("simulate", "laps", laps, 1, allow_none=True)
    feedback = _check_bool("simulate", "feedback", feedback)
    return _idprtl.simulate(problem, plan, runs, seed, threads, laps=laps, feedback=feedback)


def tune_process_allocator():
    """Process-wide malloc tuning for processes that solve many problems
    (idprtl/allocator.h); the sweep's workers call it. True if the C library accepted it."""
    return _idprtl.tune_process_allocator()


# ------------------------------------------------------------------------- Plan

def _plan_new(self, problem, inputs, loop_start=None):
    """A plan of your own inputs (steps x inputs); its beliefs are computed from the problem's
    initial belief. loop_start: None (no loop) or the step the run repeats from."""
    _check_problem("Plan", problem)
    if inputs is None or isinstance(inputs, (str, bytes, dict)):
        raise TypeError("Plan: inputs must be an array of shape (steps, inputs), not %s"
                        % _type_name(inputs))
    import numpy as np
    try:
        arr = np.asarray(inputs, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise TypeError("Plan: inputs must be an array of numbers of shape (steps, inputs): %s" % e) from None
    loop_start = _check_int("Plan", "loop_start", loop_start, 0, allow_none=True)
    _plan_init(self, problem, arr, loop_start)


def _plan_to_dict(self):
    """The plan file as a dict (``json.loads(self.to_json())``)."""
    return json.loads(self.to_json())


def _plan_from_dict(d, file_name="<dict>"):
    """A Plan from a plan file as a dict (``Plan.to_dict()``); SpecError names ``file_name``."""
    if not isinstance(d, dict):
        raise TypeError("Plan.from_dict: d must be a dict, not %s" % _type_name(d))
    try:
        text = json.dumps(d, allow_nan=False, default=_json_default)
    except (TypeError, ValueError) as e:
        raise ValueError("Plan.from_dict: d is not a plan file's JSON: %s" % e) from None
    return load_plan_string(text, _check_str("Plan.from_dict", "file_name", file_name))


def _json_default(value):
    import numpy as np
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError("%s is not JSON serializable" % _type_name(value))


# Pickling: a Problem as its text and source name, a Plan and a Result through their JSON
# (the numbers round-trip exactly: the pickled copy is bit-identical).

def _problem_reduce(self):
    return (load_spec_string, (self.spec_text, self.source))


def _plan_reduce(self):
    return (_plan_from_state, (self.to_json(), self.source, self.problem))


def _plan_from_state(text, source, problem=None):
    plan = load_plan_string(text, source)
    return plan if problem is None else _idprtl.plan_with_problem(plan, problem)


def _result_reduce(self):
    stats = self.statistics
    problem = self.plan.problem if self.plan is not None else None
    return (_result_from_state, (self.to_json(), self.message, repr(self)[len("<idprtl.Result "):-1], stats,
                                 problem))


def _result_from_state(text, message, brief, statistics, problem=None):
    return _idprtl.result_from_state(text, message, brief, statistics, problem)


# ------------------------------------------------------------------------- Problem from Python

_PLAIN_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_.]*$")


def _flow(value, where):
    """`value` as YAML flow text: numbers exactly (repr), numpy arrays as nested lists."""
    import numpy as np
    if isinstance(value, np.ndarray):
        value = value.tolist()
    elif isinstance(value, np.generic):
        value = value.item()
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        f = float(value)
        if math.isnan(f):
            return ".nan"  # the loader names the key
        if math.isinf(f):
            return ".inf" if f > 0 else "-.inf"
        return repr(f)
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a YAML double-quoted scalar
    if isinstance(value, dict):
        return "{" + ", ".join(_key(k, where) + ": " + _flow(v, "%s.%s" % (where, k)) for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_flow(v, "%s[%d]" % (where, i)) for i, v in enumerate(value)) + "]"
    raise TypeError("Problem.from_dict: d: %s: a %s cannot be written in a spec" % (where, _type_name(value)))


def _key(k, where):
    if not isinstance(k, str):
        raise TypeError("Problem.from_dict: d: %s: keys must be str, not %s" % (where, _type_name(k)))
    return k if _PLAIN_KEY.match(k) else json.dumps(k)


def _block(d, indent, where):
    lines = []
    for k, v in d.items():
        path = k if not where else "%s.%s" % (where, k)
        if isinstance(v, dict) and v and indent < 4:
            lines.append(" " * indent + _key(k, where) + ":")
            lines += _block(v, indent + 2, path)
        else:
            lines.append(" " * indent + _key(k, where) + ": " + _flow(v, path))
    return lines


def _problem_from_dict(d, file_name="<dict>"):
    """A Problem from the spec's structure as a dict (the YAML file's keys), with numpy arrays
    allowed where the YAML has matrices or vectors, predicates of idprtl.formula (box,
    halfspace) allowed in ``predicates``, and an idprtl.formula formula as ``formula``.

    It is checked by the same loader as a file, with the same messages ``FILE: KEY: REASON``
    (FILE is ``file_name``, by default ``<dict>``). ``to_yaml()`` gives its text."""
    from .formula import Formula, Predicate
    if not isinstance(d, dict):
        raise TypeError("Problem.from_dict: d must be a dict, not %s" % _type_name(d))
    _check_str("Problem.from_dict", "file_name", file_name)
    d = dict(d)
    preds = d.get("predicates")
    names = {}
    if isinstance(preds, dict):
        preds = dict(preds)
        for name, p in preds.items():
            if isinstance(p, Predicate):
                if p.spec is None:
                    raise ValueError("Problem.from_dict: d: predicates.%s: ap(%r) names a predicate, it does "
                                     "not define one (use box or halfspace)" % (name, p.name))
                names[id(p)] = name
                preds[name] = p.spec
    formula = d.get("formula")
    if isinstance(formula, Formula):
        if preds is None:
            preds = {}
        if isinstance(preds, dict):
            for p in formula.predicates():
                if id(p) in names:
                    continue
                if p.spec is None:  # ap(name): by name
                    names[id(p)] = p.name
                    continue
                name = p.name
                if name is None:
                    i = 1
                    while "p%d" % i in preds:
                        i += 1
                    name = "p%d" % i
                if name in preds:
                    raise ValueError("Problem.from_dict: d: predicates.%s: two different predicates have "
                                     "this name" % name)
                preds[name] = p.spec
                names[id(p)] = name
        d["formula"] = formula._render(lambda p: names.get(id(p)) or p._own_name())
    if preds is not None:
        d["predicates"] = preds
    text = "\n".join(_block(d, 0, "")) + "\n"
    return _idprtl.load_spec_string(text, file_name)


def _problem_to_yaml(self):
    """The spec's YAML text: the text it was loaded from (a file, a string, or the one
    Problem.from_dict wrote); it loads back to an equal problem."""
    return self.spec_text


_plan_init = Plan.__init__


def _named(f, cls, name):
    f.__name__, f.__qualname__ = name, "%s.%s" % (cls.__name__, name)
    return f


def _install():
    Problem.__reduce__ = _problem_reduce
    Plan.__reduce__ = _plan_reduce
    Plan.__init__ = _named(_plan_new, Plan, "__init__")
    Result.__reduce__ = _result_reduce
    Plan.to_dict = _named(_plan_to_dict, Plan, "to_dict")
    Problem.from_dict = staticmethod(_named(_problem_from_dict, Problem, "from_dict"))
    Problem.to_yaml = _named(_problem_to_yaml, Problem, "to_yaml")
    Plan.from_dict = staticmethod(_named(_plan_from_dict, Plan, "from_dict"))
    from . import display
    Plan._repr_html_ = _named(display.plan_html, Plan, "_repr_html_")
    Result._repr_html_ = _named(display.result_html, Result, "_repr_html_")


_install()
