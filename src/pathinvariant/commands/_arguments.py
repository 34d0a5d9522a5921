"""Types of command-line options that carry numbers: read as a scenario file reads them
(YAML 1.2: ``1e9``, ``.5``), finite, with a message naming the value."""

from __future__ import annotations

import argparse

__all__ = ["positive_real"]


def positive_real(text: str) -> float:
    """A finite number > 0 (``--duration``, ``--tube``); argparse reports the message."""
    from pathinvariant.scenarios.yaml_loader import read_real

    try:
        value = read_real(text, "value")
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"value = {text!r}: expected a number > 0")
    return value
