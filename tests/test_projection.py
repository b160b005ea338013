"""Projections (A.7)-(A.10) of an exactly representable field, and the README/CI contract."""

import re
from pathlib import Path

import numpy as np
import pytest

from harmonic.legendre import gauss_nodes, project_legendre, project_polar

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("alpha", [0.2, 0.6, 0.95])
def test_poiseuille_projects_exactly_onto_degrees_2_and_4(alpha):
    """(1 - rho^2) e_z on r = alpha, projected with (A.9)-(A.10) onto degrees 2..12, gives
    exactly psi = r^2 G_2 - (2/5) r^4 G_2 + (2/5) r^4 G_4 (docs/conventions.md) and nothing else.

    The expected series follow by hand from the stream function (not from the library):
    v_r = f P_{n-1} / r^2 and v_theta = -f' sin(theta) Q_n / r with
    f_2 = r^2 - (2/5) r^4, f_4 = (2/5) r^4.
    """
    t, w = gauss_nodes(16)
    th = np.arccos(t)
    rho = alpha * np.sin(th)
    uz = 1 - rho**2
    vr = uz * np.cos(th)            # e_z = cos(th) e_r - sin(th) e_theta
    vt = -uz * np.sin(th)
    ns = np.arange(2, 13)
    b = project_legendre(vr, ns, t, w)
    a = project_polar(vt, ns, t, w)
    a2 = alpha**2
    expect_b = np.zeros(ns.size)
    expect_a = np.zeros(ns.size)
    expect_b[0] = (a2 - 0.4 * a2**2) / a2          # n = 2: f / r^2
    expect_b[2] = 0.4 * a2**2 / a2                 # n = 4
    expect_a[0] = -(2 * alpha - 1.6 * alpha**3) / alpha   # -f'/r, n = 2
    expect_a[2] = -(1.6 * alpha**3) / alpha               # n = 4
    # exact to 1e-14 relative to the field (the (2n-1)/2 weights amplify rounding ~ n)
    scale = max(np.abs(expect_a).max(), np.abs(expect_b).max())
    np.testing.assert_allclose(b, expect_b, rtol=0, atol=1e-14 * scale)
    np.testing.assert_allclose(a, expect_a, rtol=0, atol=1e-14 * scale)


def test_ci_runs_the_readme_commands():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    blocks = re.findall(r"```bash\n(.*?)\n```", readme, flags=re.S)
    assert len(blocks) >= 2
    test_cmd = next(b for b in blocks if "pytest" in b).strip()
    assert test_cmd in ci
    main_cmd = next(b for b in blocks if "compare" in b).strip()
    assert "python -m compare" in main_cmd and "pip install ." in main_cmd
