"""The README's Python examples run as written (a newcomer copies them)."""

import math
import re
import warnings
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_python_blocks_run():
    blocks = re.findall(r"```python\n(.*?)\n```", README.read_text(), flags=re.S)
    assert blocks
    namespace: dict = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # the example shows the validity warning on purpose
        for code in blocks:
            exec(compile(code, str(README), "exec"), namespace)  # noqa: S102
    s = namespace["s"]
    # the numbers the README prints are the solver's, to the digits shown
    printed = re.search(r"print\(s\.K, s\.D, s\.V, s\.dP_extra\)\s*#\s*([-\d., ]+)", README.read_text())
    assert printed, "the README's first example shows its output"
    for text, value in zip(printed.group(1).split(","), (s.K, s.D, s.V, s.dP_extra)):
        text = text.strip()
        digits = len(text.replace(".", "").replace("-", "").lstrip("0"))
        assert abs(value - float(text)) <= 0.5 * 10 ** (math.floor(math.log10(abs(value))) - digits + 1), text
    # and the seed's Fig 2.9 value at alpha = 0.6, f = -39.3: V = 0.493 (n <= 6 truncation, ~0.3 %)
    assert abs(s.V - 0.493) < 5e-3


def _json_key_rows():
    """The README's JSON-key table: (flags, added, removed) per row; the first row is the base."""
    text = README.read_text()
    table = text[text.index("### JSON keys"):]
    table = table[table.index("| flags | keys |"):]
    rows = []
    for line in table.splitlines()[2:]:
        if not line.startswith("|"):
            break
        flags, keys = (c.strip() for c in line.strip("|").split("|"))
        flags = "" if flags == "(none)" else flags.strip("`")
        added, removed = set(), set()
        for part in keys.split(";"):
            part = part.strip()
            sign, names = (part[0], part[1:]) if part[0] in "+−" else ("=", part)
            names = {n.strip() for n in names.strip().strip("`").split(",")}
            (removed if sign == "−" else added).update(names)
        rows.append((flags, added, removed))
    return rows


def test_readme_json_keys_are_the_programs(tmp_path, capsys):
    """Every row of the README's JSON-key table run as written: the keys the program prints are
    exactly the base row's, plus the row's additions, minus its removals."""
    import json
    import shlex

    import numpy as np
    from clirun import cli

    t = np.linspace(0.0, np.pi, 12)                  # the egg of the README's Python example
    r = 0.5 + 0.06 * np.cos(t)
    np.savetxt(tmp_path / "egg.txt", np.c_[r * np.sin(t), r * np.cos(t)])
    rows = _json_key_rows()
    assert rows and rows[0][0] == "" and not rows[0][2]
    base = rows[0][1]
    for flags, added, removed in rows:
        argv = shlex.split(flags.replace("egg.txt", str(tmp_path / "egg.txt")))
        if "--alpha" not in argv and "--curve" not in argv:
            argv = ["--alpha", "0.6", *argv]
        rc, out, err = cli(capsys, "solve", *argv, "--json")
        assert rc == 0, (flags, err)
        keys = set(json.loads(out))
        expected = base if not flags else (base - removed) | added
        assert keys == expected, (flags, sorted(keys - expected), sorted(expected - keys))
