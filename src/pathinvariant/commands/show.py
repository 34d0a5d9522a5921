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


def _descriptions(model) -> dict:
    return {name: (field.description or "") for name, field in type(model).model_fields.items()}


def commented_yaml(scenario) -> str:
    """The resolved scenario as YAML, one field a line with its description as a
    comment; reading it back gives the same scenario."""
    import yaml
    from pydantic import BaseModel

    from pathinvariant import __version__

    def scalar(value) -> str:
        return yaml.safe_dump(value, default_flow_style=True, width=10_000).strip() \
            .removesuffix("...").strip()

    data = scenario.resolved_dict()
    lines = [f"# {scenario.name}: {scenario.description}".rstrip(": "),
             f"# pathinvariant {__version__}; units SI, angles in radians",
             "# (every field is shown with its value; delete what you do not change)"]
    for name, value in data.items():
        section = getattr(scenario, name)
        if isinstance(section, BaseModel) and isinstance(value, dict):
            doc = (type(section).__doc__ or "").strip().splitlines()[0]
            lines.append(f"{name}:  # {doc}")
            notes = _descriptions(section)
            for key, item in value.items():
                note = notes.get(key, "")
                lines.append(f"  {key}: {scalar(item)}" + (f"  # {note}" if note else ""))
        else:
            lines.append(f"{name}: {scalar(value)}")
    return "\n".join(lines) + "\n"
