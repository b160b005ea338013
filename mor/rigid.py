"""The rigid sphere's pair of truncations, vectorised over radii: the fast path behind
:func:`mor.solve` and :func:`mor.solve_many` (one kernel for both, so they agree bit for bit).

The error estimate compares a truncation ``N_c`` with a finer ``N_f``; both are solved here
at once for a batch of radii.  The wall matrix is built once, at ``N_f``: the coarse system
is its sub-block on the degrees ``2 .. 2 N_c`` (the wall's entries for degrees ``m, n`` and
the per-degree rigid response do not depend on the truncation), so the two truncations share
it.  Everything that depends only on ``N`` -- the master entries in the block layout beside
the backgrounds at unit radius, their powers of ``alpha``, the response, the map from the
degree-2 and -4 coefficients to the extra pressure drop -- is built once per ``N`` from
:mod:`mor.wall`, :mod:`mor.modal` and :mod:`harmonic`; nothing depending on ``alpha`` is
kept, so no result depends on call history.

**One LAPACK call.**  The fine system ``M x = S y0``, its adjoint ``M^T w = e_L`` (for the
rounding bound) and the coarse system -- embedded in the fine size as
``[[M_cc, 0], [0, I]]``, whose LU with partial pivoting is exactly that of ``M_cc`` -- are
solved by one batched LAPACK call for all radii (numpy's LAPACK: a scene stays scipy-free,
which keeps the start-up short).  At these sizes (``2 N <= 50``) the time is in the calls,
not in the factorisations.

**Rounding** of each fine solve is bounded to first order, as in :mod:`mor.modal`, by the
entrywise worst case ``eps (4 |S^T w|^T |W|_terms |x| + 2 |w|^T |M| |x| + |w|^T |S y0|)``
over ``|x[L]|`` (which also covers the moment table: each moment's contribution is among the
terms), with ``w = M^-T e_L`` and ``|S y0| = |M x| <= |M| |x|`` (to first order): at most
``eps (4 |S^T w|^T |W|_terms + 3 |w|^T |M|) |x|``.  A caller that needs less than this
bound solves that truncation again with :func:`mor.modal.solve_modes` (the sharper bound,
or extended precision).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from harmonic.axial import Tractions, unit_pressure_drop
from harmonic.modes import Modes
from harmonic.response import RigidSphere

from . import wall
from .modal import C_SOLVE, EPS, WORST_ENTRY, Level, ModalSolution, _rigid_operator, background


@dataclass(frozen=True)
class _Layout:
    """Alpha-independent arrays of one truncation ``N`` (degrees ``2 .. 2N``, ``n = 2N``
    unknowns ``[A; B]``), arranged so that one product with the powers of ``alpha`` gives, in
    its rows, ``[W | -y0]`` (the wall beside the backgrounds), the sixteen terms of the
    pressure drop's functional, an identity block and the magnitudes of the wall's terms; one
    product with :attr:`SI` then gives ``[M | S y0]`` (``M = I - S W``), a row of constants
    for the stacked right-hand sides, and the pressure functional (rows ``n``, ``n + 1``)."""

    N: int
    master: np.ndarray  # (3n + 18, n + 2): [W0 | -y1], pressure terms, identity, (WORST/(C+1)) |terms|
    E3: np.ndarray      # its entries' powers as indices into powers
    powers: np.ndarray  # alpha**(k - 3), k = 0 .. max power + 3
    SI: np.ndarray      # (n + 2, 2n + 18): [[-S, 0, I, 0], [0, 0, constants], [0, -1, 0]]
    JSI: np.ndarray     # (n, 2n): eps (C + 1) J [S | I], J the reciprocity of M (_reciprocity)


@functools.cache
def layout(N: int) -> _Layout:
    ns = wall.degrees(0, N)
    L = ns.size
    nmax = wall._nmax_for(int(ns.max()))
    M = wall._master(nmax)
    ix = np.ix_(ns, ns)
    e = ns[:, None] + ns[None, :]
    n = 2 * L
    W0 = np.empty((n, n))
    Wabs0 = np.empty((n, n))
    E = np.empty((n, n), dtype=np.intp)
    for key, (r, c, off) in wall.BLOCKS.items():
        sl = (slice(r * L, (r + 1) * L), slice(c * L, (c + 1) * L))
        W0[sl], Wabs0[sl], E[sl] = M[key][ix], M[key + "abs"][ix], e + off
    row_pow, col_pow = np.concatenate([ns, ns + 2]), np.concatenate([ns - 1, ns - 3])
    assert np.array_equal(row_pow[:, None] + col_pow[None, :], E)
    y1 = background(ns, 1.0)                                       # C_n ~ alpha**n, D_n ~ alpha**(n+2)
    Wy0 = np.concatenate([W0, -y1], axis=1)                         # [W | -y0] / alpha powers
    Ey = np.concatenate([E, row_pow[:, None].repeat(2, axis=1)], axis=1)
    # the pressure drop dP = hx . x[A2 A4 B2 B4] + hy . y[C2 C4 D2 D4], h = h1 / alpha + h3 alpha, y = y0 + W x:
    # the functional's row over [x | -1 -1] is sum_r h_r V[r] with V = [selectors; [W | -y0][C2 C4 D2 D4]]
    rows = [0, 1, L, L + 1]
    V0 = np.concatenate([np.eye(n + 2)[rows], Wy0[rows]])
    EV = np.concatenate([np.zeros((4, n + 2), dtype=np.intp), Ey[rows]])
    h1, h3 = _pressure_maps()
    terms = np.concatenate([h1[:, None] * V0, h3[:, None] * V0])
    Eterms = np.concatenate([EV - 1, EV + 1])
    scale = np.concatenate([(WORST_ENTRY / (C_SOLVE + 1)) * Wabs0, np.zeros((n, 2))], axis=1)
    master = np.concatenate([Wy0, terms, np.eye(n + 2), scale])
    E3 = np.concatenate([Ey, Eterms, np.zeros((n + 2, n + 2), dtype=np.intp), Ey]) + 3   # alpha**0 = 1 exactly
    powers = np.arange(-3, int(E.max()) + 4, dtype=float)          # alpha**(k - 3)
    S = _rigid_operator(N)
    J, adj = _reciprocity(N)
    SI = np.zeros((n + 2, 2 * n + 18))
    SI[:n, :n] = -S
    SI[n + 1, n : n + 16] = -BORDER                                  # the pressure functional, scaled
    SI[:n, n + 16 : 2 * n + 16] = np.eye(n)
    SI[n, n + 16 : n + 21] = (0.0, 1.0, adj[0], adj[L], BORDER)      # see _gather
    arrays = (master, E3, powers, SI, (EPS * (C_SOLVE + 1)) * (J @ np.concatenate([S, np.eye(n)], axis=1)))
    for arr in arrays:
        arr.setflags(write=False)
    return _Layout(N, *arrays)


@functools.cache
def _reciprocity(N: int) -> tuple[np.ndarray, np.ndarray]:
    """``J`` with ``J M`` symmetric for every radius, and ``J^-1 e_L``: the adjoint
    ``w = M^-T e_L`` of the rounding bound is then ``J M^-1 J^-1 e_L``, one more right-hand side
    of the fine system instead of a second factorisation.

    The reciprocal theorem: for two Stokes flows, ``R(u1, u2) = int (u1 . sigma2 n - u2 . sigma1 n) dS``
    is the same on every surface enclosing the same singularities, and vanishes between two
    regular or two decaying singular fields.  With ``P`` the form between the singular modes
    ``(A, B)`` and the regular ``(C, D)`` of one degree on ``r = alpha`` (per degree, independent
    of the radius in the scaled coefficients of :class:`harmonic.modes.Modes`): two fields
    that vanish on the tube wall give ``P W`` symmetric, two that vanish on the rigid sphere
    ``S^T P`` symmetric.  Then ``J = P S^-1`` is symmetric and ``J S W = P W`` is, so
    ``J M = J - P W`` is symmetric (tested in tests/test_many.py)."""
    ns = wall.degrees(0, N)
    n = ns.astype(float)
    # int P_{n-1}^2 dt and int sin^2 Q_n^2 dt over t = cos(theta) (the 2 pi a^2 drops out)
    norm_r, norm_t = 2.0 / (2 * n - 1), 2.0 / ((2 * n - 1) * n * (n - 1))
    eye = np.eye(4)
    unit = [Modes(ns, *(np.full(ns.size, eye[k, i]) for i in range(4))).on_sphere() for k in range(4)]
    P = np.zeros((2 * N, 2 * N))
    for i in range(2):          # A, B
        for j in range(2):      # C, D
            s, r = unit[i], unit[2 + j]
            form = (norm_r * (s.v_r * r.s_rr - r.v_r * s.s_rr) + norm_t * (s.v_t * r.s_rt - r.v_t * s.s_rt))
            P[i * N + np.arange(N), j * N + np.arange(N)] = form
    J = P @ np.linalg.inv(_rigid_operator(N))
    J = 0.5 * (J + J.T)
    e = np.zeros(2 * N)
    e[N] = 1.0
    return J, np.linalg.solve(J, e)


#: Scale of the pressure functional's border row (a power of two: exact): small enough that
#: partial pivoting does not pick it while eliminating the modal unknowns for alpha >~ 1e-12
#: (the functional grows like 1 / alpha); below, the elimination through it is still a
#: backward-stable solve of the bordered system (tests/test_many.py: to rounding at 1e-15).
BORDER = 2.0**-40


@functools.cache
def _gather(N: int, Nc: int | None) -> np.ndarray:
    """Where each entry of the stacked systems comes from in ``[M | S y0]`` (flattened; row
    ``n`` holds the constants 0, 1, ``J^-1 e_L`` at A2, B2 and :data:`BORDER`, row ``n + 1``
    the scaled pressure functional): the fine system bordered by the functional,
    ``[[M, 0], [s p, s]] [x; d] = [S y0; s c]`` (so ``d = c - p . x`` is the unit pressure
    drop), with the right-hand sides ``S y0`` and ``J^-1 e_L`` and, unless ``Nc`` is None, the
    coarse one inside the fine size, ``[[M_cc, 0, 0], [0, I, 0], [s p_c, 0, s]]`` -- the
    matrices, then the right-hand sides."""
    n = 2 * N
    w = n + 2
    zero, one, adj0, adjL, border = n * w + np.arange(5)
    i, j = np.indices((n + 1, n + 1))
    src = np.where(i < n, i, n + 1) * w + j                          # row n of the system: row n + 1 of Mb
    A0 = np.where(j < n, src, np.where(i == n, border, zero))
    rhs0 = np.full((n + 1, 3), zero)
    rhs0[:, :2] = np.where(np.arange(n + 1) < n, np.arange(n + 1), n + 1)[:, None] * w + n + np.arange(2)
    rhs0[0, 2], rhs0[N, 2] = adj0, adjL
    blocks, rhs = [A0], [rhs0]
    if Nc is not None:
        keep = np.zeros(n + 1, dtype=bool)
        keep[np.concatenate([np.arange(Nc), N + np.arange(Nc), [n]])] = True
        both = keep[:, None] & keep[None, :]
        blocks.append(np.where(both, A0, np.where(i == j, one, zero)))
        rhs.append(np.where(keep[:, None] & (np.arange(3) < 2), rhs0, zero))
    out = np.concatenate([np.stack(blocks).ravel(), np.stack(rhs).ravel()])
    out.setflags(write=False)
    return out


@functools.cache
def _pressure_maps() -> tuple[np.ndarray, np.ndarray]:
    """``dP+`` of a rigid unit problem as ``h1 . v / alpha + h3 . v alpha`` over the degree-2
    and -4 coefficients ``v = (A2, A4, B2, B4, C2, C4, D2, D4)`` -- the form of
    :func:`harmonic.axial.unit_pressure_drop` on :meth:`harmonic.modes.Modes.on_sphere` (its
    stresses scale as ``a**-3``, the weighted force integrates them with ``a**2`` and
    ``a**4``); the two maps are read off that code at ``alpha = 1`` and ``2``."""
    ns = np.array([2, 4])

    def drop(v: np.ndarray, a: float) -> float:
        t = Tractions.of(Modes(ns, v[0:2], v[2:4], v[4:6], v[6:8], a).on_sphere())
        return unit_pressure_drop(t, a)

    eye = np.eye(8)
    f1 = np.array([drop(eye[i], 1.0) for i in range(8)])
    f2 = np.array([drop(eye[i], 2.0) for i in range(8)])
    # f(a) = h1 / a + h3 a  ->  f1 = h1 + h3, f2 = h1 / 2 + 2 h3
    h3 = (f2 - f1 / 2) / 1.5
    h1 = f1 - h3
    h1.setflags(write=False)
    h3.setflags(write=False)
    return h1, h3


@dataclass
class Pair:
    """Both truncations of a batch of radii (arrays over the batch; ``[..., 0]`` coarse,
    ``[..., 1]`` fine)."""

    alpha: np.ndarray
    Nc: int
    Nf: int
    K: np.ndarray          # (B, 2)
    D: np.ndarray          # (B, 2)
    dP_P: np.ndarray       # (B, 2)
    dP_T: np.ndarray       # (B, 2)
    rounding: np.ndarray   # (B,) bound of the fine solve
    W: np.ndarray          # (B, 2Lf, 2Lf) fine wall
    y0: np.ndarray         # (B, 2Lf, 2)
    x: np.ndarray          # (B, 2Lf, 2)
    y: np.ndarray          # (B, 2Lf, 2)


CHUNK = 32  # radii per batch step: keeps the (B, 3, 2L, 2L) temporaries in cache


def _kernel(alpha: np.ndarray, Nc: int | None, Nf: int):
    """Both truncations of every radius in ``alpha`` (1-d); ``Nc=None``: the fine one alone.

    Returns ``(Wy, X, B2, dP, rounding)``: the fine wall ``W`` beside the backgrounds ``-y0``
    ``(B, n, n + 2)``, the solutions ``X[:, 0]`` (fine, and in column 2 ``M^-1 J^-1 e_L``) and
    ``X[:, 1]`` (coarse, zero outside its degrees), the force coefficients ``B_2`` and unit
    pressure drops ``(B, levels, 2)`` of the fine and coarse truncations (columns P, T), and
    the fine solve's rounding bound."""
    lay = layout(Nf)
    B, n, L = alpha.size, 2 * Nf, Nf
    k = 1 if Nc is None else 2
    m = 2 * n + 18                                                   # rows of the first product
    Py = (alpha[:, None] ** lay.powers).take(lay.E3, axis=1)        # alpha**(k - 3) at each entry
    big = np.empty((B, m + 2 * n, n + 2))
    np.multiply(lay.master, Py, out=big[:, : m + n])                 # [W | -y0]; pressure terms; I; |W|_terms
    Mb = lay.SI @ big[:, :m]                                         # [M | S y0]; constants; -pressure functional
    systems = Mb.reshape(B, -1).take(_gather(Nf, Nc), axis=1)
    nb = n + 1                                                       # bordered by the pressure functional
    A = systems[:, : k * nb * nb].reshape(B, k, nb, nb)
    rhs = systems[:, k * nb * nb :].reshape(B, k, nb, 3)
    if B == 1:   # a singular system gives NaN (refused by the caller) and numpy's warning
        X = _batched_solve(A, rhs)
    else:        # a singular radius gives NaN (refused by the caller), not a warning for the batch
        with np.errstate(invalid="ignore"):
            X = _batched_solve(A, rhs)
    # rounding of the fine solve (worst case, first order; module docstring), w = J M^-1 J^-1 e_L
    v = np.abs(X[:, 0, :n, 2] @ lay.JSI)                             # eps (C + 1) [|S^T w|, |w|]
    np.abs(Mb[:, :n], out=big[:, m + n :])
    R = v[:, None, :] @ big[:, m:, :n]                               # (WORST/(C+1)) |S^T w|^T |W|_terms + |w|^T |M|
    ax = np.abs(X[:, 0, :n, :2])
    q = (R @ ax)[:, 0] / ax[:, L]
    rounding = np.maximum(q[:, 0], q[:, 1])
    # force coefficients B_2 and the unit pressure drops d (the border's unknown), fine and coarse
    return big[:, :n], X, X[:, :, L, :2], X[:, :, n, :2], rounding


def _batched_solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``A[..., :, :] x = b[..., :, :]`` for a stack: numpy's LAPACK gufunc behind
    :func:`numpy.linalg.solve` called directly (the wrapper's checks cost as much as the
    factorisations at these sizes; the inputs here are built float64 stacks)."""
    return _GUFUNC(A, b, signature="dd->d")


try:  # the gufunc numpy.linalg.solve wraps (numpy >= 1.8, unchanged in 2.x)
    from numpy.linalg import _umath_linalg

    _GUFUNC = _umath_linalg.solve
except (ImportError, AttributeError):  # pragma: no cover - a numpy without it: the public wrapper
    def _GUFUNC(A, b, signature=None):
        return np.linalg.solve(A, b)


def _forces(alpha: np.ndarray, B2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """K, D (2.45) from the force coefficients ``B_2`` of T and P: ``F = -4 pi B_2 / alpha``
    (A.31)-(A.33) with ``F = 6 pi alpha (D - K V)``."""
    f = 2.0 / (3.0 * alpha * alpha)
    return f[:, None] * B2[..., 1], -f[:, None] * B2[..., 0]


def pair(alpha: np.ndarray, Nc: int, Nf: int, keep: bool = True) -> Pair:
    """Solve the truncations ``Nc < Nf`` of the rigid sphere for every radius in ``alpha``
    (``keep=False``: drop the fine wall and coefficients, which only lazy diagnostics need)."""
    alpha = np.asarray(alpha, dtype=float).reshape(-1)
    if alpha.size > CHUNK:
        parts = [pair(alpha[i : i + CHUNK], Nc, Nf, keep) for i in range(0, alpha.size, CHUNK)]
        big = ("W", "y0", "x", "y") if keep else ()
        return Pair(alpha, Nc, Nf, *(np.concatenate([getattr(p, k) for p in parts]) for k in
                                     ("K", "D", "dP_P", "dP_T", "rounding")),
                    *((np.concatenate([getattr(p, k) for p in parts]) if k in big else None)
                      for k in ("W", "y0", "x", "y")))
    n = 2 * Nf
    Wy, X, B2, dP, rounding = _kernel(alpha, Nc, Nf)
    K, D = _forces(alpha, B2[:, ::-1])                               # columns: coarse, fine
    dP = dP[:, ::-1]
    big = (None,) * 4
    if keep:
        W, y0, x = Wy[:, :, :n], -Wy[:, :, n:], X[:, 0, :n, :2]
        big = (W, y0, x, y0 + W @ x)
    return Pair(alpha, Nc, Nf, K, D, dP[..., 0], dP[..., 1], rounding, *big)


def levels(alpha: float, Nc: int | None, Nf: int) -> dict:
    """The truncations ``Nc`` (if given) and ``Nf`` of one radius as the refinement driver's
    levels: the coarse one as a :class:`mor.modal.Level`, the fine one as a full
    :class:`mor.modal.ModalSolution` (same kernel as :func:`pair`)."""
    a = np.array([alpha], dtype=float)
    Wy, X, B2, dP, rounding = _kernel(a, Nc, Nf)
    f = 2.0 / (3.0 * alpha * alpha)
    b2, dp, rnd = B2[0].tolist(), dP[0].tolist(), float(rounding[0])
    n = 2 * Nf
    W, y0, x = Wy[0, :, :n], -Wy[0, :, n:], X[0, 0, :n, :2]
    fine = ModalSolution(alpha, Nf, f * b2[0][1], -f * b2[0][0], rnd, False, _rigid_operator(Nf), W, y0, x,
                         None, _RIGID)
    fine.__dict__["pressure_drops"] = tuple(dp[0])                  # cached_property, known
    out = {Nf: fine}
    if Nc is not None:
        out[Nc] = Level(alpha, Nc, f * b2[1][1], -f * b2[1][0], rnd, tuple(dp[1]))
    return out


_RIGID = RigidSphere()
