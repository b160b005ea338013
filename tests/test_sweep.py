"""Parameter sweeps (``compare.sweep``) and their figures (``compare.plots_sweep``).

Every number is checked against the Python API (``mor.solve``) or a physical identity;
the parallel back-ends (process pool, dask LocalCluster on loopback) against the serial run.
A sweep is killed mid-way in a subprocess and restarted: no point lost or duplicated.
"""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from clirun import cli

import compare.sweep as sw
import compare.sweep.worker as sw_worker
import mor
from compare import options
from compare.sweep import SweepError, grid_points, parse_grid, read_journal, read_rows, sweep

PNG = b"\x89PNG\r\n\x1a\n"
REL = 1e-12
COATED = {"alpha": 0.6, "alpha0": 0.4, "tol": 1e-10, "outputs": ("K", "D", "V", "dP_extra")}




def tubeflow() -> str:
    exe = shutil.which("tubeflow") or str(Path(sys.executable).parent / "tubeflow")
    assert Path(exe).exists()
    return exe


def api(point: dict, base: dict = COATED):
    kw = {**base, **point}
    return mor.solve(kw["alpha"], kw.get("force", 0.0), tol=kw["tol"], alpha0=kw.get("alpha0"),
                     darcy=kw.get("darcy"), slip=kw.get("slip", math.inf))


def check_against_api(rows, base=COATED, keys=("K", "D", "V", "dP_extra")):
    for r in rows:
        assert r["error"] in ("", None), r["error"]
        # the swept values (run() reports slip = inf as null)
        ref = api({k: r[k] for k in ("darcy", "slip", "alpha", "alpha0") if r.get(k) is not None}, base)
        for k in keys:
            assert r[k] == pytest.approx(getattr(ref, k), rel=1e-11), (k, r["scene"])


# =========================================================================== grids
def test_grid_forms():
    g = parse_grid("alpha=lin:0.1:0.9:5")
    assert g.key == "alpha" and g.values == tuple(np.linspace(0.1, 0.9, 5))
    g = parse_grid("darcy=log:1e-5:1e-1:41")
    v = np.array(g.values)
    assert v[0] == 1e-5 and v[-1] == 1e-1 and v.size == 41
    np.testing.assert_allclose(v[1:] / v[:-1], 10 ** 0.1, rtol=1e-12)   # geometric
    assert parse_grid("slip=list:0.1,1,inf").values == (0.1, 1.0, math.inf)
    assert parse_grid("slip=0.1, 2").values == (0.1, 2.0)
    assert parse_grid("tol=1e-8").values == (1e-8,)
    assert parse_grid("method=list:mor").values == ("mor",)


def test_grid_points_cartesian_last_fastest():
    pts = grid_points([parse_grid("darcy=list:1,2"), parse_grid("slip=list:3,4,5")])
    assert pts == [{"darcy": d, "slip": s} for d in (1.0, 2.0) for s in (3.0, 4.0, 5.0)]


@pytest.mark.parametrize(("spec", "needle"), [
    ("dracy=1", "did you mean 'darcy'?"),
    ("darcy", "KEY=SPEC"),
    ("darcy=", "empty grid"),
    ("darcy=lin:0:1:0", "empty grid"),
    ("darcy=list:", "empty grid"),
    ("darcy=log:0:1:3", "START, STOP > 0"),
    ("darcy=log:1:2", "log:START:STOP:NUM"),
    ("darcy=lin:1:2:x", "whole number"),
    ("darcy=lin:1:2:1", "START = STOP"),
    ("darcy=lin:1:inf:3", "finite"),
    ("darcy=a,b", "not a number"),
    ("darcy=1,,2", "empty value"),
    ("darcy=1,1", "repeated"),
    ("outputs=K", "cannot be swept"),
    ("samples=0.1", "cannot be swept"),
    ("traction=1", "cannot be swept"),
    ("method=list:bem", "method must be one of"),
    ("method=lin:1:2:3", "list of values"),
])
def test_bad_grids_one_line_exit_2(tmp_path, capsys, spec, needle):
    with pytest.raises(SweepError, match=None) as info:
        parse_grid(spec)
    assert needle in str(info.value)
    rc, out, err = cli(capsys, "sweep", "--grid", "alpha=0.5", "--grid", spec, "-o", str(tmp_path / "r.csv"))
    assert (rc, out) == (2, "") and err.count("\n") == 1 and needle in err, err
    assert not (tmp_path / "r.csv").exists()


@pytest.mark.parametrize(("args", "needle"), [
    (["--grid", "alpha=0.5", "--grid", "alpha=0.6"], "given twice"),
    (["--grid", "alpha=0.5", "-o", "r.txt"], "unknown format"),
    (["--grid", "alpha=0.5", "--workers", "0"], "--workers"),
    (["--grid", "alpha=0.5", "--batch", "0"], "--batch"),
    (["bad.toml", "--grid", "alpha=0.5"], "no such scene file"),
])
def test_bad_sweep_arguments(tmp_path, capsys, monkeypatch, args, needle):
    monkeypatch.chdir(tmp_path)
    if "-o" not in args:
        args = [*args, "-o", "r.csv"]
    rc, out, err = cli(capsys, "sweep", *args)
    assert (rc, out) == (2, "") and err.count("\n") == 1 and needle in err, err


def test_malformed_scene_file_for_sweep(tmp_path, capsys):
    (tmp_path / "s.toml").write_text("alpha = 0.6\ndracy = 1\n")
    rc, out, err = cli(capsys, "sweep", str(tmp_path / "s.toml"), "--grid", "slip=1", "-o", str(tmp_path / "r.csv"))
    assert (rc, out) == (2, "") and "did you mean 'darcy'?" in err


# =========================================================================== running
def test_serial_sweep_matches_api(tmp_path):
    grids = [parse_grid("darcy=log:1e-4:1e-2:3"), parse_grid("slip=list:0.1,10,inf")]
    res = sweep(COATED, grids, tmp_path / "r.csv", workers=1, progress=False)
    assert (res.total, res.computed, res.skipped, res.failed) == (9, 9, 0, 0)
    rows = read_rows(tmp_path / "r.csv")
    assert [r["index"] for r in rows] == list(range(9))
    assert [(r["darcy"], r["slip"]) for r in rows] == [tuple(p.values()) for p in grid_points(grids)]
    check_against_api(rows)
    # gamma_tilde = slip / sqrt(darcy) in tube units (the effective Beavers-Joseph slip)
    for r in rows:
        if math.isfinite(r["slip"]):
            assert r["gamma_tilde"] == pytest.approx(r["slip"] / math.sqrt(r["darcy"]), rel=1e-12)
    assert not sw.journal_path(tmp_path / "r.csv").exists()


def test_each_row_is_its_own_command_line(tmp_path, capsys):
    sweep({"alpha": 0.5, "outputs": ("K", "V")}, [parse_grid("force=list:-10,0,10")], tmp_path / "r.json",
          workers=1, progress=False)
    for r in read_rows(tmp_path / "r.json"):
        rc, out, _ = cli(capsys, "solve", *r["scene"].split(), "--json")
        assert rc == 0 and json.loads(out)["V"] == r["V"]


def test_velocity_sweep_replaces_the_scenes_force(tmp_path):
    rows = sweep({"alpha": 0.5, "force": -20.0, "outputs": ("V",)}, [parse_grid("velocity=list:0.1,0.4")],
                 tmp_path / "r.csv", workers=1, progress=False).rows
    assert [r["V"] for r in rows] == pytest.approx([0.1, 0.4], rel=1e-12)
    assert [r["force"] for r in rows] == pytest.approx([mor.solve(0.5, velocity=v).force for v in (0.1, 0.4)],
                                                       rel=1e-12)


def test_unbounded_sweep_vectors_and_samples(tmp_path):
    """``method = "unbounded"`` (Chapter 3): vector results become velocity[0..2] columns."""
    from harmonic import unbounded as ub
    scene = {"method": "unbounded", "alpha": 0.5, "alpha0": 0.0, "outputs": ("V",), "samples": ((0.0, 0.0),)}
    rows = sweep(scene, [parse_grid("darcy=list:1e-3,1e-2"), parse_grid("slip=list:1,inf")], tmp_path / "u.csv",
                 workers=1, progress=False).rows
    assert all(r["error"] is None for r in rows)
    for r in rows:
        # tube units (4.118): particle radius alpha, Darcy number darcy / alpha**2 on the particle
        sol = ub.solve(ub.poiseuille(2.0, 0.0), darcy=r["darcy"] / 0.25, slip=r["slip"])
        assert [r[f"velocity[{i}]"] for i in range(3)] == pytest.approx(list(sol.velocity), abs=1e-14)
        assert r["V"] == pytest.approx(mor.solve(0.5, alpha0=0.0, darcy=r["darcy"], slip=r["slip"]).unbounded.V,
                                       rel=1e-10)
        assert isinstance(r["u_r[0]"], float)


def test_failed_points_are_recorded_and_counted(tmp_path, capsys):
    scene = tmp_path / "s.toml"
    scene.write_text('alpha = 0.6\nalpha0 = 0.3\ndarcy = 1e-3\noutputs = ["V"]\n')
    out = tmp_path / "r.csv"
    rc, stdout, err = cli(capsys, "sweep", str(scene), "--grid", "alpha=list:0.2,0.5,0.8", "-o", str(out),
                          "--workers", "1", "--no-progress")
    assert rc == 1 and stdout.strip() == str(out)
    assert "3 points, 3 computed, 0 already done, 1 failed" in err
    rows = read_rows(out)
    assert rows[0]["error"].startswith("ParameterError: alpha0") and rows[0]["V"] is None
    for r in rows[1:]:
        assert not r["error"]
        assert r["V"] == pytest.approx(mor.solve(r["alpha"], alpha0=0.3, darcy=1e-3).V, rel=REL)


def test_velocity_only_sweep_computes_no_solid_or_field(tmp_path, monkeypatch):
    import harmonic.elastic
    import harmonic.poroelastic
    import mor.fields
    import mor.fourier
    import mor.result

    calls = []

    def trap(name, real):
        def f(*args, **kwargs):
            calls.append(name)
            return real(*args, **kwargs)
        return f

    for mod, name in ((harmonic.elastic, "solve_elastic"), (mor.result, "solve_elastic"),
                      (harmonic.poroelastic, "solve_coating"), (mor.result, "solve_coating")):
        monkeypatch.setattr(mod, name, trap(name, getattr(mod, name)))
    for mod in (mor.fields, mor.fourier):
        for name, obj in list(vars(mod).items()):
            if callable(obj) and getattr(obj, "__module__", None) == mod.__name__:
                monkeypatch.setattr(mod, name, trap(name, obj))
    control = sweep({**COATED, "outputs": ("V",), "samples": ((0.0, 0.0),)}, [parse_grid("darcy=1e-3")],
                    tmp_path / "c.csv", workers=1, progress=False)
    assert control.failed == 0 and "solve_coating" in calls        # the traps do see solid work
    calls.clear()
    res = sweep({**COATED, "outputs": ("V",)}, [parse_grid("darcy=list:1e-3,1e-2")], tmp_path / "r.csv",
                workers=1, progress=False)
    assert res.failed == 0 and calls == []


# =========================================================================== resume
def test_rerun_skips_finished_points(tmp_path, monkeypatch):
    out = tmp_path / "r.csv"
    grids = [parse_grid("darcy=list:1e-3,1e-2"), parse_grid("slip=list:1,10")]
    sweep(COATED, grids, out, workers=1, progress=False)
    first = read_rows(out)

    def boom(scene):
        raise AssertionError("a finished point was recomputed")

    monkeypatch.setattr(sw, "run_point", boom)
    res = sweep(COATED, grids, out, workers=1, progress=False)
    assert (res.computed, res.skipped) == (0, 4)
    assert read_rows(out) == first
    monkeypatch.undo()
    # extending a grid computes only the new points, in grid order
    grids2 = [parse_grid("darcy=list:1e-4,1e-3,1e-2"), parse_grid("slip=list:1,10")]
    res = sweep(COATED, grids2, out, workers=1, progress=False)
    assert (res.computed, res.skipped) == (2, 4)
    rows = read_rows(out)
    assert [r["index"] for r in rows] == list(range(6))
    check_against_api(rows)


def test_other_sweeps_rows_are_refused_unless_overwrite(tmp_path):
    out = tmp_path / "r.json"
    grids = [parse_grid("darcy=list:1e-3,1e-2")]
    sweep(COATED, grids, out, workers=1, progress=False)
    with pytest.raises(SweepError, match="another sweep"):
        sweep({**COATED, "tol": 1e-8}, grids, out, workers=1, progress=False)
    res = sweep({**COATED, "tol": 1e-8}, grids, out, workers=1, progress=False, overwrite=True)
    assert res.computed == 2 and all(r["tol"] == 1e-8 for r in read_rows(out))


@pytest.mark.parametrize("text", ["a,b\n1,2\n", "{not json", '{"rows": [{"x": 1}]}'])
def test_foreign_output_file_is_not_overwritten(tmp_path, text):
    out = tmp_path / ("r.json" if text.startswith("{") else "r.csv")
    out.write_text(text)
    with pytest.raises(SweepError, match="use another output or --overwrite"):
        sweep(COATED, [parse_grid("darcy=1e-3")], out, workers=1, progress=False)
    assert out.read_text() == text


def test_warnings_are_kept_with_their_point(tmp_path, monkeypatch):
    import warnings

    real = sw_worker.run_point

    def noisy(scene):
        if scene["darcy"] > 5e-3:
            warnings.warn("beyond the singular surface", RuntimeWarning, stacklevel=1)
        return real(scene)

    monkeypatch.setattr(sw_worker, "run_point", noisy)
    sweep(COATED, [parse_grid("darcy=list:1e-3,1e-2")], tmp_path / "r.csv", workers=1, progress=False)
    rows = read_rows(tmp_path / "r.csv")
    assert rows[0]["warning"] is None and rows[0]["error"] is None
    assert rows[1]["warning"] == "RuntimeWarning: beyond the singular surface" and rows[1]["error"] is None
    check_against_api(rows)


def test_retry_failed(tmp_path, monkeypatch):
    out = tmp_path / "r.csv"
    grids = [parse_grid("darcy=list:1e-3,1e-2")]
    real = sw_worker.run_point
    monkeypatch.setattr(sw_worker, "run_point", lambda s: (_ for _ in ()).throw(RuntimeError("flaky")))
    assert sweep(COATED, grids, out, workers=1, progress=False).failed == 2
    monkeypatch.setattr(sw_worker, "run_point", real)
    assert sweep(COATED, grids, out, workers=1, progress=False).computed == 0      # failures are finished
    res = sweep(COATED, grids, out, workers=1, progress=False, retry_failed=True)
    assert (res.computed, res.failed) == (2, 0)
    check_against_api(read_rows(out))


def test_journal_with_a_cut_last_line(tmp_path):
    """A kill during a write leaves a partial line: it is ignored and the point recomputed."""
    out = tmp_path / "r.csv"
    grids = [parse_grid("darcy=list:1e-4,1e-3,1e-2")]
    rows = sweep(COATED, grids, out, workers=1, progress=False).rows
    out.unlink()
    jp = sw.journal_path(out)
    text = json.dumps(rows[0]) + "\n" + json.dumps(rows[1])[:37]
    jp.write_text(text)
    assert len(read_journal(jp)) == 1
    res = sweep(COATED, grids, out, workers=1, progress=False)
    assert (res.computed, res.skipped) == (2, 1)
    again = read_rows(out)
    assert [r["scene"] for r in again] == [r["scene"] for r in rows]
    check_against_api(again)


def test_a_second_sweep_on_the_same_output_is_refused(tmp_path):
    out = tmp_path / "r.csv"
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sys, time, pathlib; import compare.sweep as sw; "
        f"j = sw.Journal(sw.journal_path(pathlib.Path({str(out)!r}))); print('locked', flush=True); "
        "sys.stdin.read()")], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(SweepError, match="another sweep"):
            sweep(COATED, [parse_grid("darcy=1e-3")], out, workers=1, progress=False)
    finally:
        holder.communicate("", timeout=30)
    assert sweep(COATED, [parse_grid("darcy=1e-3")], out, workers=1, progress=False).computed == 1


def _processes_with(marker: str) -> list[int]:
    """PIDs whose command line contains ``marker`` (Linux /proc)."""
    pids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if marker in (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace"):
                    pids.append(int(d.name))
            except OSError:
                continue
    return pids


# points with force > -80 (grid index >= 12) wait in the workers until the sweep is stopped, so
# the sweep cannot finish before the signal however loaded the machine is: exactly the first 12
# points are in the journal when it arrives, and it is sent only once every worker sleeps inside
# its hold (a file per worker in HOLD_DIR): after a Ctrl-C a worker holds nothing more, its queued
# points then run as usual and the pool can shut down (a signal caught between two points would
# leave that worker holding its next one: the test's artefact, which made it time out under load)
_HOLD = ("import os, sys, time; import compare.sweep.worker as w; real = w.run_point; released = []\n"
         "def held(scene):\n"
         "    try:\n"
         "        while scene['force'] > -80.0 and not released:\n"
         "            open(os.path.join(os.environ['HOLD_DIR'], str(os.getpid())), 'w').close()\n"
         "            time.sleep(3600)\n"
         "    except KeyboardInterrupt:\n"
         "        released.append(1)\n"
         "        raise\n"
         "    return real(scene)\n"
         "w.run_point = held\n"
         "from compare.cli import main; sys.exit(main(sys.argv[1:]))")


@pytest.mark.parametrize("how", ["kill-all", "kill-parent", "ctrl-c"])
def test_interrupted_sweep_resumes_without_loss_or_duplicates(tmp_path, how):
    """Kill the sweep mid-way -- SIGKILL to it and its workers, SIGKILL to the sweep process
    only (its pool workers must not outlive it), or Ctrl-C (SIGINT to the group) -- and re-run
    it: every point exactly once, the finished ones not recomputed.  The interrupted run holds
    its points from index 12 on (``_HOLD``), so the signal always arrives mid-sweep."""
    scene = tmp_path / "s.toml"
    scene.write_text('alpha = 0.6\noutputs = ["first_order"]\ntol = 1e-10\n')   # ~20 ms a point
    out = tmp_path / f"r-{how}.csv"
    args = ["sweep", str(scene), "--grid", "force=lin:-100:100:40", "--grid", "alpha=list:0.5,0.6,0.7",
            "-o", str(out), "--workers", "2", "--batch", "1", "--no-progress"]
    cmd = [tubeflow(), *args]
    jp = sw.journal_path(out)
    holding = tmp_path / "holding"      # one file per worker that sleeps inside its held point
    holding.mkdir()
    proc = subprocess.Popen([sys.executable, "-c", _HOLD, *args], start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env={**os.environ, "HOLD_DIR": str(holding)})
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:   # both workers held: a signal
            # between two points (outside the hold) would leave a worker holding its next point
            if jp.exists() and jp.read_bytes().count(b"\n") >= 12 and len(list(holding.iterdir())) >= 2:
                break
            time.sleep(0.02)
        time.sleep(0.1)                  # the worker that wrote its file is now in time.sleep
        assert proc.poll() is None, "the held sweep stopped by itself"
        if how == "kill-all":
            os.killpg(proc.pid, signal.SIGKILL)
        elif how == "kill-parent":
            os.kill(proc.pid, signal.SIGKILL)
        else:
            os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:  # pragma: no cover
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)
    if how == "ctrl-c":
        assert proc.returncode == 130 and b"interrupted" in err, err
    else:
        assert proc.returncode == -signal.SIGKILL
    deadline = time.monotonic() + 10     # no worker outlives the sweep
    while _processes_with(str(out)) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert _processes_with(str(out)) == []
    assert not out.exists()
    before = {r["scene"] for r in read_journal(jp)}
    assert len(before) == 12
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"120 points, {120 - len(before)} computed, {len(before)} already done, 0 failed" in done.stderr
    rows = read_rows(out)
    scenes = [r["scene"] for r in rows]
    assert len(scenes) == 120 and len(set(scenes)) == 120
    assert [r["index"] for r in rows] == list(range(120))
    assert before <= set(scenes)
    assert not jp.exists()
    for r in rows[::17]:
        s = mor.solve(r["alpha"], r["force"], tol=1e-10)
        assert r["V1"] == pytest.approx(s.V1, abs=1e-12) and r["V"] == pytest.approx(s.V, rel=REL)


# =========================================================================== back-ends
GRID2 = ["darcy=log:1e-4:1e-2:4", "slip=log:0.1:10:5"]


@pytest.fixture(scope="module")
def serial_rows(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial") / "r.csv"
    return sweep(COATED, [parse_grid(g) for g in GRID2], out, workers=1, progress=False).rows


def _same(rows, ref):
    assert [r["scene"] for r in rows] == [r["scene"] for r in ref]
    for r, q in zip(rows, ref):
        for k in ("K", "D", "V", "dP_extra"):
            assert r[k] == pytest.approx(q[k], rel=1e-13)


def test_process_pool_equals_serial(tmp_path, serial_rows):
    res = sweep(COATED, [parse_grid(g) for g in GRID2], tmp_path / "r.csv", workers=2, batch=3, progress=False)
    _same(read_rows(tmp_path / "r.csv"), serial_rows)
    assert res.failed == 0


def test_dask_local_cluster_cli(tmp_path, capsys, serial_rows):
    pytest.importorskip("distributed")
    scene = tmp_path / "s.toml"
    scene.write_text('alpha = 0.6\nalpha0 = 0.4\ntol = 1e-10\noutputs = ["K", "D", "V", "dP_extra"]\n')
    rc, out, err = cli(capsys, "sweep", str(scene), *sum((["--grid", g] for g in GRID2), []),
                       "--scheduler", "local", "--workers", "2", "-o", str(tmp_path / "r.csv"), "--no-progress")
    assert rc == 0, err
    _same(read_rows(tmp_path / "r.csv"), serial_rows)


def test_dask_scheduler_address_on_loopback(tmp_path, serial_rows):
    distributed = pytest.importorskip("distributed")
    import logging

    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, silence_logs=logging.ERROR) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://127.0.0.1:")
        sweep(COATED, [parse_grid(g) for g in GRID2], tmp_path / "r.csv", scheduler=address, progress=False)
    _same(read_rows(tmp_path / "r.csv"), serial_rows)


def test_unreachable_scheduler_is_one_error(tmp_path, capsys, monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.setattr(sw.executors, "CONNECT_TIMEOUT", "1s")
    rc, out, err = cli(capsys, "sweep", "--grid", "alpha=0.5", "--scheduler", "tcp://127.0.0.1:9",
                       "-o", str(tmp_path / "r.csv"), "--no-progress")
    assert (rc, out) == (2, "") and "cannot connect" in err and err.count("\n") == 1


# =========================================================================== formats
def _strict(text):
    def no(name):
        raise ValueError(name)
    return json.loads(text, parse_constant=no)


def test_csv_json_netcdf_hold_the_same_rows(tmp_path, serial_rows):
    grids = [parse_grid(g) for g in GRID2] + [parse_grid("alpha0=list:0.2,0.4")]
    sweep(COATED, grids, tmp_path / "r.csv", workers=1, progress=False)
    sweep(COATED, grids, tmp_path / "r.json", workers=1, progress=False)
    a, b = read_rows(tmp_path / "r.csv"), read_rows(tmp_path / "r.json")
    assert [{k: v for k, v in r.items() if k != "elapsed_s"} for r in a] == \
        [{k: v for k, v in r.items() if k != "elapsed_s"} for r in b]
    doc = _strict((tmp_path / "r.json").read_text())
    assert doc["grid"]["darcy"] == list(grids[0].values) and doc["scene"]["alpha"] == 0.6
    with (tmp_path / "r.csv").open() as f:
        header = next(csv.reader(f))
    assert header[:4] == ["index", "darcy", "slip", "alpha0"]
    assert header[-3:] == ["error", "warning", "scene"]   # warning: always a column
    xr = pytest.importorskip("xarray")
    sweep(COATED, grids, tmp_path / "r.nc", workers=1, progress=False)
    with xr.open_dataset(tmp_path / "r.nc") as ds:
        assert list(ds["V"].dims) == ["darcy", "slip", "alpha0"]
        np.testing.assert_array_equal(ds["darcy"].values, grids[0].values)
        np.testing.assert_array_equal(ds["alpha0"].values, grids[2].values)
        V = ds["V"].values
        for r in a:
            i, j, k = (grids[0].values.index(r["darcy"]), grids[1].values.index(r["slip"]),
                       grids[2].values.index(r["alpha0"]))
            assert V[i, j, k] == r["V"]
    c = read_rows(tmp_path / "r.nc")
    assert [r["scene"] for r in c] == [r["scene"] for r in a]
    assert all(r["V"] == q["V"] and r["converged"] is True for r, q in zip(c, a))


def test_inf_in_a_grid_survives_every_format(tmp_path):
    grids = [parse_grid("slip=list:1,inf")]
    for ext in ("csv", "json"):
        sweep(COATED | {"darcy": 1e-3}, grids, tmp_path / f"r.{ext}", workers=1, progress=False)
        rows = read_rows(tmp_path / f"r.{ext}")
        assert [r["slip"] for r in rows] == [1.0, math.inf]
        check_against_api(rows, COATED | {"darcy": 1e-3})
    _strict((tmp_path / "r.json").read_text())


# =========================================================================== plots
@pytest.fixture(scope="module")
def coated_map(tmp_path_factory):
    out = tmp_path_factory.mktemp("map") / "r.csv"
    sweep(COATED, [parse_grid("darcy=log:1e-5:1e-1:6"), parse_grid("slip=log:1e-2:1e2:7")], out, workers=1,
          progress=False)
    return out


def test_contour_with_gamma_tilde_lines(tmp_path, coated_map):
    from compare import plots_sweep as ps

    rows = ps.select(read_rows(coated_map))
    drawn = ps.contour(tmp_path / "c.png", rows, "darcy", "slip", "V")
    assert (tmp_path / "c.png").read_bytes().startswith(PNG)
    assert drawn["log"] == (True, True)
    X, Y, Z = drawn["grid"]
    for r in rows:
        assert Z[list(Y).index(r["slip"]), list(X).index(r["darcy"])] == r["V"]
    # the dashed lines are the curves slip / sqrt(darcy) = 10^k (drawn from the results' gamma_tilde)
    assert set(drawn["gamma_tilde"]) == {-1, 0, 1, 2, 3}
    for k, xy in drawn["gamma_tilde"].items():
        assert len(xy) > 1
        np.testing.assert_allclose(np.log10(xy[:, 1] / np.sqrt(xy[:, 0])), k, atol=1e-9)


def test_plot_sweep_cli_kinds(tmp_path, capsys, coated_map):
    for kind in ("contour", "lines", "phase"):
        rc, out, err = cli(capsys, "plot", "sweep", str(coated_map), "--x", "slip", "--y", "darcy", "--z", "dP_extra",
                           "--kind", kind)
        assert rc == 0, err
        png = Path(out.strip())
        assert png == coated_map.with_name(f"r_dP_extra_{kind}.png") and png.read_bytes().startswith(PNG)
    rc, out, err = cli(capsys, "plot", "sweep", str(coated_map), "--x", "slip", "--z", "V", "--kind", "lines",
                       "--where", "darcy=1e-3", "-o", str(tmp_path / "l.png"))
    assert rc == 0 and (tmp_path / "l.png").read_bytes().startswith(PNG)


def test_lines_are_the_data(tmp_path, coated_map):
    from compare import plots_sweep as ps

    rows = ps.select(read_rows(coated_map))
    drawn = ps.lines(tmp_path / "l.png", rows, "slip", "K", "darcy")["lines"]
    assert len(drawn) == 6
    for d, (xs, zs) in drawn.items():
        assert list(xs) == sorted(r["slip"] for r in rows if r["darcy"] == d)
        np.testing.assert_array_equal(zs, [r["K"] for r in sorted(rows, key=lambda r: r["slip"]) if r["darcy"] == d])


@pytest.mark.parametrize(("args", "needle"), [
    (["--x", "darcy", "--y", "slip", "--z", "Vx"], "did you mean 'V'?"),
    (["--x", "darcy", "--z", "V"], "needs --y"),
    (["--x", "darcy", "--y", "alpha", "--z", "V"], "at least two values"),
    (["--x", "darcy", "--z", "V", "--kind", "lines"], "several rows"),
    (["--x", "darcy", "--y", "slip", "--z", "V", "--where", "darcy"], "KEY=VALUE"),
    (["--x", "darcy", "--y", "slip", "--z", "V", "-o", "x.pdf"], ".png"),
])
def test_plot_sweep_bad_input(tmp_path, capsys, coated_map, args, needle):
    rc, out, err = cli(capsys, "plot", "sweep", str(coated_map), *args)
    assert (rc, out) == (2, "") and needle in err and err.count("\n") == 1, err


def test_plot_sweep_missing_file(tmp_path, capsys):
    rc, out, err = cli(capsys, "plot", "sweep", str(tmp_path / "none.csv"), "--x", "a", "--y", "b", "--z", "c")
    assert rc == 2 and "no such results file" in err


def test_phase_zero_line_is_the_critical_force(tmp_path):
    """Fig 2.9 from a sweep: u_r(alpha, 0) is linear in f at fixed alpha, so the zero contour
    at the grid's alphas is exactly the critical force of the API."""
    from compare import plots_sweep as ps

    alphas = (0.4, 0.6, 0.8)
    fstar = {a: mor.solve(a, tol=1e-10).critical_force() for a in alphas}
    out = tmp_path / "p.csv"
    sweep({"samples": ((0.0, 0.0),), "outputs": ("K",), "tol": 1e-10},
          [parse_grid("alpha=list:" + ",".join(map(str, alphas))), parse_grid("force=lin:-200:200:9")], out,
          workers=1, progress=False)
    rows = ps.select(read_rows(out))
    zero = ps.phase(tmp_path / "p.png", rows, "alpha", "u_r[0]", "force")["zero"]
    assert (tmp_path / "p.png").read_bytes().startswith(PNG)
    for a in alphas:
        at = zero[np.isclose(zero[:, 0], a)]
        assert at.size, a
        assert at[0, 1] == pytest.approx(fstar[a], rel=1e-7, abs=1e-7)
    # the 1-D form: the boundary line itself
    out2 = tmp_path / "c.csv"
    sweep({"outputs": ("critical_force",), "tol": 1e-10}, [parse_grid("alpha=list:0.4,0.6,0.8")], out2,
          workers=1, progress=False)
    line = ps.phase(tmp_path / "c.png", read_rows(out2), "alpha", "critical_force")["zero"]
    np.testing.assert_allclose(line[:, 1], [fstar[a] for a in alphas], rtol=1e-10)


# =========================================================================== examples
EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("fig_*.py"))


@pytest.mark.slow
@pytest.mark.parametrize("script", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_examples_run_quick(tmp_path, script):
    """Every example regenerates its figure (coarse grids with --quick)."""
    p = subprocess.run([sys.executable, str(script), "--out", str(tmp_path), "--quick"], capture_output=True,
                       text=True, timeout=300, env={**os.environ, "MPLBACKEND": "Agg"})
    assert p.returncode == 0, p.stderr
    pngs = list(tmp_path.glob("*.png"))
    assert len(pngs) == 1 and pngs[0].read_bytes().startswith(PNG)


# =========================================================================== issue 10, item 5
def _fake_batches(monkeypatch, stop_after):
    """run_batch without solving, interrupted (Ctrl-C) after ``stop_after`` batches."""
    calls = []

    def fake(base_json, batch):
        calls.append(len(batch))
        if len(calls) > stop_after:
            raise KeyboardInterrupt
        return [{"index": i, **ov, "K": 1.0, "error": None, "scene": cmd} for i, ov, cmd in batch]

    monkeypatch.setattr(sw_worker, "run_batch", fake)
    return calls


def test_a_huge_grid_streams_in_bounded_memory(tmp_path, monkeypatch, capsys):
    """2e6 points: the sweep starts at once, says its size, and its memory does not grow with the
    grid (the grid was materialised before: ~4.8 GB at 1e8 points)."""
    import tracemalloc

    sw.prepare_worker()
    calls = _fake_batches(monkeypatch, 3)
    grids = [parse_grid("alpha=lin:0.1:0.5:2000000")]
    tracemalloc.start()
    try:
        res = sweep({"outputs": ("K",)}, grids, tmp_path / "r.csv", workers=1, progress=True)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert calls[:3] == [1, 64, 64]      # the worker's warm-up point, then two batches
    assert res.interrupted and res.total == 2_000_000 and res.computed == 2 * 64
    assert peak < 20e6, peak
    assert "sweep: 2000000 points (2000000 alpha)" in capsys.readouterr().err
    assert len(read_journal(sw.journal_path(tmp_path / "r.csv"))) == 2 * 64


def test_grid_values_are_computed_on_demand():
    import time

    t0 = time.perf_counter()
    g = parse_grid("alpha=lin:0.1:0.5:100000000")
    pts = grid_points([g, parse_grid("slip=list:1,inf")])
    assert time.perf_counter() - t0 < 0.5
    assert len(pts) == 2 * 10**8 and pts[-1] == {"alpha": 0.5, "slip": math.inf}
    assert pts[3] == {"alpha": g.values[1], "slip": math.inf}


def test_rigid_mor_batches_go_through_solve_many(tmp_path, monkeypatch):
    """A rigid sweep asking for K, D, V, dP_extra is solved by mor.solve_many per batch: the same
    columns and, to rounding, the same numbers as the point-by-point run of every point."""
    import mor.many

    calls = []
    real = mor.many.solve_many

    def spy(*a, **k):
        calls.append(np.size(a[0]))
        return real(*a, **k)

    monkeypatch.setattr(mor, "solve_many", spy)
    base = {"tol": 1e-10, "outputs": ("K", "D", "V", "dP_extra")}
    rows = []
    for i, drive in enumerate(("velocity=list:0.2,0.5", "force=list:0,10")):
        grids = [parse_grid("alpha=lin:0.1:0.95:9"), parse_grid(drive)]
        rows += sweep(base, grids, tmp_path / f"r{i}.csv", workers=1, batch=9, progress=False).rows
    assert sum(calls) >= 30 and len(rows) == 36
    for r in rows:
        point = {k: r[k] for k in ("alpha", "velocity", "force") if f"--{k} " in r["scene"]}
        one = sw_worker.run_point(options.merge(base, point))
        swept = set(point) - set(one)          # a swept input that is not a result column (velocity)
        assert set(one) == set(r) - {"index", "error", "warning", "scene"} - swept, r["scene"]
        for k in ("K", "D", "V", "V_hat", "V_tilde", "dP_extra", "force"):
            assert r[k] == pytest.approx(one[k], rel=1e-12, abs=1e-14), (k, r["scene"])
        assert r["converged"] and r["error_estimate"] <= 1e-10
