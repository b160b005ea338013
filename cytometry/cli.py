"""``tubeflow cytometry lut|isoelastics|emodulus``: tables in dclab's formats and the inverse query.

Units of the flags are RT-DC's: lengths in um, areas in um^2, flow rates in uL/s, viscosities
in mPa s, moduli in kPa (the Python API takes SI).  Implausible values -- a flow rate in m^3/s
given to ``--flow-rate``, a width in m given to ``--channel-width`` -- are refused with one line
naming the flag's unit.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from harmonic.exceptions import ParameterError

DEFAULT_ALPHA = "0.1:0.9:100"
DEFAULT_EMODULUS = "0.3:30:100"
QUERY_ALPHA = "0.05:0.95:91"
QUERY_EMODULUS = "0.1:100:91"
DEFAULT_LINES = "0.5,0.75,1,1.5,2,3,5,7.5,10"
FINITE_ALPHA = "0.3:0.8:6"          # finite: one fsi solve per point (the table and the query)
FINITE_EMODULUS = "1.5:15:6"


def _range(text: str) -> tuple[float, float, int]:
    parts = text.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        return float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected START:STOP:NUM, got {text!r}") from None


def _floats(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


def _common(p: argparse.ArgumentParser, query: bool = False) -> None:
    g = p.add_argument_group("channel (RT-DC units)")
    shape = g.add_mutually_exclusive_group(required=True)
    shape.add_argument("--channel-width", type=float, metavar="UM",
                       help="square channel width in um (mapped on the cylinder of equal hydraulic resistance)")
    shape.add_argument("--channel-radius", type=float, metavar="UM", help="cylindrical channel radius in um")
    g.add_argument("--flow-rate", type=float, required=True, metavar="UL_S", help="flow rate in uL/s")
    g.add_argument("--viscosity", type=float, required=True, metavar="MPA_S", help="medium viscosity in mPa s")
    g.add_argument("--convention", default="square-peak", choices=["square-peak", "cylinder-centreline"],
                   help="flow rate -> centre-line speed V0: the square duct's own peak speed (Mietke's, "
                        "LE-2D-ana-18), or the equivalent cylinder's 2Q/(pi R^2) (LE-2D-FEM-19); a "
                        "cylindrical channel has only the latter")
    m = p.add_argument_group("model")
    m.add_argument("--model", default="linear", choices=["linear", "coated", "finite"],
                   help="linear: leading-order elastic sphere (E = 3 mu_s); coated: hydrogel-coated cell "
                        "or bead (E = 2(1+nu) mu_s of the skeleton, outer surface imaged); finite: "
                        "neo-Hookean sphere at finite deformation (fsi route B, one solve per grid point: "
                        "minutes; points beyond fsi's reach are left out)")
    m.add_argument("--core-fraction", type=float, default=None, metavar="F",
                   help="coated: cell (core) radius over the imaged radius, in [0, 1) (default 0.5)")
    m.add_argument("--darcy", type=float, default=None, metavar="K",
                   help="coated: Darcy number kappa_0 / R^2 on the (equivalent) channel radius (default 1e-3)")
    m.add_argument("--slip", type=float, default=None, metavar="G",
                   help="coated: Beavers-Joseph slip gamma (default inf: no slip)")
    m.add_argument("--poisson", type=float, default=None, metavar="NU",
                   help="coated: Poisson's ratio of the skeleton in [0, 0.5] (default 0.25)")
    t = p.add_argument_group("table")
    t.add_argument("--alpha", type=_range, default=None, metavar="START:STOP:NUM",
                   help=f"blockages r_cell / R (linear spacing; default {QUERY_ALPHA if query else DEFAULT_ALPHA}, "
                        f"finite {FINITE_ALPHA})")
    t.add_argument("--emodulus", type=_range, default=None, metavar="START:STOP:NUM",
                   help=f"Young's moduli in kPa (geometric spacing; default "
                        f"{QUERY_EMODULUS if query else DEFAULT_EMODULUS}, finite {FINITE_EMODULUS})")
    t.add_argument("--tol", type=float, default=None,
                   help="tolerance of each solve (relative; default 1e-8, finite 1e-4 on V and alpha x 1e-4 "
                        "tube radii on the surface)")
    t.add_argument("--no-cache", action="store_true", help="do not read or write the table cache")


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``tubeflow cytometry`` and its sub-commands to the ``tubeflow`` parser."""
    p = sub.add_parser("cytometry", help="deformability cytometry: lookup tables, isoelastics, E from images",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    cs = p.add_subparsers(dest="cytometry_command", required=True)
    fmt = argparse.ArgumentDefaultsHelpFormatter
    lut = cs.add_parser("lut", help="write a lookup table in dclab's format (get_emodulus(lut_data=FILE))",
                        formatter_class=fmt)
    _common(lut)
    lut.add_argument("--feature", default="area_um", choices=["area_um", "volume"], help="first column")
    lut.add_argument("--refine", type=int, default=4,
                     help="write an alpha grid this many times denser (spline of the displacement; for "
                          "dclab's linear interpolation where the isoelastics crowd); finite: alpha and "
                          "E both, splines of the features through the solved points")
    lut.add_argument("--small-strain-only", action="store_true",
                     help="write only points whose small-strain indicators (2.34), (2.37) are <= 0.3")
    lut.add_argument("-o", "--output", required=True, help="output .txt file")
    iso = cs.add_parser("isoelastics", help="write isoelastics in dclab's format (Isoelastics([FILE]))",
                        formatter_class=fmt)
    _common(iso)
    iso.add_argument("--lines", type=_floats, default=_floats(DEFAULT_LINES), metavar="KPA,...",
                     help="moduli of the lines in kPa (within --emodulus)")
    iso.add_argument("--feature", default="area_um", choices=["area_um", "volume"], help="first column")
    iso.add_argument("-o", "--output", required=True, help="output .txt file")
    em = cs.add_parser("emodulus", help="Young's modulus of a cell from its area and deformation",
                       formatter_class=fmt)
    em.add_argument("--area-um", type=float, required=True, metavar="UM2",
                    help="projected (convex-hull) area of the cell in um^2")
    em.add_argument("--deform", type=float, required=True, help="deformation 1 - circularity (convex hull)")
    _common(em, query=True)
    em.add_argument("--json", action="store_true", help="print one JSON object")


def _model(a):
    from .models import get_model

    params = {k: v for k, v in (("core_fraction", a.core_fraction), ("darcy", a.darcy), ("slip", a.slip),
                                ("poisson", a.poisson)) if v is not None}
    if a.model != "coated" and params:
        raise ParameterError(f"--{next(iter(params)).replace('_', '-')} applies to --model coated only")
    return get_model(a.model, **params)


def _table(a):
    from .cache import cached_table
    from .channel import Channel
    from .table import grid

    model = _model(a)
    channel = Channel.from_user_units(width_um=a.channel_width, radius_um=a.channel_radius,
                                      flow_rate_ul_s=a.flow_rate, viscosity_mpa_s=a.viscosity,
                                      convention=a.convention)
    query = a.cytometry_command == "emodulus"
    finite = a.model == "finite"
    e0, e1, ne = a.emodulus or _range(FINITE_EMODULUS if finite else QUERY_EMODULUS if query else DEFAULT_EMODULUS)
    young = grid((e0 * 1e3, e1 * 1e3, ne), "emodulus", geometric=True)
    alpha = grid(a.alpha or _range(FINITE_ALPHA if finite else QUERY_ALPHA if query else DEFAULT_ALPHA),
                 "alpha", geometric=False)
    return cached_table(model, channel, alpha=alpha, young=young, tol=a.tol, use_cache=not a.no_cache)


def run(a: argparse.Namespace) -> int:
    """Run a parsed ``tubeflow cytometry`` command."""
    from . import dclabfmt

    if a.cytometry_command == "emodulus":
        if not (a.area_um > 0 and math.isfinite(a.area_um)):
            raise ParameterError(f"--area-um must be a positive area in um^2, got {a.area_um!r}")
        if not 0 < a.deform < 1:
            raise ParameterError(f"--deform must lie in (0, 1), got {a.deform!r}")
        from .inverse import Inverse

        t = _table(a)
        r = Inverse(t)(a.area_um * 1e-12, a.deform)
        out = r.as_dict() | {"model": t.model.params(), "conversion": t.channel.record()}
        if a.json:
            print(json.dumps(out, default=str))
        else:
            print(f"emodulus   {r.young / 1e3:.6g} kPa   (interpolation error <= {r.interpolation_error:.1e})")
            print(f"cell       radius {r.cell_radius * 1e6:.4g} um, alpha = {r.alpha:.5g}, eps = {r.eps:.4g}")
            for k, v in r.indicators.items():
                beyond = "  (beyond 0.3)" if v > 0.3 and t.model.linear else ""
                print(f"indicator  {k} = {v:.3g}{beyond}")
        return 0
    t = _table(a)
    if a.cytometry_command == "lut":
        path = dclabfmt.write_lut(t, a.output, a.feature, a.small_strain_only, a.refine)
    else:
        path = dclabfmt.write_isoelastics(t, a.output, [x * 1e3 for x in a.lines], a.feature)
    meta = t.meta()
    v = meta["validity"]
    if "finite" in meta:
        f = meta["finite"]
        print(f"tubeflow: {f['solves']} fsi solves (computed in {f['elapsed_s']:.0f} s); {f['left_out']} grid "
              f"points left out (beyond fsi's reach or unconverged: listed in the metadata's flags)", file=sys.stderr)
    elif v["beyond_threshold"]:
        print(f"tubeflow: warning: {v['beyond_threshold']} of {v['physical_points']} points beyond the "
              f"small-strain indicators (> {v['threshold']}): counted in the metadata", file=sys.stderr)
    print(path)
    return 0
