"""Strict, frozen configuration models and one-line error messages for scenario files.

Every scenario section is a :class:`StrictModel`: frozen, unknown keys refused, and its
fields hold the defaults. :func:`format_errors` turns pydantic's report into lines that
name the field, the value and what was expected, with a did-you-mean for typos.
"""

from __future__ import annotations

import difflib

from pydantic import BaseModel, ConfigDict, ValidationError

__all__ = ["StrictModel", "ScenarioError", "format_errors"]


class ScenarioError(ValueError):
    """A scenario that cannot be loaded; ``problems`` holds one line per problem."""

    def __init__(self, problems: list[str]):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


class StrictModel(BaseModel):
    """Base of every scenario section: frozen, no unknown keys, no coercion surprises."""

    model_config = ConfigDict(frozen=True, extra="forbid", validate_default=True)


def _field_names(model: type[BaseModel] | None, loc: tuple) -> list[str]:
    """Valid keys at ``loc`` inside ``model`` (for did-you-mean), best effort."""
    current = model
    for part in loc[:-1]:
        if current is None or isinstance(part, int):
            continue
        field = current.model_fields.get(part)
        if field is None:
            return []
        annotation = field.annotation
        current = _first_model(annotation)
    return list(current.model_fields) if current is not None else []


def _first_model(annotation) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in getattr(annotation, "__args__", ()) or ():
        found = _first_model(arg)
        if found is not None:
            return found
    return None


def format_errors(error: ValidationError, model: type[BaseModel] | None = None,
                  prefix: str = "") -> list[str]:
    """One line per problem: ``field.path = value: expected ...``."""
    lines = []
    for item in error.errors():
        loc = tuple(item["loc"])
        # pydantic puts the tag of a discriminated union in loc; keep real keys only
        name = prefix + ".".join(
            f"[{p}]" if isinstance(p, int) else str(p) for p in loc
        ).replace(".[", "[")
        value = item.get("input")
        if item["type"] == "extra_forbidden":
            valid = _field_names(model, loc)
            close = difflib.get_close_matches(str(loc[-1]), valid, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            allowed = f" (known keys: {', '.join(valid)})" if valid and not close else ""
            lines.append(f"{name}: unknown key{hint}{allowed}")
        elif item["type"] == "missing":
            lines.append(f"{name}: missing; this field is required")
        else:
            msg = item["msg"]
            if msg.startswith("Value error, "):
                msg = msg[len("Value error, "):]
            lines.append(f"{name} = {value!r}: {msg}")
    return lines
