"""Parameter sweeps: a scene over a Cartesian grid of any of its parameters, in parallel.

``tubeflow sweep SCENE.toml --grid darcy=log:1e-5:1e-1:41 --grid slip=log:1e-2:1e2:41 -o r.csv``

* Grids (:func:`parse_grid`): ``lin:START:STOP:NUM``, ``log:START:STOP:NUM`` (geometric, the
  end points themselves, both > 0), ``list:A,B,...`` (or just ``A,B,...``) and a single value
  (an override).  Any numeric or choice key of the scene (= any ``tubeflow solve`` flag with a
  value) can be swept; the last grid varies fastest.
* Execution: points are batched (several per task, for speed) and run in a local process pool
  (:mod:`concurrent.futures`, one initializer per worker loads the moment table and the
  compiled kernels once), or on a dask.distributed cluster (``--scheduler tcp://HOST:PORT``;
  ``--scheduler local`` starts a :class:`distributed.LocalCluster`; a worker plugin does the
  same preparation).  ``--workers 1`` runs in this process.
* Resumable: every finished point is appended (one line, flushed) to a journal
  ``OUTPUT.partial.jsonl`` beside the output.  A re-run of the same command skips the points
  already in the journal or in an existing output, so a sweep that is killed and restarted
  loses and duplicates no point.  The final output is written atomically and the journal
  removed.  Points are identified by their full ``tubeflow solve`` command line (the ``scene``
  column), so a changed scene never reuses old rows; an output holding rows of another sweep
  is refused (``--overwrite`` starts afresh).
* A point that fails records its error in the ``error`` column and the sweep goes on; the
  summary counts the failures (exit status 1 when any point failed, 2 for bad input).
* Outputs by extension: ``.csv``, ``.json`` and ``.nc`` (netCDF through xarray, the optional
  extra ``netcdf``; the swept parameters are the coordinates).

Row columns: ``index`` (position in the grid), the swept parameters, the results of
:func:`compare.run.run` flattened (``murata_K``, ``validity_eps_alpha``, ``u_r[0]`` for the
first sample angle, ...), ``error`` (empty when the point succeeded), ``warning`` (the
warnings a point raised, e.g. a model breakdown; empty when none) and ``scene``.

Modules: :mod:`~compare.sweep.grid` (grids and their product), :mod:`~compare.sweep.worker`
(one batch of points, worker start-up), :mod:`~compare.sweep.executors` (serial, process
pool, dask), :mod:`~compare.sweep.journal` (the resumable record), :mod:`~compare.sweep.formats`
(CSV, JSON, netCDF) and :mod:`~compare.sweep.driver` (:func:`sweep`).  The command line
(``tubeflow sweep``) is :mod:`compare.cli`'s.
"""

from __future__ import annotations

from .driver import MAX_BATCH, SweepResult, default_batch, sweep
from .formats import FORMATS, output_format, read_rows, write_rows
from .grid import GRID_FORMS, Grid, GridPoints, GridValues, SweepError, grid_points, parse_grid
from .journal import Journal, journal_path, read_journal
from .worker import prepare_worker, run_batch, run_point

__all__ = ["FORMATS", "GRID_FORMS", "MAX_BATCH", "Grid", "GridPoints", "GridValues", "Journal", "SweepError",
           "SweepResult", "default_batch", "grid_points", "journal_path", "output_format", "parse_grid",
           "prepare_worker", "read_journal", "read_rows", "run_batch", "run_point", "sweep", "write_rows"]
