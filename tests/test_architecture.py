"""Imports point one way: each part of the package may not import the parts FORBIDDEN names."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "pathinvariant"

#: part -> parts of pathinvariant it must not import
FORBIDDEN = {
    "car": {"paths", "control", "planning", "hybrid", "supervisor", "scenarios", "analysis",
            "viz", "cli", "commands"},
    "paths": {"control", "planning", "hybrid", "supervisor", "scenarios", "analysis", "viz",
              "cli", "commands"},
    "hybrid": {"car", "paths", "control", "planning", "supervisor", "scenarios", "analysis",
               "viz", "cli", "commands"},
    "control": {"hybrid", "supervisor", "scenarios", "viz", "cli", "commands"},
    # the planner owns its options: no scenarios (a back edge), no closed loop
    "planning": {"supervisor", "scenarios", "analysis", "pipeline", "results", "viz", "cli",
                 "commands"},
    "supervisor": {"scenarios", "analysis", "pipeline", "results", "viz", "cli", "commands"},
    # scenarios: YAML <-> config, and the assembly scenario -> closed loop
    "scenarios": {"analysis", "pipeline", "results", "viz", "cli", "commands"},
    # analysis is measurement only: it never builds or runs anything
    "analysis": {"scenarios", "planning", "pipeline", "results", "viz", "cli", "commands"},
    # pipeline: run(scenario) -> Run; Run.plot delegates to viz (imported lazily)
    "pipeline": {"cli", "commands"},
    "results": {"scenarios", "cli", "commands"},
    "viz": {"pipeline", "results", "scenarios", "sweep", "cli", "commands"},
    # sweep: many runs through the pipeline; the command line sits on top of it
    "sweep": {"cli", "commands"},
    # realtime: drive and simcar on top of the library (the CLI stays above it)
    "realtime": {"viz", "cli", "commands"},
    "formula": {"_checks", "car", "paths", "control", "planning", "hybrid", "supervisor",
                "scenarios", "analysis", "pipeline", "results", "viz", "sweep", "realtime",
                "cli", "commands"},
    "_checks": {"car", "paths", "control", "planning", "hybrid", "supervisor", "scenarios",
                "analysis", "viz", "cli", "commands"},
}


def _part(path: Path) -> str:
    rel = path.relative_to(SRC)
    return rel.parts[0].removesuffix(".py")


def _imports(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module


def _sources():
    return sorted(SRC.rglob("*.py"))


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(SRC)))
def test_imports_point_one_way(path):
    part = _part(path)
    bad = []
    for name in _imports(path):
        top = name.split(".")
        if top[0] == "matplotlib" and part != "viz":
            bad.append(name)
        if top[0] == "pathinvariant" and len(top) > 1 and top[1] in FORBIDDEN.get(part, ()):
            bad.append(name)
    assert not bad, f"{path.relative_to(SRC)} ({part}) imports {bad}"


def _python(code: str) -> str:
    """What a fresh interpreter running ``code`` prints (stripped)."""
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True).stdout.strip()


def test_import_pathinvariant_is_light():
    code = (
        "import sys, pathinvariant; "
        "[getattr(pathinvariant, n) for n in pathinvariant.__all__]; "
        "print(any(m.startswith('matplotlib') for m in sys.modules))"
    )
    assert _python(code) == "False"


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(SRC)))
def test_only_the_commands_use_realtime(path):
    part = _part(path)
    if part in ("realtime", "commands"):
        return
    bad = [name for name in _imports(path) if name.startswith("pathinvariant.realtime")]
    assert not bad, f"{path.relative_to(SRC)} ({part}) imports {bad}"


def test_sympy_only_for_formulas():
    # issue 13: a constant speed reference runs without sympy (0.3-0.5 s of imports); a
    # formula in t (paper-local-circle: eta2_ref = sin(t)) loads it
    code = (
        "import sys, pathinvariant; "
        "pathinvariant.run('local-sinusoid', duration=0.05); a = 'sympy' in sys.modules; "
        "pathinvariant.run('paper-local-circle', duration=0.05); "
        "print(a, 'sympy' in sys.modules)"
    )
    assert _python(code) == "False True"


def test_scipy_only_where_used():
    # issue 13: scipy costs ~0.2 s of imports; a run with the emulated kappa_0 in a world
    # without bounds (no free-space grid, no planning, no hold design) needs none of it;
    # the sampled-data kappa_0's design loads scipy.linalg (expm)
    code = (
        "import sys, pathinvariant; "
        "pathinvariant.run('local-sinusoid', duration=0.05, "
        "settings={'local_controller.sampled': 'emulation'}); "
        "a = sorted(m for m in sys.modules if m.startswith('scipy')); "
        "pathinvariant.run('local-sinusoid', duration=0.05); "
        "print(a, 'scipy.linalg' in sys.modules)"
    )
    assert _python(code) == "[] True"
