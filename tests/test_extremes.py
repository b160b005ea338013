"""Stability at the extremes (issue: compare harness, item 4) and the speed-accuracy fronts."""

import math

import pytest

from compare import stability, tradeoff


def _assert_clean(recs):
    s = stability.summary(recs)
    for method in ("mor", "bie", "unbounded"):
        assert s[method]["bugs"] == [], s[method]["bugs"]
    assert s["nonfinite"] == []
    assert s["disagree"] == [], s["disagree"][:3]
    assert s["limits"] == [], s["limits"][:3]
    assert s["solid_errors"] == []
    # every result outside the physical bounds (K > 0, D > 0, 0 <= V <= 1) came flagged valid=false
    assert s["unflagged"] == [], s["unflagged"][:3]
    return s


def test_quick_matrix_is_clean():
    recs = stability.run_matrix(quick=True)
    s = _assert_clean(recs)
    assert s["mor"]["ok"] == s["mor"]["runs"]


def test_extreme_rigid_radii_agree_and_approach_limits():
    recs = stability.rigid_records((1e-3, 0.995), (-1e3, 1e3))
    _assert_clean(recs)
    assert all(r["mor"] == "ok" and r["bie"] == "ok" for r in recs)
    assert all("limit" in r for r in recs)


def test_extreme_coatings_thin_and_transparent():
    recs = stability.coated_records((0.9,), (0.999,), (1e-10, 0.1), (0.0, math.inf), (0.0, 0.5))
    _assert_clean(recs)


def test_nearly_transparent_particle_is_a_clear_error_for_bie():
    import bie
    from harmonic.exceptions import ConvergenceError

    with pytest.raises(ConvergenceError, match="nearly transparent"):
        bie.solve(1e-3, darcy=0.1, slip=math.inf, tol=1e-8)


@pytest.mark.slow
def test_full_matrix_is_clean():
    """The whole matrix of the issue (~90 s of CPU, over half of it bie's coated solves at
    alpha >= 0.99): every combination finite and agreeing, or a clear error naming the regime."""
    recs = stability.run_matrix(quick=False)
    s = _assert_clean(recs)
    for method in ("mor", "unbounded"):
        assert s[method]["ok"] == s[method]["runs"]


def test_pareto_front_and_cheapest():
    pts = [{"error": 1e-3, "time_s": 1.0}, {"error": 1e-6, "time_s": 2.0}, {"error": 1e-6, "time_s": 3.0},
           {"error": 1e-2, "time_s": 0.5}, {"error": 1e-3, "time_s": 1.5}]
    tradeoff.pareto(pts)
    assert [p["pareto"] for p in pts] == [True, True, False, True, False]
    best = tradeoff.cheapest({"a": pts[:3], "b": pts[3:]}, 1e-3)
    assert best[0] == "a" and best[1]["time_s"] == 1.0
    assert tradeoff.cheapest({"a": pts}, 1e-9) is None
