"""Strict, frozen configuration models and one-line error messages for scenario files.

Every scenario section is a :class:`StrictModel`: frozen, unknown keys refused, and its
fields hold the defaults. :func:`format_errors` turns pydantic's report into lines that
name the field, the value and what was expected, with a did-you-mean for typos, e.g.
``obstacles[2].width = -1: expected > 0``.

Helpers for section authors:

- :data:`Real` / :data:`Pair` / :data:`Flag`: a finite real number (an int is fine, a
  string or a bool is not), a pair of them, a strict boolean;
- :func:`field_problem`: raise it inside a validator to report a problem at a named
  field (relative to the model being validated);
- :func:`resolve_degrees`: the ``<name>_deg`` variants of angles, converted to radians.
"""

from __future__ import annotations

import difflib
import math
import re
import types
import typing
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError
from pydantic_core import PydanticCustomError

__all__ = [
    "StrictModel",
    "ScenarioError",
    "format_errors",
    "field_problem",
    "resolve_degrees",
    "Real",
    "Pair",
    "Flag",
]

#: A finite real number; ints are accepted, strings and bools are not.
Real = Annotated[float, Field(strict=True, allow_inf_nan=False)]
#: Two finite real numbers, written ``[a, b]`` in YAML.
Pair = tuple[Real, Real]
#: true or false (no "yes", no 1).
Flag = Annotated[bool, Field(strict=True)]

_FIELD_PROBLEM = "field_problem"


class ScenarioError(ValueError):
    """A scenario that cannot be loaded; ``problems`` holds one line per problem."""

    def __init__(self, problems: list[str]):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


class StrictModel(BaseModel):
    """Base of every scenario section: frozen, no unknown keys, no coercion surprises.

    A subclass may list angle fields that also accept a ``<name>_deg`` variant in
    ``degree_fields`` (see :func:`resolve_degrees`); those names join the
    did-you-mean suggestions.
    """

    model_config = ConfigDict(frozen=True, extra="forbid", validate_default=True)

    degree_fields: typing.ClassVar[tuple[str, ...]] = ()


def field_problem(field: str, value: Any, expected: str) -> PydanticCustomError:
    """An error to raise in a validator: ``<loc>.<field> = <value>: <expected>``.

    ``field`` is a dotted path relative to the model being validated (e.g.
    ``"initial_state.steer"`` from the scenario, ``"x"`` from the workspace).
    """
    return PydanticCustomError(
        _FIELD_PROBLEM,
        "{field} = {value}: {expected}",
        {"field": field, "value": _show(value), "expected": expected},
    )


def resolve_degrees(data: Any, names: typing.Iterable[str],
                    ranges: dict[str, tuple[float, float]] | None = None) -> Any:
    """Replace ``<name>_deg`` keys of a mapping by ``<name>`` in radians.

    Use in a ``model_validator(mode="before")``. Giving both variants is an error, as
    is a non-number; ``ranges`` maps a name to an open interval (lo, hi) in radians that
    the degree value must fall in (reported in degrees, under the ``_deg`` name).
    """
    if not isinstance(data, dict):
        return data
    data = dict(data)
    for name in names:
        deg = f"{name}_deg"
        if deg not in data:
            continue
        value = data.pop(deg)
        if name in data:
            raise field_problem(deg, value, f"give {name} [rad] or {deg} [deg], not both")
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(
            value
        ):
            raise field_problem(deg, value, "expected a finite number of degrees")
        if ranges and name in ranges:
            lo, hi = (math.degrees(b) for b in ranges[name])
            if not lo < value < hi:
                raise field_problem(deg, value, f"expected an angle in ({lo:g}, {hi:g}) [deg]")
        data[name] = math.radians(value)
    return data


# -- formatting pydantic's errors ---------------------------------------------------------


def format_errors(error: ValidationError, model: type[BaseModel] | None = None,
                  prefix: str = "") -> list[str]:
    """One line per problem: ``field.path = value: expected ...``.

    ``model`` (the validated class) lets the field path drop the tags pydantic inserts
    for discriminated unions and gives did-you-mean suggestions for unknown keys.
    """
    lines = []
    for item in error.errors():
        parts, known, annotation = _walk(model, tuple(item["loc"]))
        kind = item["type"]
        ctx = item.get("ctx") or {}
        value = item.get("input")
        if kind == _FIELD_PROBLEM:
            parts = [*parts, *str(ctx["field"]).split(".")]
            lines.append(f"{prefix}{_join(parts)} = {ctx['value']}: {ctx['expected']}")
            continue
        name = prefix + (_join(parts) or "scenario")
        if kind == "extra_forbidden":
            close = difflib.get_close_matches(str(parts[-1]), known, n=1, cutoff=0.6)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            listing = f" (known keys: {', '.join(known)})" if known and not close else ""
            lines.append(f"{name}: unknown key{hint}{listing}")
        elif kind == "missing":
            lines.append(f"{name}: missing; this field is required")
        elif kind in ("union_tag_invalid", "union_tag_not_found"):
            tags = list(_union_models(annotation)) or re.findall(
                r"'([^']*)'", str(ctx.get("expected_tags", "")))
            key = str(ctx.get("discriminator", "type")).strip("'")
            if kind == "union_tag_not_found":
                lines.append(f"{name}.{key}: missing; expected one of {', '.join(tags)}")
            else:
                tag = ctx.get("tag")
                close = difflib.get_close_matches(str(tag), tags, n=1, cutoff=0.5)
                hint = f"; did you mean '{close[0]}'?" if close else ""
                lines.append(
                    f"{name}.{key} = {tag!r}: unknown {key}{hint} "
                    f"(known: {', '.join(tags)})"
                )
        elif isinstance(value, dict):  # a model-level check: its message names the fields
            lines.append(f"{name}: {_expected(kind, item['msg'], ctx)}")
        else:
            lines.append(f"{name} = {_show(value)}: {_expected(kind, item['msg'], ctx)}")
    return lines


def _show(value: Any, width: int = 80) -> str:
    """``value`` for a message, at most about ``width`` characters (long lists, strings
    and the huge trees of YAML aliases are cut with '...')."""
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, list | tuple):
        parts, used = [], 2
        for item in value:
            if used > width:
                parts.append(f"... ({len(value)} items)")
                break
            part = _show(item, width - used)
            parts.append(part)
            used += len(part) + 2
        return "[" + ", ".join(parts) + "]"
    if isinstance(value, dict):
        return f"{{mapping of {len(value)} keys}}"
    text = repr(value)
    if len(text) > width:
        size = f" ({len(value)} characters)" if isinstance(value, str | bytes) else ""
        return text[: max(width - 20, 10)] + "..." + size
    return text


def _expected(kind: str, msg: str, ctx: dict) -> str:
    """pydantic's message rephrased as what was expected."""
    bounds = {"greater_than": ("gt", ">"), "greater_than_equal": ("ge", ">="),
              "less_than": ("lt", "<"), "less_than_equal": ("le", "<=")}
    if kind in bounds:
        key, sign = bounds[kind]
        return f"expected {sign} {_show(ctx[key])}"
    simple = {
        "float_type": "expected a real number",
        "float_parsing": "expected a real number",
        "finite_number": "expected a finite number",
        "int_type": "expected an integer",
        "int_parsing": "expected an integer",
        "int_from_float": "expected an integer",
        "bool_type": "expected true or false",
        "bool_parsing": "expected true or false",
        "string_type": "expected a string",
        "list_type": "expected a list",
        "tuple_type": "expected a list",
        "dict_type": "expected a mapping (key: value)",
        "model_type": "expected a mapping (key: value)",
        "model_attributes_type": "expected a mapping (key: value)",
    }
    if kind in simple:
        return simple[kind]
    if kind in ("too_short", "too_long"):
        if "min_length" in ctx and kind == "too_short":
            return f"expected at least {ctx['min_length']} items, got {ctx.get('actual_length')}"
        if "max_length" in ctx and kind == "too_long":
            return f"expected at most {ctx['max_length']} items, got {ctx.get('actual_length')}"
    if kind == "literal_error":
        return f"expected {ctx.get('expected')}"
    if msg.startswith("Value error, "):
        return msg[len("Value error, "):]
    return msg[:1].lower() + msg[1:]


def _join(parts: list) -> str:
    out = ""
    for part in parts:
        if not isinstance(part, int):  # a key as the user wrote it, on one line
            text = str(part)
            plain = text.isprintable() and text.strip() == text and text != ""
            part = text if plain and len(text) <= 60 else (
                repr(text) if len(text) <= 60 else repr(text[:40]) + "...")
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out


def _walk(model: type[BaseModel] | None, loc: tuple) -> tuple[list, list[str], Any]:
    """The user-facing field path of ``loc``, the keys valid in the mapping holding its
    last part, and the annotation at its end.

    Drops the tags pydantic inserts for discriminated unions (``path.circle.radius``
    becomes ``path.radius``).
    """
    annotation: Any = model
    parts: list = []
    known: list[str] = _keys(model)
    for part in loc:
        annotation = _unwrap(annotation)
        members = _union_models(annotation) or _tagged_members(annotation)
        if members and isinstance(part, str) and part in members:
            annotation = members[part]  # a discriminated union's tag: not a key
            continue
        parts.append(part)
        known = _keys(annotation)
        if isinstance(annotation, type) and issubclass(annotation, BaseModel):
            field = annotation.model_fields.get(part) if isinstance(part, str) else None
            annotation = field.annotation if field is not None else None
        elif isinstance(part, int) and typing.get_args(annotation):
            args = [a for a in typing.get_args(annotation) if a is not Ellipsis]
            annotation = args[0] if len(args) == 1 else (
                args[part] if part < len(args) else None)
        else:
            annotation = None
    return parts, known, _unwrap(annotation)


def _unwrap(annotation: Any) -> Any:
    """Strip Annotated and Optional."""
    while typing.get_origin(annotation) is Annotated:
        annotation = typing.get_args(annotation)[0]
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if len(args) == 1:
            return _unwrap(args[0])
    return annotation


def _union_models(annotation: Any) -> dict[str, type[BaseModel]]:
    """tag -> member for a union of models with a Literal ``type`` field."""
    if typing.get_origin(annotation) not in (typing.Union, types.UnionType):
        return {}
    out = {}
    for member in typing.get_args(annotation):
        member = _unwrap(member)
        if isinstance(member, type) and issubclass(member, BaseModel):
            field = member.model_fields.get("type")
            if field is not None:
                for tag in typing.get_args(field.annotation):
                    out[tag] = member
    return out


def _tagged_members(annotation: Any) -> dict[str, Any]:
    """tag -> member for a union whose members carry a pydantic ``Tag``."""
    if typing.get_origin(annotation) not in (typing.Union, types.UnionType):
        return {}
    out = {}
    for member in typing.get_args(annotation):
        if typing.get_origin(member) is Annotated:
            for meta in typing.get_args(member)[1:]:
                tag = getattr(meta, "tag", None)
                if isinstance(tag, str):
                    out[tag] = member
    return out


def _keys(model: Any) -> list[str]:
    if isinstance(model, type) and issubclass(model, BaseModel):
        names = list(model.model_fields)
        extra = getattr(model, "degree_fields", ())
        return names + [f"{n}_deg" for n in extra]
    return []
