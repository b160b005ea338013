"""TOML scene files (``compare.scenefile``): a scene is a command line and back.

Numbers are never hard-coded: ``tubeflow solve SCENE.toml`` is compared with the same scene
given as flags and with the Python API (``mor.solve``); the round trips compare the parser's
own namespaces and :class:`harmonic.scene.Scene` objects.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from clirun import cli
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import harmonic.elastic
import harmonic.poroelastic
import mor
import mor.fields
import mor.fourier
import mor.solver
from compare import options
from compare.argv import argv_to_scene, from_namespace, scene_to_argv, solve_parser
from compare.cli import scene_from_args
from compare.options import scene_mapping, to_scene
from compare.scenefile import SceneFileError, load_scene, parse_scene, to_toml
from harmonic.scene import OUTPUTS, Scene

REL = 1e-12




def write(tmp_path, text: str, name: str = "scene.toml") -> str:
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def parse(argv):
    return solve_parser().parse_args(list(argv))


SCENES = [
    {"alpha": 0.6},
    {"alpha": 0.6, "force": -39.3, "tol": 1e-8, "outputs": ("V",)},
    {"alpha": 0.45, "velocity": -0.25, "outputs": ()},
    {"alpha": 0.5, "force": -1e-05, "samples": ((0.0, 0.0), (0.5, -0.3), (1.5, -0.25)), "traction": True},
    {"alpha": 0.6, "alpha0": 0.4, "darcy": 1e-3, "slip": math.inf, "poisson": 0.5,
     "outputs": ("K", "D", "V", "cell_pressure"), "samples": ((0.0, 0.0),)},
    {"alpha": 0.7, "eps": 0.1, "critical_force": True, "first_order": True, "residuals": True,
     "no_reflections": True, "allow_unconverged": True, "json": True},
    {"method": "unbounded", "alpha": 0.5, "beta": -0.25, "darcy": 1e-3, "slip": 2.0, "outputs": ("V",)},
    {"method": "unbounded", "flow": "shear", "alpha0": 0.2, "darcy": 1e-2, "samples": ((0.7853981633974483, 0.0),)},
]


# =========================================================================== round trips
@pytest.mark.parametrize("scene", SCENES)
def test_scene_to_argv_and_back(scene):
    argv = scene_to_argv(scene)
    ns = parse(argv)
    back = from_namespace(ns)
    # the defaults of the flags are dropped, every other value survives exactly
    defaults = {o.scene_key: o.default for o in options.OPTIONS.values()}
    assert back == {k: v for k, v in scene.items() if v != defaults[k]}
    assert scene_to_argv(back) == argv
    assert vars(parse(scene_to_argv(back))) == vars(ns)


@pytest.mark.parametrize("scene", SCENES)
def test_toml_text_round_trip(scene):
    text = to_toml(scene)
    assert parse_scene(text) == scene
    assert argv_to_scene(scene_to_argv(parse_scene(text))) == from_namespace(parse(scene_to_argv(scene)))


@pytest.mark.parametrize("scene", SCENES)
def test_scene_mapping_to_scene_object_and_back(scene):
    """mapping -> flags -> Scene -> flags -> Scene: the same Scene (the flags of a Scene name
    its outputs explicitly, so compare Scenes, not mappings)."""
    s = scene_from_args(parse(scene_to_argv(scene)))
    assert scene_from_args(parse(scene_to_argv(s))) == s


@pytest.mark.parametrize("scene", SCENES)
def test_mapping_to_scene_without_the_parser_equals_parsing(scene):
    """The sweeps turn each point's mapping into a Scene without a parser; it must equal parsing the flags."""
    assert to_scene(scene) == scene_from_args(parse(scene_to_argv(scene)))


finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, allow_infinity=False)


@st.composite
def scenes(draw):
    alpha = draw(st.floats(min_value=0.01, max_value=0.99))
    kw = {"alpha": alpha, "tol": draw(st.sampled_from([1e-6, 1e-8, 1e-10]))}
    kw["outputs"] = tuple(draw(st.lists(st.sampled_from(
        ["K", "D", "V", "dP_extra", "reflections", "residuals", "traction", "deformation"]), unique=True)))
    if draw(st.booleans()):
        kw.update(darcy=draw(st.floats(min_value=0, max_value=1)),
                  alpha0=draw(st.floats(min_value=0, max_value=alpha * 0.99)),
                  slip=draw(st.one_of(st.just(math.inf), st.floats(min_value=0, max_value=1e3))),
                  poisson=draw(st.floats(min_value=0, max_value=0.5)))
    elif draw(st.booleans()):
        kw["velocity"] = draw(finite)
    else:
        kw["force"] = draw(finite)
    th = draw(st.lists(st.floats(min_value=0.0, max_value=math.pi), max_size=3))   # polar angles
    kw["samples"] = tuple(th)
    kw["sample_phi"] = tuple(draw(st.lists(finite, min_size=len(th), max_size=len(th))))
    if draw(st.booleans()):
        kw["eps"] = draw(st.floats(min_value=0, max_value=10))
    return Scene(**kw)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
def test_scene_object_round_trip(scene):
    """Scene -> command line -> Scene is the identity (every field, exactly)."""
    argv = scene_to_argv(scene)
    assert all(isinstance(t, str) for t in argv)
    assert scene_from_args(parse(argv)) == scene
    assert to_scene(scene_mapping(scene)) == scene
    assert scene_from_args(parse(scene_to_argv(parse_scene(to_toml(scene))))) == scene


def test_file_equals_flags_equals_api(tmp_path, capsys):
    path = write(tmp_path, 'alpha = 0.6\nforce = -39.3\ntol = 1e-9\noutputs = ["K", "D", "V"]\n'
                           'samples = [0.0, [1.2, 0.0]]\n')
    rc, out, err = cli(capsys, "solve", path, "--json")
    assert rc == 0 and err == ""
    res = json.loads(out)
    rc2, out2, _ = cli(capsys, "solve", *scene_to_argv(load_scene(path)), "--json")
    res2 = json.loads(out2)
    for t in ("elapsed_s", "startup_s"):   # timings
        res.pop(t), res2.pop(t)
    assert res == res2
    ref = mor.solve(0.6, -39.3, tol=1e-9)
    for k in ("K", "D", "V", "dP_extra"):
        assert res[k] == pytest.approx(getattr(ref, k), rel=REL)
    np.testing.assert_allclose([s["u_r"] for s in res["samples"]], ref.surface_displacement([0.0, 1.2]), rtol=REL)
    assert res["reflections"] is None          # not among the outputs: not computed


def test_flags_override_the_file(tmp_path, capsys):
    path = write(tmp_path, 'alpha = 0.6\nalpha0 = 0.4\ndarcy = 1e-3\nslip = 1.0\noutputs = ["V"]\n'
                           'samples = [0.3]\n')
    rc, out, _ = cli(capsys, "solve", path, "--darcy", "1e-2", "--sample", "0.7", "--json")
    assert rc == 0
    res = json.loads(out)
    ref = mor.solve(0.6, alpha0=0.4, darcy=1e-2, slip=1.0)
    assert res["darcy"] == 1e-2 and res["V"] == pytest.approx(ref.V, rel=REL)
    assert [s["theta"] for s in res["samples"]] == [0.7]      # replaced, not appended
    # the flag may come before the file too
    rc, out2, _ = cli(capsys, "solve", "--darcy", "1e-2", path, "--json")
    assert json.loads(out2)["V"] == res["V"]


def test_velocity_flag_replaces_the_files_force(tmp_path, capsys):
    path = write(tmp_path, "alpha = 0.5\nforce = -20.0\n")
    rc, out, err = cli(capsys, "solve", path, "--velocity", "0.3", "--json")
    assert rc == 0, err
    res = json.loads(out)
    assert res["V"] == pytest.approx(0.3, rel=1e-12)
    assert res["force"] == pytest.approx(mor.solve(0.5, velocity=0.3).force, rel=REL)


def test_hyphenated_keys_and_aliases(tmp_path):
    a = load_scene(write(tmp_path, "alpha = 0.6\ncritical-force = true\nsample = 0.5\n"))
    assert a == {"alpha": 0.6, "critical_force": True, "samples": ((0.5, 0.0),)}
    assert "--critical-force" in scene_to_argv(a)


def test_outputs_flag_replaces_the_defaults(capsys):
    rc, out, _ = cli(capsys, "solve", "--alpha", "0.5", "--outputs", "K,V", "--eps", "0.1", "--traction",
                     "--json")
    res = json.loads(out)
    assert rc == 0 and "validity" not in res and res["reflections"] is None
    s = scene_from_args(parse(["--alpha", "0.5", "--outputs", "K,V", "--traction"]))
    assert s.outputs == ("K", "V", "traction")
    # without --outputs the historical behaviour: defaults + flags, --eps adds validity
    s = scene_from_args(parse(["--alpha", "0.5", "--eps", "0.1"]))
    assert "validity" in s.outputs and "reflections" in s.outputs


# =========================================================================== model only what a scene requires
def _forbid(monkeypatch):
    """Make the solid solvers and every field evaluation raise; return the call log."""
    calls: list[str] = []

    def trap(name, real):
        def f(*args, **kwargs):
            calls.append(name)
            return real(*args, **kwargs)
        return f

    for mod, name in ((harmonic.elastic, "solve_elastic"), (mor.result, "solve_elastic"),
                      (harmonic.poroelastic, "solve_coating"), (mor.result, "solve_coating")):
        monkeypatch.setattr(mod, name, trap(f"{mod.__name__}.{name}", getattr(mod, name)))
    for mod in (mor.fields, mor.fourier):
        for name, obj in list(vars(mod).items()):
            if callable(obj) and getattr(obj, "__module__", None) == mod.__name__:
                monkeypatch.setattr(mod, name, trap(f"{mod.__name__}.{name}", obj))
    return calls


@pytest.mark.parametrize("text", [
    'alpha = 0.6\nforce = 5.0\noutputs = ["V"]\n',
    'alpha = 0.6\nalpha0 = 0.4\ndarcy = 1e-3\nslip = 2.0\noutputs = ["V"]\n',
])
def test_velocity_only_scene_runs_no_solid_and_no_field(tmp_path, capsys, monkeypatch, text):
    calls = _forbid(monkeypatch)
    rc, out, err = cli(capsys, "solve", write(tmp_path, text), "--json")
    assert rc == 0, err
    assert calls == []
    scene = load_scene(write(tmp_path, text))
    kw = {k: scene[k] for k in ("alpha0", "darcy", "slip") if k in scene}
    ref = mor.solver.solve(0.6, scene.get("force", 0.0), **kw)
    assert json.loads(out)["V"] == pytest.approx(ref.V, rel=REL)


def test_the_spies_do_see_solid_and_field_work(tmp_path, capsys, monkeypatch):
    """Control: the same spies record the solid solver when a scene asks for deformation, and
    the field evaluation when the wall residual is requested."""
    calls = _forbid(monkeypatch)
    rc, _, err = cli(capsys, "solve", write(tmp_path, 'alpha = 0.6\nsamples = [0.0]\noutputs = ["V"]\n'))
    assert rc == 0, err
    assert "mor.result.solve_elastic" in calls
    calls.clear()
    rc, _, err = cli(capsys, "solve", write(tmp_path, 'alpha = 0.6\nalpha0 = 0.3\ndarcy = 0.01\nsamples = [0.0]\n'))
    assert rc == 0, err
    assert "mor.result.solve_coating" in calls
    calls.clear()
    rc, _, err = cli(capsys, "solve", write(tmp_path, 'alpha = 0.6\noutputs = ["residuals"]\n'))
    assert rc == 0, err
    assert "mor.fields.disturbance" in calls


# =========================================================================== bad input
@pytest.mark.parametrize(("text", "needle"), [
    ("alpha = 0.6\nforce = \n", "malformed TOML"),
    ("alpha = [0.6\n", "malformed TOML"),
    ("alpha = 0.6\nalpha = 0.7\n", "malformed TOML"),
    ("alpah = 0.6\n", "did you mean 'alpha'?"),
    ("alpha = 0.6\ndracy = 1e-3\n", "did you mean 'darcy'?"),
    ("alpha = 0.6\ncritical_forse = true\n", "did you mean 'critical_force'?"),
    ("alpha = 0.6\noutput = ['K']\n", "did you mean 'outputs'?"),
    ("alpha = 0.6\nzzz = 1\n", "valid keys: "),
    ('alpha = "big"\n', "alpha must be a number"),
    ("alpha = 0.6\ntraction = 1\n", "traction is a flag"),
    ("alpha = 0.6\nsamples = ['front']\n", "samples"),
    ("alpha = 0.6\noutputs = 3\n", "outputs must be a list"),
    ("alpha = 0.6\nmethod = 'MOR'\n", "method must be one of"),
    ("alpha = 0.6\n[coating]\ndarcy = 1e-3\n", "[coating] tables are not scene keys"),
    ("alpha = 0.6\nforce = 1.0\nvelocity = 0.5\n", "either force or velocity"),
    ("alpha = 1.5\n", "alpha must lie in (0, 1)"),
    ("alpha = 0.6\noutputs = ['K', 'stress']\n", "'stress'"),
    ("alpha = 0.6\nslip = 1.0\n", "slip needs darcy"),
    ("force = 1.0\n", "alpha (particle radius / tube radius, in (0, 1)) is required"),
])
def test_bad_scene_files_one_line_exit_2(tmp_path, capsys, text, needle):
    path = write(tmp_path, text)
    rc, out, err = cli(capsys, "solve", path, "--json")
    assert rc == 2
    assert out == ""
    assert err.count("\n") == 1 and needle in err, err


def test_missing_and_directory_scene_files(tmp_path, capsys):
    rc, out, err = cli(capsys, "solve", str(tmp_path / "nope.toml"))
    assert (rc, out) == (2, "") and "no such scene file" in err and err.count("\n") == 1
    rc, out, err = cli(capsys, "solve", str(tmp_path))
    assert (rc, out) == (2, "") and "directory" in err


def test_scene_errors_are_parameter_errors(tmp_path):
    with pytest.raises(SceneFileError) as info:
        parse_scene("alpah = 1", "x.toml")
    assert isinstance(info.value, ValueError)
    assert str(info.value).startswith("x.toml: unknown key 'alpah'")


def test_every_solve_flag_is_a_scene_key():
    keys = {o.scene_key for o in options.OPTIONS.values()}
    flags = [a for a in solve_parser()._actions if a.option_strings and a.dest != "help"]
    assert {options.KEYS.get(a.dest, a.dest) for a in flags} == keys    # the parser is the option table
    for o in OUTPUTS:                       # and every output can be requested from a file
        assert parse_scene(f'alpha = 0.5\noutputs = ["{o}"]')["outputs"] == (o,)
