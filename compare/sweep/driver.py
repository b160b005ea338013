"""The sweep: a scene over the Cartesian product of grids, batched, streamed, resumable.

:func:`sweep` checks the output, reads what earlier runs finished (the output and the
journal, :func:`done_rows`), runs the remaining points in batches on an executor
(:mod:`compare.sweep.executors`) with the journal as the record, and assembles the output
from the journal at the end.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..argv import point_command
from ..options import merge, normalize_scene
from . import executors, worker
from .formats import output_format, read_rows, require_xarray, write_rows
from .grid import Grid, GridPoints, SweepError, grid_points
from .journal import Journal, journal_path, read_journal

MAX_BATCH = 64
IN_FLIGHT = 4      # batches submitted per worker ahead of the results (memory stays bounded)


@dataclass
class SweepResult:
    """What a sweep did: point counts and the output written."""

    output: Path
    total: int
    computed: int
    skipped: int
    failed: int
    elapsed_s: float
    rows: list[dict[str, Any]] = field(repr=False, default_factory=list)
    interrupted: bool = False

    def summary(self) -> str:
        text = (f"sweep: {self.total} points, {self.computed} computed, {self.skipped} already done, "
                f"{self.failed} failed ({self.elapsed_s:.2f} s)")
        return text + (" -- interrupted; re-run the same command to resume" if self.interrupted
                       else f"; wrote {self.output}")


def default_batch(n: int, workers: int) -> int:
    """About ``n / (8 workers)`` points per batch, at most :data:`MAX_BATCH`."""
    return max(1, min(MAX_BATCH, math.ceil(n / (8 * max(1, workers)))))


def done_rows(out: Path, journal: Path, base, overrides: GridPoints) -> dict[int, dict[str, Any]]:
    """The rows already computed (previous output, then journal), by grid index; a row whose
    scene is not the point at its index belongs to another sweep (SweepError)."""
    try:
        previous = read_rows(out) if out.exists() else []
    except (ValueError, KeyError, TypeError, OSError) as e:
        raise SweepError(f"{out}: exists but cannot be read as sweep results ({worker.error_text(e)}); "
                         f"use another output or --overwrite") from None
    done: dict[int, dict[str, Any]] = {}
    moved: dict[str, dict[str, Any]] = {}     # rows whose grid index changed (an extended grid)
    for rows in (previous, read_journal(journal)):
        for r in rows:
            if not isinstance(r, dict) or not isinstance(r.get("scene"), str):
                raise SweepError(f"{out}: exists but is not a tubeflow sweep output (no 'scene' column); "
                                 f"use another output or --overwrite")
            i = r.get("index")
            if isinstance(i, int) and 0 <= i < len(overrides) and (
                    i in done or point_command(merge(base, overrides[i])) == r["scene"]):
                done.setdefault(i, r)
            else:
                moved.setdefault(r["scene"], r)
    if moved:   # one streamed pass over the grid finds their new places
        for i, ov in enumerate(overrides):
            r = moved.pop(point_command(merge(base, ov)), None)
            if r is not None:
                done.setdefault(i, {**r, "index": i})
            if not moved:
                break
    if moved:
        raise SweepError(f"{out}: holds {len(moved)} row(s) of another sweep (e.g. {next(iter(moved))!r}); "
                         f"use another output or --overwrite")
    return done


def _check_output(output: str | Path) -> Path:
    out = Path(output)
    if output_format(out) == "netcdf":
        require_xarray()       # a missing dependency is an error before any point is computed
    if out.is_dir():
        raise SweepError(f"output {str(out)!r} is a directory")
    if not out.parent.exists():
        raise SweepError(f"output {str(out)!r}: folder {str(out.parent)!r} does not exist")
    return out


@dataclass
class _Plan:
    """The points still to compute, streamed in batches (never the whole grid in memory)."""

    base: dict[str, Any]
    overrides: GridPoints
    done: dict[int, dict[str, Any]]
    size: int

    def todo(self) -> Iterator[tuple[int, dict[str, Any], str]]:
        for i in range(len(self.overrides)):
            if i not in self.done:
                ov = self.overrides[i]
                yield (i, ov, point_command(merge(self.base, ov)))

    def batches(self) -> Iterator[list]:
        b = []
        for item in self.todo():
            b.append(item)
            if len(b) == self.size:
                yield b
                b = []
        if b:
            yield b


class _Progress:
    """The journal and the progress bar: every finished batch is recorded once, here."""

    def __init__(self, journal: Journal, total: int, initial: int, show: bool):
        self.journal, self.total, self.initial, self.show = journal, total, initial, show
        self.computed = self.failed = 0
        self.bar = None

    def start(self) -> None:
        # after the workers are forked (a bar may start a monitor thread); ETA over the points to do
        from tqdm import tqdm

        self.bar = tqdm(total=self.total, initial=self.initial, unit="pt", desc="sweep", disable=not self.show,
                        file=sys.stderr, dynamic_ncols=True, smoothing=0.1)

    def take(self, rows: Sequence[Mapping[str, Any]]) -> None:
        self.journal.append(rows)
        self.computed += len(rows)
        self.failed += sum(1 for r in rows if r.get("error"))
        self.bar.update(len(rows))
        if self.failed:
            self.bar.set_postfix(failed=self.failed, refresh=False)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        self.journal.close()


def _executor(plan: _Plan, n_todo: int, nworkers: int, scheduler: str | None, base_json: str, first):
    if scheduler is None and (nworkers == 1 or n_todo <= plan.size):
        return executors.serial(base_json)
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):   # workers forked now inherit one BLAS thread each
        if scheduler is None:
            return executors.pool(nworkers, base_json, first)
        return executors.dask(nworkers, base_json, first, scheduler)


def _rows_of(fut, batch, journal: Path) -> list[dict[str, Any]]:
    """A finished batch's rows; a batch whose worker failed gets the error in every row (a dead
    pool process stops the sweep: the journal keeps what finished)."""
    try:
        return fut.result()
    except Exception as e:
        from concurrent.futures.process import BrokenProcessPool

        if isinstance(e, BrokenProcessPool):
            raise SweepError(f"a worker process died ({worker.error_text(e)}); finished points "
                             f"are kept in {journal}: re-run to resume") from None
        return [{"index": i, **ov, "error": f"worker: {worker.error_text(e)}", "warning": None, "scene": cmd}
                for i, ov, cmd in batch]


def _run(plan: _Plan, ex: executors.Executor, progress: _Progress, journal: Path) -> None:
    """Submit batches (at most ``IN_FLIGHT`` per worker ahead) and record each as it finishes."""
    progress.start()
    pending: dict = {}
    feed = plan.batches()
    ahead = IN_FLIGHT * ex.workers if ex.workers > 1 else 1
    while True:
        while len(pending) < ahead:
            b = next(feed, None)
            if b is None:
                break
            pending[ex.submit(b)] = b
        if not pending:
            return
        for fut in ex.wait(pending):
            progress.take(_rows_of(fut, pending.pop(fut), journal))


def sweep(base: Mapping[str, Any], grids: Sequence[Grid], output: str | Path, *,
          workers: int | None = None, scheduler: str | None = None, batch: int | None = None,
          progress: bool = True, overwrite: bool = False, retry_failed: bool = False) -> SweepResult:
    """Run ``base`` (a scene mapping, see :mod:`compare.scenefile`) over the Cartesian
    product of ``grids`` and write ``output``; resumable (see :mod:`compare.sweep`).

    The grid is streamed: its points are generated as batches are submitted, finished rows go
    to the journal, and the output is assembled from it at the end, so memory does not grow
    with the grid while it runs."""
    t0 = time.perf_counter()
    out = _check_output(output)
    base = normalize_scene(base, "scene")
    overrides = grid_points(grids)
    total = len(overrides)
    if not total:
        raise SweepError("empty sweep: no grid points")
    journal = journal_path(out)
    if overwrite:
        for p in (out, journal):
            if p.exists():
                p.unlink()
    done = done_rows(out, journal, base, overrides)
    if retry_failed:
        done = {i: r for i, r in done.items() if not r.get("error")}
    n_todo = total - len(done)
    nworkers = max(1, int(workers if workers is not None else (os.cpu_count() or 1)))
    if batch is None:     # an fsi sweep over eps (the last grid): one eps chain per batch, warm-started
        from ..run_fsi import chain_batch

        batch = chain_batch(base, grids)
    plan = _Plan(base, overrides, done, batch if batch is not None else default_batch(n_todo, nworkers))
    if plan.size < 1:
        raise SweepError(f"--batch must be >= 1, got {plan.size}")
    if progress:   # the size before anything starts
        shape = " x ".join(f"{len(g.values)} {g.key}" for g in grids)
        print(f"sweep: {total} points ({shape}), {n_todo} to compute, into {out}", file=sys.stderr)
    base_json = json.dumps(base)
    old_lines = len(read_journal(journal))
    prog = _Progress(Journal(journal), total, total - n_todo, progress)
    ex = None
    try:
        if n_todo:
            first = next(plan.todo())
            worker.prepare_worker(base_json, first)   # here too: forked pool workers inherit it
            ex = _executor(plan, n_todo, nworkers, scheduler, base_json, first)
            _run(plan, ex, prog, journal)
            ex.close()
            ex = None
    except KeyboardInterrupt:
        failed = sum(1 for r in done.values() if r.get("error")) + prog.failed
        return SweepResult(out, total, prog.computed, total - n_todo, failed, time.perf_counter() - t0,
                           interrupted=True)
    finally:
        if ex is not None:
            ex.close(cancel=True)
        prog.close()
    for r in read_journal(journal)[old_lines:]:     # this run's rows (retried points replace failed ones)
        done[r["index"]] = r
    rows = [done[i] for i in sorted(done)]
    write_rows(out, rows, grids, base)
    if journal.exists():
        journal.unlink()
    failed = sum(1 for r in rows if r.get("error"))
    return SweepResult(out, total, prog.computed, total - n_todo, failed, time.perf_counter() - t0, rows=rows)
