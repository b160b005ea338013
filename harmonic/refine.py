"""The one refinement driver: what "converged" means, for every route.

A route (the method of reflections, the boundary integrals, a finite-element model, ...)
supplies four things and the driver does the rest:

* ``solve(level) -> S``: one solution at one resolution ``level`` (any object: a mode
  count, a panel refinement, a mesh size);
* a resolution sequence: the ``start`` level and ``finer(level, solution) -> level | None``
  (``None`` at the route's cap); optionally ``coarser(level) -> level | None``, used only
  when ``start`` is already at the cap;
* ``difference(a, b) -> float | dict[str, float]``: the change of the route's results
  between two solutions, each quantity measured the way ``tol`` bounds it (see
  :func:`normalised`);
* optionally ``floor(solution) -> float | dict``: a bound on the solution's own rounding
  error (e.g. ``eps`` times a condition number), which no refinement removes.

**Estimate.**  With ``d_k`` the change between levels ``k - 1`` and ``k`` and the observed
ratio ``q = d_k / d_(k-1)``, a geometric sequence has the error ``d_k q / (1 - q)`` at level
``k``; the estimate of the finer solution is ``d_k max(1, q / (1 - q)) + floor`` (``q``
capped at 0.9; one difference alone is taken at face value, i.e. ``q <= 1/2`` is
assumed).  With a fixed resolution (the user chose it) the *coarse* solution is returned
and its estimate is ``2 d + floor`` (its error is ``d + d q / (1 - q) <= 2 d``).

**Stopping.**  Refinement stops at the first of: the estimate of every quantity is
``<= tol`` ("tol"); the route's cap ("cap"); the rounding floor exceeds ``tol`` and the
truncation part is already below it ("rounding": the best the route can do; at once with
``best_effort=False``); the change has not halved over three refinements ("stalled": a
rounding plateau; three, not two, because a modal series may oscillate before it
converges).
``converged`` means exactly ``estimate <= tol``.

**Errors.**  :meth:`Refinement.check` raises :class:`~harmonic.exceptions.ConvergenceError`
(carrying the result) for an unconverged result unless ``allow_unconverged``.

>>> import math
>>> def trapezoid(n):                      # level: panels of the trapezoid rule for int_0^1 e^x
...     x = [i / n for i in range(n + 1)]
...     return sum(math.exp(t) for t in x) / n - (math.exp(0) + math.exp(1)) / (2 * n)
>>> r = refine(trapezoid, 4, lambda n, s: 2 * n if n < 10**5 else None,
...            lambda a, b: abs(a - b) / abs(b), tol=1e-8)
>>> r.converged, r.level, r.reason, abs(r.solution - (math.e - 1)) <= r.estimate
(True, 8192, 'tol', True)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Generic, TypeVar

from .exceptions import ConvergenceError

L = TypeVar("L")
S = TypeVar("S")

EPS = 2.220446049250313e-16
Q_MAX = 0.9          # the largest ratio the tail factor trusts
STALL = 0.5          # stalled: the change has not fallen by this factor over three refinements


def normalised(error: float, *parts: float) -> float:
    """``error`` over the sum of the magnitudes of the parts of a quantity.

    This is how ``tol`` bounds every result: K and D have one part (their value), so the
    bound is relative; ``V = V_hat + V_tilde`` and ``dP+ = dP_P + V dP_T`` are measured
    against ``|V_hat| + |V_tilde|`` and ``|dP_P| + |V dP_T|``, which equals the relative
    error when the parts do not cancel and stays defined when they do (``V = 0`` at the
    body force that holds the particle still).
    """
    return _normalised(error, parts, 0)


def _normalised(error: float, parts: tuple[float, ...], start: int) -> float:
    """:func:`normalised` over ``parts[start:]`` (no slicing: the driver's hot path)."""
    scale = 0.0
    for i in range(start, len(parts)):
        scale += abs(parts[i])
    if scale == 0.0:
        return 0.0 if error == 0.0 else math.inf
    return abs(error) / scale


def changes(a: Mapping[str, tuple[float, ...]], b: Mapping[str, tuple[float, ...]],
            least: float = 8 * EPS) -> dict[str, float]:
    """Normalised change of every quantity from ``a`` to ``b`` (``{name: (value, *parts)}``,
    e.g. :func:`harmonic.faxen.observables`), each at least ``least`` (the rounding of a
    difference of two computed numbers)."""
    out = {}
    for k, bk in b.items():
        d = _normalised(a[k][0] - bk[0], bk, 1)
        out[k] = least if d < least else d       # max(d, least), NaN kept
    return out


def modes_for_tol(alpha: float, tol: float, *, minimum: int = 3, extra: int = 1) -> int:
    """Even modes ``N`` a modal series about a sphere of radius ``alpha`` needs for ``tol``.

    The series of a sphere on the axis of the tube converge like
    ``exp(-5.3 N sqrt(1 - alpha))`` (measured for K, D of the method of reflections and the
    coated cell's surface series; the rate is that of the wall's reflection of degree ``n``
    across the gap).  Returns ``max(minimum, ceil(log(1/tol) / (5.3 sqrt(1 - alpha))) + extra)``.
    """
    n = math.log(1.0 / tol) / (5.3 * math.sqrt(max(1.0 - alpha, 1e-300)))
    return max(minimum, int(math.ceil(min(n, 1e9))) + extra)


def _as_dict(x: float | Mapping[str, float]) -> dict[str, float]:
    if type(x) is float:
        return {"value": x}
    if type(x) is dict or isinstance(x, Mapping):
        return {k: float(v) for k, v in x.items()}
    return {"value": float(x)}


@dataclass(frozen=True)
class Refinement(Generic[S]):
    """Outcome of :func:`refine`.

    Attributes
    ----------
    solution, level : S, L
        The accepted solution and its level (the finest computed, or the user's level
        when the resolution was fixed).
    partner : S or None
        The other solution of the last comparison (coarser, or finer when fixed).
    estimate : float
        Estimated error of ``solution``: the largest of ``estimates``.
    estimates : dict
        Per quantity (the keys of the route's ``difference``), each measured as ``tol`` is.
    converged : bool
        ``estimate <= tol``.
    reason : str
        Why refinement stopped: "tol", "cap", "rounding", "stalled" or "fixed".
    history : tuple of float
        The largest change ``max d_k`` of each refinement step.
    """

    solution: S
    level: Any
    partner: S | None
    estimate: float
    estimates: dict[str, float]
    converged: bool
    reason: str
    tol: float
    history: tuple[float, ...] = field(default=())

    def describe(self) -> str:
        """One phrase saying why refinement stopped."""
        return {"tol": "tolerance met", "cap": "at the resolution cap",
                "rounding": "rounding error exceeds tol", "stalled": "the estimate stalled",
                "fixed": "resolution fixed by the caller"}.get(self.reason, self.reason)

    def check(self, result: object, allow_unconverged: bool, what: str, where: str = "",
              detail: str = "") -> object:
        """Return ``result``, or raise ConvergenceError (carrying it) when not converged and
        not ``allow_unconverged``.  ``what`` names the route, ``where`` the scene, ``detail``
        adds the route's own explanation (resolution, regime)."""
        if self.converged or allow_unconverged:
            return result
        loc = f" at {where}" if where else ""
        more = f", {detail}" if detail else ""
        raise ConvergenceError(
            f"{what}: tol={self.tol:g} not reached{loc}: estimate {self.estimate:.3g} "
            f"({self.describe()}{more}); pass allow_unconverged=True "
            "(--allow-unconverged) to get the result flagged",
            float(self.estimate), self.tol, result)


def _tail(d: dict[str, float], prev: dict[str, float] | None) -> dict[str, float]:
    """Estimated error of the finer solution from the last change ``d`` and the previous one."""
    out = {}
    for k, dk in d.items():
        factor = 1.0
        if prev is not None and prev.get(k, 0.0) > 0.0:
            q = min(dk / prev[k], Q_MAX)
            if q > 0.5:
                factor = q / (1.0 - q)
        out[k] = dk * factor
    return out


def _plus(a: dict[str, float], b: dict[str, float] | None) -> dict[str, float]:
    if not b:
        return a
    if len(b) == 1 and "value" in b and not (len(a) == 1 and "value" in a):
        return {k: v + b["value"] for k, v in a.items()}
    return {k: v + b.get(k, 0.0) for k, v in a.items()}


def refine(
    solve: Callable[[L], S],
    start: L,
    finer: Callable[[L, S], L | None],
    difference: Callable[[S, S], float | Mapping[str, float]],
    tol: float,
    *,
    coarser: Callable[[L], L | None] | None = None,
    floor: Callable[[S], float | Mapping[str, float]] | None = None,
    fixed: bool = False,
    best_effort: bool = True,
) -> Refinement[S]:
    """Refine ``solve`` from ``start`` until its estimated error is ``<= tol`` (see the module).

    Parameters
    ----------
    solve : callable
        ``solve(level)``: one solution.
    start : level
        The first level (typically predicted from ``tol``).
    finer : callable
        ``finer(level, solution)``: the next level, or None at the cap.
    difference : callable
        ``difference(a, b)``: the change from ``a`` to ``b``, a float or a mapping of
        quantity names to floats, each normalised the way ``tol`` bounds it.
    tol : float
        The tolerance.
    coarser : callable, optional
        ``coarser(level)``: a level below, used when ``start`` is already at the cap.
    floor : callable, optional
        ``floor(solution)``: rounding bound added to the estimate.
    fixed : bool
        The caller fixed the resolution: compare ``start`` with one finer level and return
        ``start`` with the estimate ``2 d + floor``.
    best_effort : bool
        When the rounding floor already exceeds ``tol``, refine on to the best result the
        route can give (for ``allow_unconverged``); False: stop at once ("rounding"), since
        the result cannot converge.
    """
    level = start
    coarse = solve(level)
    fine_level = finer(level, coarse)
    rnd = (lambda s: _as_dict(floor(s))) if floor is not None else (lambda s: None)
    if fine_level is None:
        low = coarser(level) if coarser is not None else None
        if low is None:
            est = {"value": math.inf}
            return Refinement(coarse, level, None, math.inf, est, False, "cap", tol)
        d = _as_dict(difference(solve(low), coarse))
        est = _plus(d, rnd(coarse))
        e = max(est.values())
        return Refinement(coarse, level, None, e, est, e <= tol, "tol" if e <= tol else "cap", tol, (max(d.values()),))
    history: list[float] = []
    prev: dict[str, float] | None = None
    while True:
        fine = solve(fine_level)
        d = _as_dict(difference(coarse, fine))
        history.append(max(d.values()))
        if fixed:
            est = _plus({k: 2.0 * v for k, v in d.items()}, rnd(coarse))
            e = max(est.values())
            return Refinement(coarse, level, fine, e, est, e <= tol, "fixed", tol, tuple(history))
        f = rnd(fine)
        tail = _tail(d, prev)
        est = _plus(tail, f)
        e = max(est.values())
        reason = None
        if e <= tol:
            reason = "tol"
        elif f is not None and max(f.values()) > tol and (not best_effort or max(tail.values()) <= max(f.values())):
            reason = "rounding"   # refining further cannot help (or is not wanted)
        elif len(history) >= 4 and history[-1] > STALL * history[-4]:
            reason = "stalled"
        else:
            nxt = finer(fine_level, fine)
            if nxt is None:
                reason = "cap"
        if reason is not None:
            return Refinement(fine, fine_level, coarse, e, est, e <= tol, reason, tol, tuple(history))
        prev, coarse, level, fine_level = d, fine, fine_level, nxt
