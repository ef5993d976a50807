"""python3 -m idprtl.sweep on a LocalCluster of 2 workers equals the serial solves."""
import csv
import os
import subprocess
import sys
import threading
import time

import pytest

from idprtl import sweep
from conftest import spec_path

SPECS = [spec_path("examples/reach_avoid.yaml"), spec_path("examples/either_or_active.yaml"),
         spec_path("examples/infeasible_by_abstraction.yaml")]
SEEDS = 3


def test_sweep_on_two_workers_equals_serial_solves(tmp_path):
    out = tmp_path / "results.csv"
    p = subprocess.run([sys.executable, "-m", "idprtl.sweep", *SPECS, "--seeds", str(SEEDS), "--workers", "2",
                        "--time-limit", "20", "--out", str(out)],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "%d/%d solves" % (len(SPECS) * SEEDS, len(SPECS) * SEEDS) in p.stderr  # the progress bar
    with open(out) as f:
        reader = csv.DictReader(f)
        assert reader.fieldnames == sweep.COLUMNS
        rows = list(reader)
    assert len(rows) == len(SPECS) * SEEDS
    # The same rows from serial solves in this process (all but the time).
    for row in rows:
        with open(row["spec"]) as f:
            serial = sweep.solve_task(row["spec"], f.read(), int(row["seed"]), 20.0)
        for column in sweep.COLUMNS:
            if column != "seconds":
                assert row[column] == str(serial[column]), (row, column)
        assert float(row["seconds"]) > 0
    statuses = {r["status"] for r in rows}
    assert statuses == {"feasible", "infeasible"}
    assert all(r["verified"] == "yes" for r in rows if r["status"] == "feasible")


def test_sweep_on_an_existing_cluster_returns_the_serial_plans():
    # An existing cluster, as a lab's (`--scheduler ADDRESS`): here a LocalCluster of 2 workers.
    from distributed import LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        frame = sweep.run(SPECS[:2], [0, 4], scheduler=cluster.scheduler_address, time_limit=20, progress=False)
    # A pandas DataFrame, one row per (spec, seed).
    import pandas as pd
    assert isinstance(frame, pd.DataFrame) and list(frame.columns) == sweep.FRAME_COLUMNS
    assert str(frame["steps"].dtype) == "Int64" and str(frame["seed"].dtype) == "int64"
    assert frame["seconds"].dtype == "float64" and (frame["status"] == "feasible").all()
    rows = frame.to_dict("records")
    assert [(os.path.basename(r["spec"]), r["seed"]) for r in rows] == [
        ("reach_avoid.yaml", 0), ("reach_avoid.yaml", 4), ("either_or_active.yaml", 0), ("either_or_active.yaml", 4)]
    for r in rows:
        with open(r["spec"]) as f:
            serial = sweep.solve_task(r["spec"], f.read(), r["seed"], 20.0)
        assert r["plan_digest"] and r["plan_digest"] == serial["plan_digest"]  # bit-identical inputs
        assert r["message"] == serial["message"]
        assert (r["steps"], r["verified"], r["bound"]) == (serial["steps"], serial["verified"], serial["bound"])


def test_sweep_frame_has_missing_values_without_a_plan():
    import pathlib
    from distributed import LocalCluster
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        frame = sweep.run([pathlib.Path(SPECS[2])], 2, scheduler=cluster.scheduler_address, time_limit=20,
                          progress=False)
    assert list(frame["spec"]) == [SPECS[2]] * 2
    assert list(frame["status"]) == ["infeasible", "infeasible"] and list(frame["seed"]) == [0, 1]
    assert frame["steps"].isna().all() and frame["verified"].isna().all() and frame["plan_digest"].isna().all()
    assert (frame["proof"] != "").all()
    import pytest
    with pytest.raises(TypeError, match="list of spec paths"):
        sweep.run(SPECS[0], 1)
    with pytest.raises(TypeError, match="specs must be paths"):
        sweep.run([None], 1)


def test_sweep_bad_spec_is_one_line_and_writes_nothing(tmp_path):
    out = tmp_path / "results.csv"
    bad = spec_path("invalid/A_not_square.yaml")
    p = subprocess.run([sys.executable, "-m", "idprtl.sweep", SPECS[0], bad, "--seeds", "2", "--out", str(out)],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=60)
    assert p.returncode == 2
    assert p.stderr.strip().splitlines() == [bad + ": system.A: expected a square matrix, got 2 x 3"]
    assert not out.exists()
    p = subprocess.run([sys.executable, "-m", "idprtl.sweep", SPECS[0], "--seeds", "0", "--out", str(out)],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=60)
    assert p.returncode == 2 and "--seeds: must be at least 1" in p.stderr and not out.exists()


def run_sweep(*args, timeout=60):
    start = time.monotonic()
    p = subprocess.run([sys.executable, "-m", "idprtl.sweep", *args], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True, timeout=timeout)
    return p, time.monotonic() - start


def test_bad_scheduler_address_is_one_line_and_exit_2_within_10_s(tmp_path):
    out = tmp_path / "results.csv"
    for address in ("tcp://127.0.0.1:1", "nonsense::x"):  # nothing listens there; malformed
        p, seconds = run_sweep(SPECS[0], "--seeds", "1", "--scheduler", address, "--out", str(out))
        assert p.returncode == 2, p.stderr
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1, p.stderr
        assert lines[0].startswith("idprtl.sweep: --scheduler: cannot reach the scheduler %s: " % address)
        assert seconds < 10, seconds
        assert not out.exists()


def test_out_in_a_missing_directory_is_an_error_not_created(tmp_path):
    out = tmp_path / "no" / "such" / "results.csv"
    p, seconds = run_sweep(SPECS[0], "--seeds", "1", "--out", str(out))
    assert p.returncode == 2
    assert p.stderr.strip().splitlines() == [
        "idprtl.sweep: --out: the directory '%s' does not exist (it is not created)" % out.parent]
    assert not (tmp_path / "no").exists()
    p, _ = run_sweep(SPECS[0], "--seeds", "1", "--out", str(tmp_path))  # a directory
    assert p.returncode == 2 and "is a directory" in p.stderr
    with pytest.raises(FileNotFoundError, match="does not exist"):
        sweep.write_csv([], str(out))
    assert not (tmp_path / "no").exists()


def test_progress_lines_come_every_5_s_while_no_task_finishes(tmp_path):
    # A scheduler without workers: no task can finish, yet the progress lines come, and say
    # that there are no workers.
    from distributed import LocalCluster
    with LocalCluster(n_workers=0, processes=True, dashboard_address=None) as cluster:
        proc = subprocess.Popen([sys.executable, "-m", "idprtl.sweep", SPECS[0], "--seeds", "1", "--scheduler",
                                 cluster.scheduler_address, "--out", str(tmp_path / "r.csv")],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        lines, stamps = [], []

        def read():
            for line in proc.stderr:  # stamped as they come
                if "solves" in line:
                    lines.append(line.rstrip("\n"))
                    stamps.append(time.monotonic())

        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        deadline = time.monotonic() + 25
        try:
            while time.monotonic() < deadline and len(lines) < 3:
                time.sleep(0.05)
        finally:
            proc.kill()
            proc.wait()
            reader.join(5)
        lines, stamps = lines[:3], stamps[:3]
    assert len(lines) == 3, lines
    assert all("0/1 solves" in line and "0 workers (waiting for workers)" in line for line in lines), lines
    gaps = [b - a for a, b in zip(stamps, stamps[1:])]
    assert all(4.0 < g < 7.5 for g in gaps), gaps  # every 5 s (PROGRESS_EVERY), loose for loaded machines
    assert sweep.PROGRESS_EVERY == 5.0
