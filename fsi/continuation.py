"""Ramp-and-retry continuation in eps (the seed's strategy, automatic step control).

The solver supplies ``attempt(eps)``: start from its own prediction for ``eps`` (e.g. the
secant through its last two converged states), iterate, and either return its converged
state or restore the last converged one and raise :class:`StepFailure` naming the cause.
:func:`ramp` grows the step after an easy convergence, halves it after a failure, and gives
up -- with :class:`~harmonic.exceptions.ContinuationError` carrying the last converged result
-- once the step falls below ``min_step``.  Both fsi routes use it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from harmonic import validate
from harmonic.exceptions import ContinuationError

CAUSES = ("newton", "inversion", "contact", "nonfinite")


class StepFailure(Exception):
    """One continuation step did not converge; ``cause`` is one of :data:`CAUSES`."""

    def __init__(self, cause: str, detail: str = "", iterations: int = 0, residuals: list | None = None):
        super().__init__(f"{cause}: {detail}" if detail else cause)
        self.cause = cause
        self.detail = detail
        self.iterations = iterations
        self.residuals = list(residuals or [])


@dataclass
class Step:
    """One attempted step of the ramp."""

    eps: float
    accepted: bool
    iterations: int
    residuals: list[float] = field(default_factory=list)
    seconds: float = 0.0
    cause: str | None = None


@dataclass(frozen=True)
class Ramp:
    """Step control of :func:`ramp` (one small parameters object).

    first_step : initial increment (default: the whole way, capped by ``max_step``)
    min_step, max_step : bounds on the increment
    grow : factor after a step that took at most ``easy`` iterations
    shrink : factor after a failed step
    """

    first_step: float | None = None
    min_step: float = 1e-3
    max_step: float = 0.25
    grow: float = 1.6
    shrink: float = 0.5
    easy: int = 4


def ramp(attempt: Callable[[float], tuple[Any, int, list[float]]], target: float, *, start: float = 0.0,
         start_state: Any = None, control: Ramp = Ramp(),
         finish: Callable[[Any, float], Any] | None = None) -> tuple[Any, list[Step]]:
    """Continue from ``start`` (already converged, ``start_state``) to ``target``.

    Parameters
    ----------
    attempt : callable
        ``attempt(eps) -> (state, iterations, residuals)``; raises :class:`StepFailure`.
    target : float
        The parameter value wanted.
    start, start_state :
        A converged point to start from.
    control : Ramp
        Step control.
    finish : callable, optional
        ``finish(state, eps)`` turns a converged state into the result stored on the error
        (``last_converged``) when the ramp stops early; default: the state itself.

    Returns
    -------
    (state, history)
        The converged state at ``target`` and the list of attempted steps.

    Raises
    ------
    ContinuationError
        When the step falls below ``control.min_step`` (cause and last eps reached named).
    """
    target = validate.real("target", target)
    step = min(control.first_step or abs(target - start), control.max_step)
    step = max(step, control.min_step)
    sign = 1.0 if target >= start else -1.0
    eps, state, history = start, start_state, []
    while eps != target:
        step = min(step, abs(target - eps))
        trial = eps + sign * step
        if abs(target - trial) < control.min_step:
            trial = target
        t0 = time.perf_counter()
        try:
            new, its, res = attempt(trial)
        except StepFailure as fail:
            history.append(Step(trial, False, fail.iterations, fail.residuals, time.perf_counter() - t0, fail.cause))
            step *= control.shrink
            if step < control.min_step:
                last = finish(state, eps) if (finish is not None and state is not None) else state
                raise ContinuationError(
                    f"continuation in eps stopped at eps={eps:.6g} (target {target:.6g}): {fail} "
                    f"at eps={trial:.6g} with the step below {control.min_step:g}",
                    fail.cause, eps, last, history) from None
            continue
        history.append(Step(trial, True, its, res, time.perf_counter() - t0))
        if its <= control.easy:
            step = min(step * control.grow, control.max_step)
        eps, state = trial, new
    return state, history
