"""Paths: parametric sigma(lam) and implicit s(y) forms with derivative jets."""

from pathinvariant.paths.base import Domain, Jet, Path, PathError

__all__ = ["Domain", "Jet", "Path", "PathError"]
