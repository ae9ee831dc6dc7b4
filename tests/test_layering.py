"""The engine never imports the app, viser or plotly: not at import time, not lazily inside a
function, not at run time of any CLI command; ``aeset shot`` hands over to ``aeset-shot``."""
import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN = ("aeset.app", "app", "viser", "plotly", "kaleido", "playwright")


def _forbidden(module: str) -> bool:
    return any(module == f or module.startswith(f + ".") for f in FORBIDDEN)


def _imports(path: Path, package: str):
    """Every module a file of ``package`` names in an import statement (at any depth, so lazy imports
    too; relative ones resolved), and any string naming aeset.app passed to a call (importlib, __import__)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")[:len(package.split(".")) - node.level + 1] if node.level else []
            yield node.lineno, ".".join(base + ([node.module] if node.module else []))
        elif isinstance(node, ast.Call):  # importlib.import_module("..."), __import__("...")
            for arg in node.args:
                if isinstance(arg, ast.Constant) and isinstance(arg.value, str) and "aeset.app" in arg.value:
                    yield node.lineno, arg.value


def test_scan_finds_a_lazy_import(tmp_path):
    """The scanner itself: a lazy import inside a function, an importlib string, a relative one."""
    f = tmp_path / "m.py"
    f.write_text("def g():\n    import viser\n    from plotly import graph_objects\n"
                 "    return __import__('importlib').import_module('aeset.app.shot')\n"
                 "from ..app import serve\nfrom ..units import DEG\nfrom . import tables\n")
    found = {m for _, m in _imports(f, "aeset.engine")}  # as if it were engine/m.py
    assert found == {"viser", "plotly", "aeset.app.shot", "aeset.app", "aeset.units", "aeset.engine"}
    assert {m for m in found if _forbidden(m)} == {"viser", "plotly", "aeset.app.shot", "aeset.app"}
    assert {m for _, m in _imports(f, "aeset.engine.models")} >= {"aeset.engine.app", "aeset.engine.units"}


def test_engine_source_names_no_ui_module():
    bad = []
    files = sorted((ROOT / "engine").rglob("*.py"))
    assert len(files) > 15
    for path in files:
        package = ".".join(("aeset",) + path.relative_to(ROOT).parent.parts)
        for line, mod in _imports(path, package):
            if _forbidden(mod):
                bad.append(f"{path.relative_to(ROOT)}:{line} {mod}")
    assert bad == []


_RUN = r"""
import json, sys, tempfile
from aeset.engine.cli import main
out = tempfile.mkdtemp()
codes = [
    main(["trim", "--aircraft", "f16-sl", "--system", "reduced", "--set", "alpha=10", "--set", "beta=0",
          "--set", "omega_v=30", "--json"]),
    main(["compute", "--aircraft", "f16-sl", "--system", "reduced", "--axis", "alpha=0:20:4",
          "--axis", "beta=-5:5:3", "--set", "omega_v=0", "--quiet", "--cache", out, "-o", out + "/s.h5"]),
    main(["line", "--aircraft", "f16-sl", "--system", "reduced", "--axis", "omega_v=0:100:6",
          "--set", "alpha=10", "--set", "beta=0", "--quiet", "--no-cache", "--json"]),
    main(["info", out + "/s.h5", "--json"]),
    main(["presets"]), main(["aircraft", "--cache", out]),
    main(["trim", "--aircraft", "nope", "--system", "reduced"]),
]
mods = sorted(m for m in sys.modules if m.split(".")[0] in ("viser", "plotly", "kaleido", "playwright")
              or m.startswith("aeset.app"))
print("RESULT" + json.dumps({"codes": codes, "modules": mods}))
"""


def test_engine_runs_every_command_without_ui_modules():
    p = subprocess.run([sys.executable, "-c", _RUN], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout.split("RESULT", 1)[1])
    assert res["codes"] == [0, 0, 0, 0, 0, 0, 2]  # the last is bad input: exit 2
    assert res["modules"] == []


def test_aeset_shot_hands_over_to_aeset_shot():
    """``aeset shot`` runs the app's own console script: its parser answers (prog aeset-shot) and its
    exit code comes back (2 for a bad output name, checked before any browser starts)."""
    exe = Path(sys.executable).parent / "aeset"
    if not exe.is_file():
        pytest.skip("the aeset console script is not installed next to this interpreter")
    p = subprocess.run([str(exe), "shot", "--preset", "f16-fig6a", "-o", "view.txt"], capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 2
    assert p.stderr.strip().splitlines() == ["aeset-shot: error: -o view.txt: the output is a PNG file (name it *.png)"]
    h = subprocess.run([str(exe), "shot", "--help"], capture_output=True, text=True, timeout=120)
    assert h.returncode == 0 and h.stdout.startswith("usage: aeset-shot")
