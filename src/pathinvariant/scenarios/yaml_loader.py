"""Reading scenario files as data: YAML 1.2 core scalars, unique keys, bounded structure.

PyYAML implements YAML 1.1, where ``1.0e9`` and ``1e-3`` are strings, ``yes`` and ``on``
are booleans, ``010`` is octal, ``1:30`` is 90 and ``2024-01-01`` a date. A scenario
reads its scalars by the YAML 1.2 core schema instead, as users write numbers:

- null: ``~``, ``null``, ``Null``, ``NULL`` or nothing;
- bool: ``true``/``false`` (also ``True``, ``TRUE``, ...), nothing else;
- int: ``[-+]?[0-9]+`` (decimal, leading zeros allowed), ``0o17``, ``0x1F``;
- float: ``1.0e9``, ``1e-3``, ``.5``, ``-0.0``, ``.inf``, ``-.inf``, ``.nan``.

Everything else is a string. Only the safe constructors run (no Python objects). A key
given twice in one mapping is an error. :func:`check_structure` bounds what a document
expands to (aliases make a small file a huge tree) before anything walks it.
"""

from __future__ import annotations

import math
import re
from typing import Any

import yaml

from pathinvariant.scenarios.base import ScenarioError

__all__ = ["read_yaml", "dump_yaml", "check_structure", "read_real", "MAX_NESTING"]

#: deepest nesting of mappings and lists a scenario can need (its sections are 4 deep)
MAX_NESTING = 32

_FLOAT = re.compile(r"""^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
                        |[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$""", re.X)
_INT = re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$")
_BOOL = re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$")
_NULL = re.compile(r"^(?:~|null|Null|NULL|)$")
_CORE_TAGS = {f"tag:yaml.org,2002:{t}" for t in ("bool", "int", "float", "null", "timestamp")}


# libyaml's parser where PyYAML was built with it (5-10x faster on large files; it also
# bounds the nesting of flow collections), the pure-Python one otherwise; the resolvers
# and constructors below are the same for both
_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _ScenarioLoader(_SafeLoader):
    """A safe YAML loader with the YAML 1.2 core schema that refuses duplicate keys."""


# the YAML 1.1 resolvers of these tags go; merge keys (<<) and the rest stay
_ScenarioLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag not in _CORE_TAGS]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_ScenarioLoader.add_implicit_resolver("tag:yaml.org,2002:bool", _BOOL, list("tTfF"))
_ScenarioLoader.add_implicit_resolver("tag:yaml.org,2002:int", _INT, list("-+0123456789"))
_ScenarioLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT,
                                      list("-+.0123456789"))
_ScenarioLoader.add_implicit_resolver("tag:yaml.org,2002:null", _NULL, ["~", "n", "N", ""])


class _ScenarioDumper(yaml.SafeDumper):
    """A safe YAML dumper that quotes a string either schema would read as something else
    (``'1e3'`` for YAML 1.2, ``'yes'`` for YAML 1.1), so a file reads back the same."""


for _tag, _pattern, _first in (("bool", _BOOL, "tTfF"), ("int", _INT, "-+0123456789"),
                               ("float", _FLOAT, "-+.0123456789"),
                               ("null", _NULL, ["~", "n", "N", ""])):
    _ScenarioDumper.add_implicit_resolver(f"tag:yaml.org,2002:{_tag}", _pattern, list(_first))


def dump_yaml(data: Any, *, flow: bool | None = None, width: int = 100) -> str:
    """YAML text of plain data (mappings, lists, str, int, float, bool, None) that
    :func:`read_yaml` reads back equal (``flow=True``: all on one line if ``width``
    allows)."""
    return yaml.dump(data, Dumper=_ScenarioDumper, sort_keys=False, default_flow_style=flow,
                     width=width, allow_unicode=True)


def _construct_int(loader: _ScenarioLoader, node: yaml.ScalarNode) -> int:
    text = loader.construct_scalar(node)
    if text.startswith(("0o", "0x")):
        return int(text, 0)
    if len(text.lstrip("+-")) > 4300:  # Python's own bound on int(str) (CVE-2020-10735)
        raise yaml.constructor.ConstructorError(
            None, None, f"an integer with {len(text)} digits; expected a number",
            node.start_mark)
    return int(text, 10)


def _construct_float(loader: _ScenarioLoader, node: yaml.ScalarNode) -> float:
    text = loader.construct_scalar(node).lower()
    if text.endswith("nan"):
        return math.nan
    if text.endswith("inf"):
        return -math.inf if text.startswith("-") else math.inf
    return float(text)


def _construct_mapping(loader: _ScenarioLoader, node: yaml.MappingNode, deep: bool = False):
    seen: dict = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            first = seen.get(key)
        except TypeError:  # a list or mapping as a key
            raise yaml.constructor.ConstructorError(
                "while reading a mapping", node.start_mark,
                "a key must be a plain value, not a list or mapping",
                key_node.start_mark) from None
        if first is not None:
            raise yaml.constructor.ConstructorError(
                "while reading a mapping", node.start_mark,
                f"key {key!r} given twice (first on line {first + 1})", key_node.start_mark,
            )
        seen[key] = key_node.start_mark.line
    return loader.construct_mapping(node, deep=deep)


_ScenarioLoader.add_constructor("tag:yaml.org,2002:int", _construct_int)
_ScenarioLoader.add_constructor("tag:yaml.org,2002:float", _construct_float)
_ScenarioLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                                _construct_mapping)


def read_yaml(text: str, source: str) -> Any:
    """Parse YAML text; a problem is one line ``source:line:column: ...``."""
    try:
        return yaml.load(text, Loader=_ScenarioLoader)  # noqa: S506 (a SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark else source
        problem = exc.problem or exc.context or "invalid YAML"
        if exc.context and exc.context_mark and exc.problem:
            problem += f" ({exc.context} started on line {exc.context_mark.line + 1})"
        raise ScenarioError([f"{where}: YAML syntax error: {problem}"]) from None
    except yaml.YAMLError as exc:
        raise ScenarioError([f"{source}: YAML syntax error: "
                             f"{' '.join(str(exc).split())}"]) from None
    except RecursionError:
        raise ScenarioError([f"{source}: nested too deeply for the YAML reader; expected at "
                             f"most {MAX_NESTING} levels"]) from None


def check_structure(data: Any, source: str, max_values: int) -> None:
    """Refuse a document that nests deeper than :data:`MAX_NESTING` or expands (aliases
    included) to more than ``max_values`` values, before anything else walks it.

    Walks at most ``max_values`` nodes, so it ends quickly on any input, cycles included.
    """
    stack = [(data, 0)]
    count = 0
    while stack:
        node, depth = stack.pop()
        count += 1
        if count > max_values:
            raise ScenarioError([
                f"{source}: more than {max_values:,} values (YAML aliases expanded); "
                "raise limits.file_values"])
        if isinstance(node, dict | list):
            if depth >= MAX_NESTING:
                raise ScenarioError([f"{source}: nested deeper than {MAX_NESTING} levels; a "
                                     "scenario needs at most 4"])
            children = node.values() if isinstance(node, dict) else node
            stack.extend((child, depth + 1) for child in children)


def read_real(text: str, name: str) -> float:
    """A finite number written as text (a command-line option) by the YAML 1.2 grammar.

    ``"1.0e9"``, ``"1e-3"``, ``".5"``, ``"-0"`` are numbers; ``"inf"``, ``"nan"``,
    ``"1_000"`` and words are refused with a ValueError naming ``name``.
    """
    stripped = text.strip()
    if not (_FLOAT.match(stripped) or _INT.match(stripped)) or stripped.lower().endswith(
            ("inf", "nan")):
        raise ValueError(f"{name} = {text!r}: expected a finite number such as 2.5 or 1e3")
    value = float(int(stripped, 0)) if stripped.startswith(("0o", "0x")) else float(stripped)
    if not math.isfinite(value):
        raise ValueError(f"{name} = {text!r}: expected a finite number (within 1.8e308)")
    return value
