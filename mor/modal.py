"""One truncation of the method of reflections: the direct (j -> infinity) solve of both unit
problems on ``N`` even modes, with a bound on its own rounding error.

The unit problems P and T (see :mod:`mor.solver`) share one matrix: ``(I - S W) x = S y0``
with the particle's response ``S`` (:mod:`harmonic.response`, :mod:`harmonic.coating`),
the exact wall operator ``W`` (:mod:`mor.wall`) and the two backgrounds ``y0`` as columns.
Everything that depends only on ``N`` (degrees, the rigid response, index arrays) is
computed once per ``N``; nothing that depends on ``alpha`` is cached, so a result never
depends on what was solved before.

**Rounding.**  Near contact the system amplifies a relative change ``delta`` of the wall's
entries to about ``1e6 delta`` in K at alpha = 0.99 and ``2e8 delta`` at 0.999 (measured), so
float64 rounding of the moment table and of the solve costs 1e-10 and 4e-8 there -- errors
that are the same at every truncation and therefore invisible to a comparison of two
truncations.  Each solve bounds them to first order: with ``w = M^-T g`` (``g`` picks the
force coefficient ``B_2``) the change of ``g . x`` under entrywise perturbations
``|dW| <= eps_W |W|_terms`` (the magnitudes of the terms behind each entry,
:func:`mor.wall.wall_matrix` ``magnitude=True``) and the solve's backward error is at most
``eps_W |w|^T |S| |W|_terms |x| + c eps |w|^T |M| |x|``.  When that bound exceeds what the
caller needs, the truncation is solved again in extended precision: the wall in
``numpy.longdouble`` from the moments' ``hi + lo``, and the float64 LU refined
iteratively with longdouble residuals -- 2000 times less rounding on x86 (where longdouble
is float64, the bound says so and the tolerance is refused honestly).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from harmonic.axial import Tractions, unit_pressure_drop
from harmonic.modes import Modes, background_poiseuille, background_uniform
from harmonic.response import RigidSphere
from harmonic.threads import solver_scope

from . import moments, wall
from . import reflections as refl

EPS = float(np.finfo(float).eps)
EPS_LD = float(np.finfo(np.longdouble).eps)
#: standard deviation of an entry's rounding in units of eps times its terms' magnitudes
#: (a handful of products and sums, each off by a uniform +-eps/2: std ~ 0.3 eps apiece)
C_ENTRY = 1.0
#: the same for the solve: backward error of the float64 LU, or the rounding of the
#: longdouble residual in the refined solve
C_SOLVE = 2.0
#: refinement steps of the extended solve (each gains ~ -log10(eps cond) digits)
REFINE_STEPS = 6


@functools.cache
def _rigid_operator(N: int) -> np.ndarray:
    """The rigid sphere's response operator on ``N`` even modes (alpha-independent)."""
    S = refl.response_operator(RigidSphere().matrix(wall.degrees(0, N)))
    S.setflags(write=False)
    return S


def background(ns: np.ndarray, alpha: float) -> np.ndarray:
    """The incident fields of P (Poiseuille, column 0) and T (uniform -1, column 1) as
    scaled regular coefficients ``[C; D]`` (:mod:`harmonic.modes`)."""
    bp = background_poiseuille(ns, alpha)
    bt = background_uniform(ns, alpha, -1.0)
    return np.column_stack([np.concatenate([bp.C, bp.D]), np.concatenate([bt.C, bt.D])])


@dataclass(frozen=True)
class ModalSolution:
    """Singular and regular coefficients of the two unit problems at one truncation ``N``.

    Attributes
    ----------
    alpha, N : float, int
        Radius and number of even modes (degrees ``2 .. 2N``).
    K, D : float
        Wall factors (2.45) from the force coefficient ``B_2`` (A.31)-(A.33).
    rounding : float
        First-order bound on the relative rounding error of K and D (see the module).
    extended : bool
        Whether the wall and the solve were in extended precision.
    S, W, y0, x, y : ndarray
        Response, wall, backgrounds, singular and regular coefficients (``y = y0 + W x``;
        formed on first access unless the solve gave it, e.g. in extended precision).
    response : object
        The particle model (:class:`~harmonic.response.RigidSphere` or
        :class:`~harmonic.coating.CoatedSphere`).
    """

    alpha: float
    N: int
    K: float
    D: float
    rounding: float
    extended: bool
    S: np.ndarray = field(repr=False)
    W: np.ndarray = field(repr=False)
    y0: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    y_given: np.ndarray | None = field(repr=False)
    response: object = field(default=None, repr=False)

    @functools.cached_property
    def y(self) -> np.ndarray:
        return self.y0 + self.W @ self.x if self.y_given is None else self.y_given

    def _modes(self, col: int, upto: int | None = None) -> Modes:
        L = self.N
        k = L if upto is None else upto
        x, y = self.x[:, col], self.y[:, col]
        return Modes(wall.degrees(0, L)[:k], x[:k], x[L : L + k], y[:k], y[L : L + k], self.alpha)

    @functools.cached_property
    def condition(self) -> float:
        """1-norm condition number of the equilibrated system (computed on request)."""
        return Scaled(np.eye(self.S.shape[0]) - _apply_response(self.S, self.W)).condition()

    @functools.cached_property
    def modes_P(self) -> Modes:
        return self._modes(0)

    @functools.cached_property
    def modes_T(self) -> Modes:
        return self._modes(1)

    @property
    def rigid(self) -> bool:
        return isinstance(self.response, RigidSphere)

    @functools.cached_property
    def tractions(self) -> tuple[Tractions, Tractions]:
        moving = not self.rigid
        return (Tractions.of(self.modes_P.on_sphere(), moving),
                Tractions.of(self.modes_T.on_sphere(), moving))

    @functools.cached_property
    def pressure_drops(self) -> tuple[float, float]:
        """``dP+`` of the unit problems P and T (reciprocal theorem, :mod:`harmonic.axial`).

        A rigid surface does not move, and ``(2/pi) int (1 - rho^2) f_z dS`` involves the
        traction's degrees 2 and 4 only, so only those are formed."""
        if self.rigid:
            k = min(2, self.N)
            tr = [Tractions.of(self._modes(c, k).on_sphere()) for c in (0, 1)]
        else:
            tr = self.tractions
        return unit_pressure_drop(tr[0], self.alpha), unit_pressure_drop(tr[1], self.alpha)


def _apply_response(S: np.ndarray, W: np.ndarray) -> np.ndarray:
    """``S @ W`` for the per-degree response operator (2x2 blocks of diagonals,
    :func:`mor.reflections.response_operator`): ``O(L^2)`` instead of a dense product."""
    L = S.shape[0] // 2
    a, b = np.diagonal(S[:L, :L]), np.diagonal(S[:L, L:])
    c, d = np.diagonal(S[L:, :L]), np.diagonal(S[L:, L:])
    top, bot = W[:L], W[L:]
    return np.concatenate([a[:, None] * top + b[:, None] * bot, c[:, None] * top + d[:, None] * bot])


class Scaled:
    """The system ``diag(r) M diag(c)`` (rows, then columns scaled to unit max-norm) and its
    solves.  numpy's LAPACK serves the one-off solves -- so that solving a scene imports no
    scipy (0.15-0.5 s of start-up); the refined solve's repeated ones factor once with
    scipy's LAPACK."""

    def __init__(self, M: np.ndarray):
        self.r = 1.0 / np.abs(M).max(axis=1)
        Mr = M * self.r[:, None]
        self.c = 1.0 / np.abs(Mr).max(axis=0)
        self.Me = Mr * self.c[None, :]
        self._lu = None

    def solve(self, b: np.ndarray) -> np.ndarray:
        return np.linalg.solve(self.Me, b * self.r[:, None]) * self.c[:, None]

    def adjoint_unit(self, k: int) -> np.ndarray:
        """``w`` with ``M^T w = e_k``."""
        g = np.zeros(self.Me.shape[0])
        g[k] = self.c[k]
        return np.linalg.solve(self.Me.T, g) * self.r

    def refine_solve(self, b: np.ndarray) -> np.ndarray:
        """Repeated solves (iterative refinement): one LU, reused."""
        from scipy.linalg import lapack

        if self._lu is None:
            lu, piv, info = lapack.dgetrf(self.Me)
            if info != 0:
                raise np.linalg.LinAlgError("singular modal system")
            self._lu = (lu, piv)
        return lapack.dgetrs(*self._lu, b * self.r[:, None])[0] * self.c[:, None]

    def condition(self) -> float:
        return float(np.linalg.cond(self.Me, 1))


def _solve_double(M: np.ndarray, b: np.ndarray):
    fac = Scaled(M)
    return fac.solve(b), fac


def _solve_extended(M_ld: np.ndarray, b_ld: np.ndarray):
    """``M x = b`` with ``M, b`` in longdouble: float64 LU, longdouble residual refinement."""
    fac = Scaled(M_ld.astype(float))
    x = fac.refine_solve(b_ld.astype(float)).astype(np.longdouble)
    for _ in range(REFINE_STEPS):
        dx = fac.refine_solve((b_ld - M_ld @ x).astype(float))
        x = x + dx
        if np.abs(dx).max() <= EPS_LD * np.abs(x).max():
            break
    return x, fac


def _rounding(alpha: float, ns: np.ndarray, x: np.ndarray, fac, S: np.ndarray, Wabs: np.ndarray, M: np.ndarray,
              eps_table: float, eps: float) -> float:
    """Bound on the relative rounding error of the force coefficients ``x[L, :]`` (D, K).

    Three sources, each through the adjoint ``w = M^-T e_L``: the moment table (each
    moment rounded once, to ``eps_table / 2``: worst case ``sum |s mu| eps_table / 2`` over
    the exact sensitivities ``s`` of :func:`mor.wall.moment_sensitivity`); the rounding of
    every entry (``C_ENTRY eps`` of its terms' magnitudes) and the solve's backward error
    (``C_SOLVE eps |M|``), independent from entry to entry, counted as ten standard
    deviations of their sum."""
    L = ns.size
    w = fac.adjoint_unit(L)
    u = S.T @ w
    mu = np.abs(moments.table())
    worst = 0.0
    for col in range(x.shape[1]):
        xc = x[:, col].astype(float)
        scale = max(abs(xc[L]), 1e-300)
        sens = wall.moment_sensitivity(alpha, ns, np.outer(u, xc))
        table = 0.5 * eps_table * float(np.nansum(np.abs(sens) * mu))
        entry = C_ENTRY * eps * float(np.sqrt(((u[:, None] * Wabs * xc[None, :]) ** 2).sum()))
        solve = C_SOLVE * eps * float(np.sqrt(((w[:, None] * np.abs(M) * xc[None, :]) ** 2).sum()))
        worst = max(worst, (table + 10.0 * (entry + solve)) / scale)
    return worst


#: worst-case rounding of an entry (its table moments, its few products and sums) in units
#: of eps times the magnitudes of its terms
WORST_ENTRY = 4.0


def worst_case_rounding(x: np.ndarray, fac, S: np.ndarray, Wabs: np.ndarray, M: np.ndarray, b: np.ndarray,
                        L: int) -> float:
    """The cheap bound: ``eps (4 |S^T w|^T |W|_terms |x| + C_SOLVE |w|^T |M| |x| + |w|^T |b|)``
    over ``|x[L]|`` (entrywise worst case, first order; it covers the table as well, each
    moment being one of the terms)."""
    w = fac.adjoint_unit(L)
    ax, aw = np.abs(x), np.abs(w)
    pert = WORST_ENTRY * (np.abs(w @ S) @ (Wabs @ ax)) + C_SOLVE * (aw @ (np.abs(M) @ ax)) + aw @ np.abs(b)
    return EPS * float((pert / np.maximum(np.abs(x[L]), 1e-300)).max())


def solve_modes(alpha: float, N: int, response=None, need: float = 0.0,
                precision: str = "auto") -> ModalSolution:
    """Direct (j -> infinity) solve of both unit problems on ``N`` even modes.

    Parameters
    ----------
    alpha, N : float, int
        Radius (tube radius 1) and number of even modes.
    response : object, optional
        The particle (:class:`~harmonic.response.RigidSphere` by default, or a
        :class:`~harmonic.coating.CoatedSphere` of radius ``alpha``).
    need : float
        The rounding the caller can accept: with ``precision="auto"`` a float64 solve whose
        bound exceeds ``need / 8`` is repeated in extended precision.
    precision : {"auto", "double", "extended"}
    """
    response = response or RigidSphere()
    ns = wall.degrees(0, N)
    L = ns.size
    S = _rigid_operator(N) if isinstance(response, RigidSphere) else refl.response_operator(response.matrix(ns))
    y0 = background(ns, alpha)
    Wabs = wall.wall_matrix(alpha, ns, magnitude=True)
    with solver_scope(2 * L):
        if precision != "extended":
            W = wall.wall_matrix(alpha, ns)
            M = np.eye(2 * L) - _apply_response(S, W)
            b = S @ y0
            x, fac = _solve_double(M, b)
            rnd = worst_case_rounding(x, fac, S, Wabs, M, b, L)
            if rnd > need / 8:  # the sharper bound (exact table sensitivities) may still allow need
                rnd = min(rnd, _rounding(alpha, ns, x, fac, S, Wabs, M, EPS, EPS))
            extended = False
        if precision == "extended" or (precision == "auto" and rnd > need / 8 and EPS_LD < EPS):
            W_ld = wall.wall_matrix(alpha, ns, extended=True)
            S_ld, y0_ld = S.astype(np.longdouble), y0.astype(np.longdouble)
            M_ld = np.eye(2 * L, dtype=np.longdouble) - _apply_response(S_ld, W_ld)
            b_ld = S_ld @ y0_ld
            x_ld, fac = _solve_extended(M_ld, b_ld)
            W, M, b = W_ld.astype(float), M_ld.astype(float), b_ld.astype(float)
            rnd = _rounding(alpha, ns, x_ld, fac, S, Wabs, M, EPS_LD, EPS_LD)
            x_f = x_ld.astype(float)
            y = (y0_ld + W_ld @ x_ld).astype(float)
            K = float(2.0 * x_ld[L, 1] / (3.0 * np.longdouble(alpha) ** 2))
            D = float(-2.0 * x_ld[L, 0] / (3.0 * np.longdouble(alpha) ** 2))
            x, extended = x_f, True
        else:
            y = y0 + W @ x
            # F = 6 pi alpha (D - K V) with F = -4 pi B_2 / alpha  (2.45), (A.31)-(A.33)
            K = float(2.0 * x[L, 1] / (3.0 * alpha * alpha))
            D = float(-2.0 * x[L, 0] / (3.0 * alpha * alpha))
    return ModalSolution(alpha, N, K, D, rnd, extended, S, W, y0, x, y, response)


class Level(NamedTuple):
    """What the error estimate needs of a comparison truncation (the fast path's coarse one)."""

    alpha: float
    N: int
    K: float
    D: float
    rounding: float
    pressure_drops: tuple[float, float]
