"""The main job: every method side by side, the reference limits, the speed-accuracy trade,
and stability at the extremes.

``python -m compare`` (= ``tubeflow compare``) solves a built-in set of scenes -- the rigid
sphere for alpha from 0.01 to 0.99 with and without body force, coated cells over the seed's
Fig 4.2 grid, a poroelastic particle, unbounded shear and Poiseuille flows -- with the method
of reflections (mor), the boundary integrals (bie), the unbounded framework and the
lubrication limit; checks each against the others (within their own error estimates) and
against the references of :mod:`compare.references`; measures the speed-accuracy trade
(:mod:`compare.tradeoff`) and the parameter extremes (:mod:`compare.stability`); and writes::

    report.md      tables per method with pairwise differences, the cross-checks, the fronts,
                   the stability verdicts
    results.json   every number of the tables (strict JSON)
    *.png          K, D vs alpha (Fig 2.2), V vs alpha (Fig 2.3a), coated D, K, V vs gamma
                   (Fig 4.2), dP+ (Fig 4.5a), deformed shapes (Figs 2.5, 4.7), reflection
                   convergence (Figs A.1, A.3), phase diagram (Fig 2.9), speed-accuracy fronts

Parts: :mod:`compare.report_rows` (the tables), :mod:`compare.report_checks` (the
cross-checks), :mod:`compare.report_figures`, :mod:`compare.report_markdown`,
:mod:`compare.report_cytometry` (the cytometry section).

The exit status is 1 when a cross-check fails (so the job doubles as a validation run),
2 for bad input or an unwritable folder (nothing half-written: the folder is assembled in a
temporary directory and moved into place).
"""

from __future__ import annotations

import json
import math
import os
import platform
import shutil
import sys
import tempfile
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from . import report_cytometry, report_fsi, stability
from .report_checks import Check
from .report_checks import checks as check_all
from .report_figures import figures as draw
from .report_markdown import MARKER, markdown
from .report_rows import FULL_ALPHAS, QUICK_ALPHAS, coated_rows, rigid_rows, unbounded_rows, warm_up

__all__ = ["Check", "MARKER", "main_job"]


def _extras(quick: bool, progress: bool):
    """Everything beyond the rigid-sphere table: coated cells, unbounded flows, the
    speed-accuracy fronts and the stability matrix (records)."""
    from . import tradeoff

    coated = coated_rows(quick, progress)
    unbounded = unbounded_rows()
    if progress:
        print("tubeflow compare: speed-accuracy fronts ...", file=sys.stderr)
    fronts = tradeoff.measure(quick)
    if progress:
        print("tubeflow compare: stability matrix ...", file=sys.stderr)
    return coated, unbounded, fronts, stability.run_matrix(quick)


def _sanitize(x):
    """JSON-safe copy: non-finite floats become null (strict JSON has no NaN/inf)."""
    if isinstance(x, dict):
        return {k: _sanitize(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_sanitize(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    return x


def _is_report(folder: Path) -> bool:
    md = folder / "report.md"
    try:
        return md.is_file() and MARKER in md.read_text()[:200]
    except OSError:
        return False


def main_job(out: str = "tubeflow-report", quick: bool = False, progress: bool = True) -> int:
    """Run the report; 0 if every cross-check passes, 1 otherwise.

    The folder is assembled in a temporary directory beside ``out`` and moved into place; an
    existing ``out`` is replaced only if it is an earlier tubeflow report (otherwise an
    ``OSError`` names it), and it is restored if the swap fails.
    """
    t0 = time.perf_counter()
    target = Path(out).resolve()
    parent = target.parent
    if not parent.is_dir():
        raise OSError(f"--out: parent folder {parent} does not exist")
    if target.exists() and not _is_report(target) and not (target.is_dir() and not any(target.iterdir())):
        raise OSError(f"--out: {target} exists and is not a tubeflow report; choose another folder")
    tmp = Path(tempfile.mkdtemp(prefix=".tubeflow-report-", dir=parent))
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o777 & ~umask)
    old = None
    try:
        warm_s = warm_up()
        rows = rigid_rows(QUICK_ALPHAS if quick else FULL_ALPHAS, progress)
        coated, unbounded, fronts, recs = _extras(quick, progress)
        stab = stability.summary(recs) if recs else None
        checks = check_all(rows, coated, unbounded, fronts, stab)
        figures = draw(tmp, rows, quick, coated=coated, fronts=fronts)
        cyto_checks, cyto_lines = report_cytometry.section(tmp, quick, progress)
        checks += cyto_checks
        fsi_checks, fsi_lines, fsi_figures = report_fsi.section(tmp, quick, progress)   # compare/report_fsi.py
        checks += fsi_checks
        figures += fsi_figures
        elapsed = time.perf_counter() - t0
        payload = {"warm_up_s": warm_s, "rows": rows, "coated": coated, "unbounded": unbounded,
                   "speed_accuracy": fronts,
                   "stability": {"summary": stab, "records": recs},
                   "checks": [asdict(c) for c in checks], "elapsed_s": elapsed,
                   "machine": {"cpu_count": os.cpu_count(), "machine": platform.machine(),
                               "python": platform.python_version()}}
        (tmp / "results.json").write_text(json.dumps(_sanitize(payload), indent=1, allow_nan=False))
        (tmp / "report.md").write_text(markdown(rows, checks, figures, elapsed, quick, coated, unbounded,
                                                fronts, stab, warm_s=warm_s, sections=cyto_lines + fsi_lines))
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=".tubeflow-old-", dir=parent))
            os.replace(target, old / "report")
        os.replace(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if old is not None and (old / "report").exists() and not target.exists():
            os.replace(old / "report", target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
    failed = [c for c in checks if not c.passed]
    print(f"tubeflow compare: {len(checks) - len(failed)}/{len(checks)} cross-checks passed; report in {target}")
    for c in failed:
        print(f"  FAIL {c.name}: {c.value:.3g} > {c.tolerance:.3g} ({c.detail})")
    return 1 if failed else 0
