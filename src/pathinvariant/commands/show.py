"""``pathinvariant show BUILTIN``: a built-in scenario as commented YAML to start from.

Every section and field with its value (defaults included) and, as a comment, its
meaning and unit, taken from the schema. Save it (``pathinvariant show paper-sinusoid >
mine.yaml``), edit it, run it.
"""

from __future__ import annotations

import argparse

__all__ = ["add_parser", "execute", "commented_yaml"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "show", help="print a built-in scenario as commented YAML",
        description="Print a built-in scenario (or a YAML file) with every field, its "
                    "value and its meaning, as YAML to start a scenario from.")
    parser.add_argument("scenario", metavar="SCENARIO", help="built-in name or YAML file")
    return parser


def execute(args: argparse.Namespace) -> int:
    from pathinvariant.commands._common import Console
    from pathinvariant.scenarios import ScenarioError
    from pathinvariant.scenarios.overrides import as_scenario

    try:
        scenario = as_scenario(args.scenario)
    except ScenarioError as exc:
        Console("show", args).errors(exc.problems)
        return 2
    print(commented_yaml(scenario), end="")
    return 0


def _doc(model) -> str:
    """First line of a section's docstring, without its ``name``: prefix."""
    line = (type(model).__doc__ or "").strip().splitlines()[0]
    return line.split(": ", 1)[1] if line.startswith("``") and ": " in line else line


def _scalar(value) -> str:
    import yaml

    return yaml.safe_dump(value, default_flow_style=True, width=10_000).strip() \
        .removesuffix("...").strip()


def _emit(lines: list, key: str, value, model, indent: str) -> None:
    """One field: a nested section as a block, anything else on one line, each with the
    description of the field (from the schema) as a comment."""
    from pydantic import BaseModel

    field = type(model).model_fields.get(key) if isinstance(model, BaseModel) else None
    note = (field.description or "") if field is not None else ""
    child = getattr(model, key, None)
    if isinstance(child, BaseModel) and isinstance(value, dict):
        lines.append(f"{indent}{key}:  # {note or _doc(child)}")
        for k, v in value.items():
            _emit(lines, k, v, child, indent + "  ")
    elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        lines.append(f"{indent}{key}:" + (f"  # {note}" if note else ""))
        for item in value:
            lines.append(f"{indent}  - {_scalar(item)}")
    else:
        lines.append(f"{indent}{key}: {_scalar(value)}" + (f"  # {note}" if note else ""))


def commented_yaml(scenario) -> str:
    """The resolved scenario as YAML, one field a line with its description as a
    comment; reading it back gives the same scenario."""
    from pathinvariant import __version__

    lines = [f"# {scenario.name}: {scenario.description}".rstrip(": "),
             f"# pathinvariant {__version__}; units SI, angles in radians (a <name>_deg "
             "variant takes degrees)",
             "# every field is shown with its value: delete what you keep at its default"]
    for key, value in scenario.resolved_dict().items():
        _emit(lines, key, value, scenario, "")
    return "\n".join(lines) + "\n"
