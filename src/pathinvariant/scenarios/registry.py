"""Built-in scenarios: every ``*.yaml`` file in ``pathinvariant/scenarios/builtin/``.

The folder is listed on each call, so a file dropped there is a built-in at once
(its name is the file name without ``.yaml``).
"""

from __future__ import annotations

import difflib
from importlib import resources
from pathlib import Path

from pathinvariant.scenarios.base import ScenarioError

__all__ = ["builtin_dir", "builtin_names", "builtin_file", "UnknownScenarioError"]


class UnknownScenarioError(ScenarioError):
    """A scenario name that is neither a built-in nor an existing file."""


def builtin_dir() -> Path:
    """The folder of the built-in scenario files."""
    return Path(str(resources.files("pathinvariant.scenarios").joinpath("builtin")))


def builtin_names() -> list[str]:
    """Names of the built-in scenarios, sorted."""
    folder = builtin_dir()
    return sorted(p.stem for p in folder.glob("*.yaml")) if folder.is_dir() else []


def builtin_file(name: str) -> Path:
    """The YAML file of built-in ``name``; did-you-mean on an unknown name."""
    names = builtin_names()
    if name in names:
        return builtin_dir() / f"{name}.yaml"
    close = difflib.get_close_matches(name, names, n=1, cutoff=0.5)
    hint = f"did you mean '{close[0]}'? " if close else ""
    raise UnknownScenarioError([
        f"scenario {name!r} is neither a built-in nor a file; {hint}"
        f"(built-ins: {', '.join(names) or 'none'}; or give the path of a YAML file)"
    ])
