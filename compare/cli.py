"""The ``tubeflow`` command line.

Units throughout: lengths on the tube radius, velocities on the centre-line speed of the
Poiseuille flow, stresses and pressures on ``mu V0 / rho0``, body force on
``mu V0 / rho0**2``, displacements on ``eps rho0`` (the thesis' Chapter 2 scalings).
Errors print one line on stderr and exit with status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from harmonic.exceptions import ContinuationError, ConvergenceError, TubeflowError

from .argv import Parser, add_solve_arguments, expand_scene_argv

#: the finite-deformation figures (compare/plots_fsi.py)
FSI_PLOTS = ("fsi-velocity", "fsi-shapes", "fsi-departure", "fsi-coated-departure", "fsi-coated-shapes",
             "fsi-coated-mesh")
UNITS = ("units: lengths on the tube radius; velocities on the Poiseuille centre-line speed V0; "
         "stresses on mu*V0/rho0; body force on mu*V0/rho0^2; displacements on eps*rho0")


def _solve_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "solve", help="solve one scene and print K, D, V, dP+ (and more)",
        description="Leading-order solution for a particle on the tube axis (finite deformation with "
                    "--method coupled). " + UNITS)
    add_solve_arguments(p)   # from the option table (compare/options.py); a scene file's keys are these flags


def _plot_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "plot", help="draw a thesis-style figure to a PNG file",
        description="Figures of Chapter 2: deformation (Fig 2.5), streamlines (Fig 2.11), "
                    "phase (Fig 2.9), stress (Fig 2.10); of Chapter 4 (coated cell, mor solid and "
                    "unbounded dot-dashed): slip (D, K, V vs gamma, Fig 4.2), pressure-drop (Fig 4.5a), "
                    "cell-deformation (u_r(alpha0, 0) vs gamma, Fig 4.9a), geometry (Figs 4.10, 4.12, "
                    "4.14), coated-shape (Fig 4.7); of Chapter 3 (unbounded, particle units): darcy-map "
                    "(L1 over kappa0 and gamma with lines of constant gamma_tilde, Figs 3.6 / 3.17; "
                    "--flow shear|poiseuille), unbounded-shape (deformed cross-sections, Figs 3.3/3.15); "
                    "finite deformation (fsi, both routes beside the MoR; --force F: f = F without Poiseuille "
                    "flow): fsi-velocity (Figs 2.3a/2.4a/2.7a), fsi-shapes (Figs 2.5/2.8), fsi-departure "
                    "(Figs 2.3b/2.6/2.7b), fsi-coated-departure|shapes|mesh (Figs 4.3, 4.7, B.3). " + UNITS)
    p.add_argument("kind", choices=["deformation", "streamlines", "phase", "stress", "slip", "pressure-drop",
                                    "cell-deformation", "geometry", "coated-shape", "darcy-map",
                                    "unbounded-shape", "sweep", *FSI_PLOTS],
                   help="which figure (sweep: a map of a tubeflow sweep results file, see below)")
    s = p.add_argument_group("plot sweep RESULTS --x X [--y Y] --z Z --kind contour|lines|phase "
                             "(compare/plots_sweep.py)")
    s.add_argument("data", nargs="?", default=None, metavar="RESULTS",
                   help="plot sweep: results file of tubeflow sweep (.csv, .json or .nc)")
    s.add_argument("--x", default=None, help="plot sweep: column on the horizontal axis")
    s.add_argument("--y", default=None,
                   help="plot sweep: column on the vertical axis (contour, phase) or of the line family (lines)")
    s.add_argument("--z", default=None, help="plot sweep: the plotted quantity, e.g. V, K, dP_extra, 'u_r[0]'")
    s.add_argument("--kind", dest="sweep_kind", default="contour", choices=["contour", "lines", "phase"],
                   help="plot sweep: contour map (log axes, dashed lines of constant gamma_tilde where "
                        "relevant; Fig 3.14), line family (Fig 4.2), sign/phase diagram (Fig 2.9)")
    s.add_argument("--where", action="append", default=[], metavar="KEY=VALUE",
                   help="plot sweep: fix another swept column (nearest value; repeatable)")
    p.add_argument("--alpha0", type=float, default=0.4,
                   help="coated figures: cell radius / tube radius (default 0.4)")
    p.add_argument("--flow", default="shear", choices=["shear", "poiseuille"],
                   help="Chapter 3 figures (darcy-map, unbounded-shape): the background flow (default shear)")
    p.add_argument("--darcy", type=float, default=None,
                   help="coated figures: the Darcy number kappa_0/rho_0^2 (geometry, coated-shape: default "
                        "10^-2.5; slip, pressure-drop, cell-deformation: one curve at this value instead of "
                        "the family 10^-3.5 ... 10^-1.5)")
    p.add_argument("--slip", type=float, default=None,
                   help="coated figures with one slip (geometry, coated-shape): Beavers-Joseph gamma in "
                        "[0, inf] (default 1); the slip, pressure-drop and cell-deformation figures sweep it")
    p.add_argument("-o", "--output", default=None,
                   help="output PNG file (required; plot sweep: default RESULTS_Z_KIND.png)")
    p.add_argument("--alpha", type=float, default=0.6, help="sphere radius / tube radius, in (0, 1) (default 0.6)")
    p.add_argument("--force", type=float, action="extend", nargs="+", default=None,
                   help="body force(s) f (units mu*V0/rho0^2); one panel or curve each (default: deformation 0; "
                        "streamlines -107.7 -39.3 100.3; stress -107.7 -39.3 31, the seed's values at alpha 0.6)")
    p.add_argument("--eps", type=float, action="extend", nargs="+", default=None,
                   help="strain parameter(s) eps for deformed shapes (default: deformation 0.08 0.2 0.4; "
                        "phase insets 0.1; coated-shape 0.03 0.06 0.09; fsi-shapes 0.08 0.2 0.3, with --force "
                        "0.1 0.4 0.7; fsi-velocity 0.05 0.1 0.2; fsi-departure 0.0125 ... 0.4; fsi-coated-* "
                        "0.01 ... 0.09)")
    p.add_argument("--order", type=int, default=0, choices=[0, 1],
                   help="streamlines: leading order (0, default) or the first-order correction (1)")
    p.add_argument("--frame", default="lab", choices=["lab", "particle"],
                   help="streamlines: lab frame (wall at rest, default) or particle frame (wall at -V)")
    p.add_argument("--tol", type=float, default=1e-8, help="relative tolerance of the solves (default 1e-8)")


def _compare_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "compare", help="the main job: cross-check report of the solvers against reference limits",
        description="Runs the built-in scenes, writes report.md, results.json and figures.")
    p.add_argument("--out", default="tubeflow-report", help="report folder (default tubeflow-report)")
    p.add_argument("--quick", action="store_true", help="fewer scenes (a smoke run)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _sweep_parser(sub: argparse._SubParsersAction) -> None:
    from .sweep.driver import MAX_BATCH
    from .sweep.grid import GRID_FORMS

    p = sub.add_parser(
        "sweep", help="solve a scene over a Cartesian grid of its parameters (parallel, resumable)",
        description="Sweep a scene over a Cartesian grid of its parameters: every point is a "
                    "'tubeflow solve' of the scene with the grid values substituted.  Grids: "
                    + GRID_FORMS + " (log: geometric from START to STOP).  Re-running the same command "
                    "skips the points already done (a killed sweep resumes where it stopped).")
    p.add_argument("scene", nargs="?", default=None, metavar="SCENE.toml",
                   help="TOML scene file (keys = the tubeflow solve flags); without it the grids must "
                        "give every required key (alpha)")
    p.add_argument("--grid", action="append", default=[], metavar="KEY=SPEC", required=True,
                   help="a swept scene key and its values, e.g. darcy=log:1e-5:1e-1:41, "
                        "alpha=lin:0.1:0.9:9, slip=list:0.1,1,inf, tol=1e-8 (repeatable)")
    p.add_argument("-o", "--output", required=True, help="results file: .csv, .json or .nc (netCDF)")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes (default: the CPU count; 1 = run in this process)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on a dask.distributed cluster: tcp://HOST:PORT, or 'local' to start a "
                        "LocalCluster of --workers processes (needs the 'sweep' extra)")
    p.add_argument("--batch", type=int, default=None,
                   help=f"points per task (default: about points/(8 workers), at most {MAX_BATCH})")
    p.add_argument("--overwrite", action="store_true", help="discard an existing output and its journal")
    p.add_argument("--retry-failed", action="store_true", help="re-run the points that failed before")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="tubeflow",
        description="Stokes flow around a particle on the axis of a tube: the method of reflections "
                    "with an exact wall operator, boundary integrals with the tube's Green's function, "
                    "the unbounded framework, lubrication, finite deformation. " + UNITS)
    sub = parser.add_subparsers(dest="command", required=True)
    _solve_parser(sub)
    _plot_parser(sub)
    _compare_parser(sub)
    _sweep_parser(sub)
    __import__("cytometry.cli").cli.register(sub)  # tubeflow cytometry lut|isoelastics|emodulus
    return parser


def scene_from_args(a: argparse.Namespace):
    """The :class:`~harmonic.scene.Scene` of parsed ``solve`` flags (:func:`compare.options.to_scene`)."""
    from .options import to_scene

    return to_scene(vars(a))


def _cmd_solve(a: argparse.Namespace) -> int:
    from .run import run

    scene = scene_from_args(a)
    try:
        res = run(scene, allow_unconverged=a.allow_unconverged, startup=True)
    except ContinuationError as e:
        if a.json:   # the error and the last converged solution, then the one error line
            from .run_fsi import failure

            print(json.dumps(failure(e, scene)))
        raise
    if a.json:
        print(json.dumps(res))
        return 0
    width = max(len(k) for k in res)
    for k, v in res.items():
        if k == "samples":
            print("samples:")
            keys = list(v[0].keys()) if v else []
            print("  " + "  ".join(f"{x:>14s}" for x in keys))
            for row in v:
                print("  " + "  ".join(f"{row[x]:14.8g}" for x in keys))
        elif isinstance(v, float):
            print(f"{k:<{width}}  {v:.12g}")
        else:
            print(f"{k:<{width}}  {v}")
    return 0


def _check_output_folder(path: str | None) -> None:
    """Refuse an output in a folder that does not exist before anything is computed or drawn."""
    from pathlib import Path

    if path is not None and not Path(path).resolve().parent.is_dir():
        raise OSError(f"-o/--output: folder {str(Path(path).parent)!r} does not exist")


def _cmd_plot(a: argparse.Namespace) -> int:
    _check_output_folder(a.output)
    if a.kind == "sweep":
        from .plots_sweep import cli_plot_sweep

        print(cli_plot_sweep(a))
        return 0
    if a.output is None:
        print("tubeflow plot: error: the following arguments are required: -o/--output (see --help)",
              file=sys.stderr)
        return 2
    if a.data is not None:
        raise ValueError(f"a results file ({a.data}) is only read by 'tubeflow plot sweep'")
    if a.kind in ("darcy-map", "unbounded-shape"):
        from . import figures_ch3

        if not str(a.output).lower().endswith(".png"):
            raise ValueError(f"output must be a .png file, got {a.output!r}")
        if a.kind == "darcy-map":
            figures_ch3.deformation_map(a.output, a.flow)
        else:
            figures_ch3.deformed_shapes(a.output, a.flow)
        print(a.output)
        return 0
    if a.kind in FSI_PLOTS:
        from . import plots_fsi

        plots_fsi.cli_plot(a.kind, a.output, alpha=a.alpha, forces=a.force, eps=a.eps, alpha0=a.alpha0,
                           darcy=a.darcy, slip=a.slip)
        print(a.output)
        return 0
    from . import plots

    plots.cli_plot(a.kind, a.output, alpha=a.alpha, forces=a.force, eps=a.eps, order=a.order,
                   frame=a.frame, tol=a.tol, alpha0=a.alpha0, darcy=a.darcy, slip=a.slip)
    print(a.output)
    return 0


def _cmd_sweep(a: argparse.Namespace) -> int:
    """``tubeflow sweep``: 0 all points succeeded, 1 some failed, 2 bad input, 130 interrupted."""
    from .scenefile import load_scene
    from .sweep import SweepError, parse_grid, sweep

    base = load_scene(a.scene) if a.scene is not None else {}
    grids = [parse_grid(g) for g in a.grid]
    if a.workers is not None and a.workers < 1:
        raise SweepError(f"--workers must be >= 1, got {a.workers}")
    res = sweep(base, grids, a.output, workers=a.workers, scheduler=a.scheduler, batch=a.batch,
                progress=not a.no_progress, overwrite=a.overwrite, retry_failed=a.retry_failed)
    print(res.summary(), file=sys.stderr)
    if res.interrupted:
        return 130
    print(res.output)
    return 1 if res.failed else 0


def _cmd_compare(a: argparse.Namespace) -> int:
    from .report import main_job

    return main_job(out=a.out, quick=a.quick, progress=not a.no_progress)


def _first_line(e: BaseException) -> str:
    """The first line of an error, naming the command-line flag where the API names a keyword."""
    msg = str(e).splitlines()[0] if str(e) else type(e).__name__
    return (msg.replace("allow_unconverged=True (--allow-unconverged)", "--allow-unconverged")
            .replace("allow_unconverged=True", "--allow-unconverged"))


def _cmd_cytometry(args) -> int:
    from cytometry.cli import run  # imported only for this command

    return run(args)


def main(argv: Sequence[str] | None = None) -> int:
    """``tubeflow``: 0 on success; bad input or an unreachable tolerance print one line on stderr
    and return 2.  Warnings are printed (one line each, once) only when the command succeeds, so
    that a failing command prints its one error line and nothing else."""
    import warnings

    parser = build_parser()
    # `solve SCENE.toml [flags]` -> the equivalent flags
    args = parser.parse_args(expand_scene_argv(parser, sys.argv[1:] if argv is None else argv))
    handler = {"solve": _cmd_solve, "plot": _cmd_plot, "compare": _cmd_compare, "sweep": _cmd_sweep,
               "cytometry": _cmd_cytometry}[args.command]
    with warnings.catch_warnings(record=True) as caught:
        try:
            rc = handler(args)
        except ConvergenceError as e:
            print(f"tubeflow: not converged: {_first_line(e)}", file=sys.stderr)
            return 2
        except (TubeflowError, ValueError, OSError) as e:
            print(f"tubeflow: error: {_first_line(e)}", file=sys.stderr)
            return 2
    for text in dict.fromkeys(str(w.message).splitlines()[0] for w in caught):
        print(f"tubeflow: warning: {text}", file=sys.stderr)
    return rc


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
