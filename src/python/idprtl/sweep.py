"""Sweeps of specs x seeds on Dask distributed: one task per (spec, seed) solve.

    python3 -m idprtl.sweep SPEC... --seeds N [--workers K] [--scheduler ADDRESS]
                            [--time-limit S] [--max-bound K] [--samples N] --out results.csv

By default the tasks run on a LocalCluster of K worker processes (one thread each); with
--scheduler they run on an existing cluster (e.g. `dask-scheduler` plus `dask-worker ADDRESS` on
the lab's machines, each of which can `import idprtl`). The client reads the spec files and sends
their text, so the workers need no shared file system. Every solve is deterministic per seed, so
the rows equal those of serial solves except `seconds` (and `wall_seconds`).

The CSV has the columns spec, seed, status, seconds, iterations, bound, steps, verified
(`yes`, `NO: <the verifier's message>`, or empty when there is no plan); a progress bar goes
to stderr (a line every 5 s when not a terminal, also while no solve finishes). Exit status: 0,
or 1 if any plan called feasible fails the verifier (a bug), 2 for bad input (a spec that does
not load, an --out whose folder does not exist, a scheduler not reached within 5 s: one line
on stderr, nothing written).

From Python: `idprtl.sweep.run(specs, seeds, ...)` returns a pandas DataFrame, one row per
(spec, seed) in that order, with the CSV's columns and a few more: message, stage (which
continuous stage found the plan), proof (the tag of an `infeasible` verdict's proof),
loop_start, plan_digest, and wall_seconds: the wall clock of the solve() call on the worker.
Without a plan, steps, loop_start, verified and plan_digest are missing values (pd.NA), and
steps and loop_start have the nullable integer dtype Int64. `run_rows(...)` gives the same
rows as dicts, as the CSV writes them.
"""
import argparse
import csv
import hashlib
import io
import os
import sys
import time

COLUMNS = ["spec", "seed", "status", "seconds", "iterations", "bound", "steps", "verified"]

_problems = {}  # per worker process: (file name, spec text) -> Problem
_tuned = []  # per worker process: whether tune_process_allocator() ran


def solve_task(spec, text, seed, time_limit=None, max_bound=None, samples=None):
    """One solve (runs on a worker): the row of the (spec, seed) pair. `time_limit` None: the
    spec's solver.time_limit, else 60 s (as `idprtl solve` without --time-limit)."""
    import idprtl
    if not _tuned:
        # As `idprtl solve` does at start-up: without it, a Z3 context's 17 MB of tables are
        # often faulted in again by every later solve (include/idprtl/allocator.h).
        _tuned.append(idprtl.tune_process_allocator())
    key = (spec, text)
    problem = _problems.get(key)
    if problem is None:
        problem = _problems[key] = idprtl.load_spec_string(text, spec)
    t0 = time.perf_counter()
    result = idprtl.solve(problem, seed=seed, time_limit=time_limit, max_bound=max_bound, samples=samples)
    wall = time.perf_counter() - t0
    plan = result.plan
    row = {
        "spec": spec, "seed": seed, "status": result.status,
        "seconds": result.statistics["total_seconds"],
        "iterations": result.statistics["iterations"], "bound": result.statistics["bound"],
        "steps": "", "verified": "", "message": result.message, "proof": result.proof, "stage": result.statistics["stage"], "loop_start": "",
        "plan_digest": "", "wall_seconds": wall,
    }
    if plan is not None:
        valid, message = idprtl.verify(problem, plan)
        row["steps"] = plan.steps
        row["loop_start"] = "" if plan.loop_start is None else plan.loop_start
        row["verified"] = "yes" if valid else "NO: " + message
        digest = hashlib.sha256(plan.inputs.tobytes())
        digest.update(repr(plan.loop_start).encode())
        row["plan_digest"] = digest.hexdigest()
    return row


PROGRESS_EVERY = 5.0  # seconds between progress lines (not on a terminal)


class _Bar:
    """A progress bar on stderr: redrawn in place on a terminal, else a line every
    PROGRESS_EVERY seconds, also while no task finishes (tick()); it then counts the workers,
    so that a sweep whose workers are all gone says so."""

    def __init__(self, total, stream=None, workers=None):
        self.total, self.done, self.stream = total, 0, stream or sys.stderr
        self.counts = {}
        self.workers = workers  # a callable: the number of workers now, or None
        self.start = self.last = time.monotonic()
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()

    def update(self, row):
        self.done += 1
        self.counts[row["status"]] = self.counts.get(row["status"], 0) + 1
        now = time.monotonic()
        if self.tty or now - self.last >= PROGRESS_EVERY or self.done == self.total:
            self._draw(now)

    def tick(self):
        """Called while waiting: a line when PROGRESS_EVERY seconds passed since the last."""
        now = time.monotonic()
        if now - self.last >= PROGRESS_EVERY:
            self._draw(now)

    def _draw(self, now):
        self.last = now
        width = 30
        filled = int(width * self.done / max(1, self.total))
        counts = ", ".join("%d %s" % (v, k) for k, v in sorted(self.counts.items()))
        line = "[%s%s] %d/%d solves, %.1f s (%s)" % ("#" * filled, "." * (width - filled), self.done,
                                                     self.total, now - self.start, counts)
        if self.workers is not None and self.done < self.total:
            try:
                n = self.workers()
            except Exception:  # noqa: BLE001 -- a progress line never stops the sweep
                n = None
            if n is not None:
                line += ", %d worker%s" % (n, "" if n == 1 else "s")
                if n == 0:
                    line += " (waiting for workers)"
        self.stream.write(("\r" + line) if self.tty else line + "\n")
        if self.tty and self.done == self.total:
            self.stream.write("\n")
        self.stream.flush()


class SchedulerError(ConnectionError):
    """The scheduler given by address cannot be reached (or the address is malformed)."""


CONNECT_TIMEOUT = 5.0  # seconds to reach a --scheduler


def _connect(scheduler):
    """A Client of the scheduler at `scheduler`, or SchedulerError (one line) within
    CONNECT_TIMEOUT seconds. Dask's own log lines about the failed attempt are held back."""
    import logging
    from distributed import Client
    loggers = [logging.getLogger(n) for n in ("distributed", "distributed.client", "distributed.core")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL)
    try:
        return Client(scheduler, timeout=CONNECT_TIMEOUT)
    except (OSError, ValueError, TypeError) as e:
        # OSError: "Timed out trying to connect to ... after 5 s", refused, unknown host;
        # ValueError: a malformed address. (TimeoutError is an OSError.)
        reason = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise SchedulerError("cannot reach the scheduler %s: %s" % (scheduler, reason)) from None
    finally:
        for lg, level in zip(loggers, levels):
            lg.setLevel(level)


def _read_specs(specs):
    """(name, text) per spec; loads each once so that a bad spec fails before any task runs."""
    import idprtl
    out = []
    if isinstance(specs, (str, bytes, os.PathLike)):
        raise TypeError("sweep.run: specs must be a list of spec paths, not one path")
    for spec in specs:
        try:
            spec = os.fsdecode(os.fspath(spec))
        except TypeError:
            raise TypeError("sweep.run: specs must be paths (str or os.PathLike), not %s"
                            % type(spec).__name__) from None
        try:
            with open(spec, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise idprtl.SpecError("%s: cannot open file (%s)" % (spec, e.strerror or e))
        idprtl.load_spec_string(text, spec)  # raises SpecError with the CLI's message
        out.append((spec, text))
    return out


def _worker_environment():
    """PYTHONPATH for LocalCluster workers, so that they import this same idprtl package."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    paths = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    if here not in paths:
        os.environ["PYTHONPATH"] = os.pathsep.join([here] + paths)


FRAME_COLUMNS = COLUMNS + ["message", "proof", "stage", "loop_start", "plan_digest", "wall_seconds"]


def run(specs, seeds, workers=None, scheduler=None, time_limit=None, max_bound=None, samples=None,
        progress=True, client=None):
    """Solves every (spec, seed) pair, seed in range(seeds) (or the given list of seeds), as
    Dask tasks; returns a pandas DataFrame, one row per pair in (spec, seed) order (columns:
    FRAME_COLUMNS). `client`: an existing distributed.Client; else `scheduler` (an address) or
    a LocalCluster of `workers` processes (default: the CPU count)."""
    import pandas as pd
    rows = run_rows(specs, seeds, workers=workers, scheduler=scheduler, time_limit=time_limit,
                    max_bound=max_bound, samples=samples, progress=progress, client=client)
    frame = pd.DataFrame([{k: (pd.NA if r[k] == "" and k in _MISSING_IF_EMPTY else r[k]) for k in FRAME_COLUMNS}
                          for r in rows], columns=FRAME_COLUMNS)
    for k in ("steps", "loop_start"):
        frame[k] = frame[k].astype("Int64")
    for k in ("seed", "iterations", "bound"):
        frame[k] = frame[k].astype("int64")
    for k in ("seconds", "wall_seconds"):
        frame[k] = frame[k].astype("float64")
    return frame


_MISSING_IF_EMPTY = {"steps", "loop_start", "verified", "plan_digest"}


def run_rows(specs, seeds, workers=None, scheduler=None, time_limit=None, max_bound=None, samples=None,
             progress=True, client=None):
    """run(), the rows as dicts (empty strings where a plan's fields are missing)."""
    seed_list = list(range(seeds)) if isinstance(seeds, int) else list(seeds)
    texts = _read_specs(specs)  # before importing Dask: bad input fails fast
    from distributed import Client, LocalCluster, wait

    cluster = None
    own_client = client is None
    if client is None:
        if scheduler:
            client = _connect(scheduler)
        else:
            _worker_environment()
            cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                                   processes=True, dashboard_address=None)
            client = Client(cluster)
    try:
        futures = {}
        for i, (spec, text) in enumerate(texts):
            for j, seed in enumerate(seed_list):
                f = client.submit(solve_task, spec, text, seed, time_limit, max_bound, samples, pure=False)
                futures[f] = (i, j)
        bar = _Bar(len(futures), workers=lambda: len(client.scheduler_info().get("workers", {}))) \
            if progress else None
        rows = [[None] * len(seed_list) for _ in texts]
        pending = set(futures)
        while pending:
            try:  # wake up at least once a second, so that the bar draws while nothing finishes
                done, pending = wait(pending, timeout=1.0, return_when="FIRST_COMPLETED")
            except TimeoutError:
                done = ()
            for f in sorted(done, key=lambda f: futures[f]):
                row = f.result()
                i, j = futures[f]
                rows[i][j] = row
                if bar:
                    bar.update(row)
            if bar and not done:
                bar.tick()
        return [r for per_spec in rows for r in per_spec]
    finally:
        if own_client:
            client.close()
            if cluster is not None:
                cluster.close()


def check_out(path):
    """The reason the CSV cannot be written to `path` (its folder missing, not a folder, or
    `path` a folder), or None. Folders are never created: a typo in --out is an error."""
    directory = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        return "'%s' is a directory" % path
    if not os.path.exists(directory):
        return "the directory '%s' does not exist (it is not created)" % directory
    if not os.path.isdir(directory):
        return "'%s' is not a directory" % directory
    if not os.access(directory, os.W_OK):
        return "the directory '%s' is not writable" % directory
    return None


def write_csv(rows, path, columns=COLUMNS):
    """Writes the rows (the given columns) atomically; the folder must exist (check_out)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    why = check_out(path)
    if why is not None:
        raise FileNotFoundError("write_csv: %s" % why)
    directory = os.path.dirname(os.path.abspath(path))
    tmp = os.path.join(directory, ".%s.tmp%d" % (os.path.basename(path), os.getpid()))
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(buf.getvalue())
    os.replace(tmp, path)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m idprtl.sweep", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("specs", nargs="+", metavar="SPEC")
    ap.add_argument("--seeds", type=int, required=True, help="seeds 0..N-1 per spec")
    ap.add_argument("--workers", type=int, default=None, help="LocalCluster worker processes (default: CPUs)")
    ap.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")
    ap.add_argument("--time-limit", type=float, default=None,
                    help="seconds per solve (default: the spec's solver.time_limit, else 60)")
    ap.add_argument("--max-bound", type=int, default=None)
    ap.add_argument("--samples", type=int, default=None)
    ap.add_argument("--out", required=True, help="CSV file to write")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    a = ap.parse_args(argv)
    import idprtl
    for name, value, low in (("--seeds", a.seeds, 1), ("--workers", a.workers, 1),
                             ("--max-bound", a.max_bound, 1), ("--samples", a.samples, 1)):
        if value is not None and value < low:
            print("idprtl.sweep: %s: must be at least %d, got %d" % (name, low, value), file=sys.stderr)
            return 2
    if a.time_limit is not None and not a.time_limit > 0:
        print("idprtl.sweep: --time-limit: must be positive", file=sys.stderr)
        return 2
    why = check_out(a.out)  # before the sweep: a typo must not cost the sweep's time
    if why is not None:
        print("idprtl.sweep: --out: %s" % why, file=sys.stderr)
        return 2
    try:
        rows = run_rows(a.specs, a.seeds, workers=a.workers, scheduler=a.scheduler, time_limit=a.time_limit,
                   max_bound=a.max_bound, samples=a.samples, progress=not a.quiet)
    except idprtl.SpecError as e:
        print(e, file=sys.stderr)
        return 2
    except SchedulerError as e:
        print("idprtl.sweep: --scheduler: %s" % e, file=sys.stderr)
        return 2
    write_csv(rows, a.out)
    print("wrote %s (%d solves)" % (a.out, len(rows)))
    return 1 if any(r["status"] == "feasible" and r["verified"] != "yes" for r in rows) else 0


if __name__ == "__main__":
    # Run the imported module's main, so that the tasks refer to idprtl.sweep.solve_task (a
    # function of __main__ would be shipped by value).
    from idprtl import sweep as _sweep
    sys.exit(_sweep.main())
