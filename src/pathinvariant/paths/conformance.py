"""Conformance checker for paths, shipped in the library and run over every path type.

Like Gymnasium's environment checker: ``check_path(path)`` verifies the contract of
:class:`~pathinvariant.paths.base.Path` numerically and returns one result object.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pathinvariant.paths.base import Path, jet_components_of

__all__ = ["PathCheckResult", "check_path"]


@dataclass(frozen=True)
class PathCheckResult:
    """Outcome of :func:`check_path`.

    Attributes
    ----------
    success : bool
        Every check within its tolerance.
    errors : dict
        check name -> (measured error, tolerance).
    message : str
        One line per failed check (empty on success).
    """

    success: bool
    errors: dict = field(default_factory=dict)
    message: str = ""

    def __bool__(self) -> bool:
        return self.success


def _angle_gap(a, b, domain):
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    if domain.periodic:
        d = np.mod(d + 0.5 * domain.span, domain.span) - 0.5 * domain.span
    return np.abs(d)


def _rel(err, ref):
    return float(np.max(np.abs(err)) / (1.0 + np.max(np.abs(ref))))


def _jet_components_error(path: Path, near: np.ndarray) -> float:
    """Largest gap between jet_components (floats for each point, arrays for all) and the
    entries of the batched jets; inf if a one-point entry is not a Python float."""
    s_jet, pi_jet = path.jets(near)
    want = [jet_components_of(s_jet), jet_components_of(pi_jet)]
    batch = path.jet_components(near[:, 0], near[:, 1])
    worst = 0.0
    for which in range(2):
        for k, entry in enumerate(want[which]):
            worst = max(worst, _rel(np.broadcast_to(batch[which][k], entry.shape) - entry,
                                    entry))
    for j in range(len(near)):
        y1, y2 = near[j].tolist()
        one = path.jet_components(y1, y2)
        for which in range(2):
            for k, entry in enumerate(want[which]):
                if type(one[which][k]) is not float:
                    return math.inf
                worst = max(worst, _rel(one[which][k] - entry[j], entry[j]))
    return worst


def _components_error(path: Path, lam: np.ndarray, d: np.ndarray) -> float:
    """Largest gap between components (floats and arrays) and derivatives(lam, 4)."""
    worst = 0.0
    batch = path.components(lam, 4)
    for k in range(5):
        for i in range(2):
            worst = max(worst, _rel(batch[k][i] - d[k][..., i], d[k][..., i]))
    for j in range(0, len(lam), max(1, len(lam) // 6)):
        one = path.components(float(lam[j]), 4)
        for k in range(5):
            if not all(type(v) is float for v in one[k]):
                return math.inf
            worst = max(worst, _rel(np.subtract(one[k], d[k][j]), d[k][j]))
    return worst


def _warm_start_error(path: Path, side: np.ndarray, probes: np.ndarray) -> float:
    """Largest gap between warm-started one-point feet (a walk along the path, then the
    far probes: every kind of warm start) and cold ones, and between the jets with the
    foot given and without; inf where a warm foot differs at all in lam or distance."""
    worst, near = 0.0, None
    for y in np.concatenate([side, probes]):
        warm, cold = path.foot(y, near=near), path.foot(y)
        if warm.lam != cold.lam or warm.distance != cold.distance:
            return math.inf
        y1, y2 = y.tolist()
        given, alone = path.jet_components(y1, y2, warm), path.jet_components(y1, y2)
        for a, b in zip(given[0] + given[1], alone[0] + alone[1], strict=True):
            worst = max(worst, abs(a - b) / (1.0 + abs(b)))
        near = warm
    return worst


def _inverse_speed_error(path: Path, lam: np.ndarray, h: float) -> float:
    """inverse_speed (floats and arrays) against 1/|sigma'| and its central differences."""
    def q(values):
        return 1.0 / path.speed(values)

    q0, q1, q2 = (np.asarray(v, dtype=float) for v in path.inverse_speed(lam))
    worst = max(_rel(q0 - q(lam), q0),
                _rel(q1 - (q(lam + h) - q(lam - h)) / (2 * h), q1) * 1e-2,
                _rel(q2 - (q(lam + h) - 2 * q(lam) + q(lam - h)) / h**2, q2) * 1e-4)
    for j in range(0, len(lam), max(1, len(lam) // 4)):
        one = path.inverse_speed(float(lam[j]))
        if not all(type(v) is float for v in one):
            return math.inf
        worst = max(worst, _rel(np.subtract(one, (q0[j], q1[j], q2[j])), q0[j]))
    return worst


def check_path(path: Path, samples: int = 24, seed: int = 0, rtol: float = 1e-5,
               dense: int = 20000) -> PathCheckResult:
    """Check that ``path`` meets the path contract.

    Parameters
    ----------
    path : Path
    samples : int
        Number of parameter values / points per check.
    seed : int
        Seed of the random test points (same seed, same points).
    rtol : float
        Relative tolerance of the finite-difference comparisons.
    dense : int
        Number of samples of the dense-sampling distance oracle.

    Returns
    -------
    PathCheckResult
        Checks: ``s_on_path`` (s(sigma(lam)) = 0), ``pi_on_path`` (pi(sigma(lam)) = lam),
        ``derivatives_fd`` (sigma^(k+1) against central differences of sigma^(k),
        k < 4), ``jets_fd`` (gradient, Hessian, third derivatives of s and pi against
        central differences near the path), ``jets_symmetric``, ``jets_batched``
        (array and one-point inputs agree), ``jet_components`` (the float components
        of each point and the array components equal the jets' entries; one-point
        entries are Python floats), ``components`` (the same for :meth:`Path.components`
        against ``derivatives``), ``tangent``, ``length`` (against the
        dense polyline), ``distance_dense`` (against dense sampling; the nearest point
        lies on the curve at that distance), ``projection`` (points offset along the
        normal by 0.1 / K_max project back to their lam: globally nearest and
        continuous), ``warm_start`` (one-point feet warm-started along a walk and
        across the plane equal cold feet exactly; jets given the foot equal jets without),
        ``inverse_speed`` (1/|sigma'| and its derivatives against central differences;
        the derivative checks are scaled so that the tolerance is 1e-2 rtol and 1e-4
        rtol for them), ``reversed`` (same points, pi negated, s unchanged).
    """
    rng = np.random.default_rng(seed)
    errors: dict[str, tuple[float, float]] = {}
    domain = path.domain
    lo, hi, periodic = domain
    margin = 0.0 if periodic else 0.1 * domain.span
    lam = np.sort(rng.uniform(lo + margin, hi - margin, samples))
    pts = path.point(lam)
    grid = np.linspace(lo, hi, dense, endpoint=not periodic)
    poly = path.point(grid)
    extent = float(np.max(np.ptp(poly, axis=0)))
    k_max = path.max_curvature
    reach = min(extent, 1.0 / k_max if k_max > 0 else np.inf)
    tol_abs = 1e-8 * max(extent, 1.0)

    s_jet, pi_jet = path.jets(pts)
    grad_norm = np.hypot(s_jet.gradient[..., 0], s_jet.gradient[..., 1])
    errors["s_on_path"] = (float(np.max(np.abs(s_jet.value) / grad_norm)), tol_abs)
    errors["pi_on_path"] = (float(np.max(_angle_gap(pi_jet.value, lam, domain))), tol_abs)

    h = 1e-4 * domain.span / max(1.0, domain.span)
    d = path.derivatives(lam, 4)
    dp, dm = path.derivatives(lam + h, 3), path.derivatives(lam - h, 3)
    errors["derivatives_fd"] = (
        max(_rel((dp[k] - dm[k]) / (2 * h) - d[k + 1], d[k + 1]) for k in range(4)),
        rtol,
    )

    # points near the path, inside the tube where pi is smooth
    offsets = rng.uniform(-0.3, 0.3, samples) * reach
    near = pts + offsets[:, None] * path.normal(lam)
    e = 1e-5 * reach
    worst, symmetric, batched = 0.0, 0.0, 0.0
    for fn in (path.s_jet, path.pi_jet):
        jet = fn(near)
        for i, step in enumerate(np.eye(2) * e):
            plus, minus = fn(near + step), fn(near - step)
            for lower, upper in ((0, 1), (1, 2), (2, 3)):
                fd = (plus[lower] - minus[lower]) / (2 * e)
                exact = np.take(jet[upper], i, axis=-1)
                worst = max(worst, _rel(fd - exact, exact))
        symmetric = max(
            symmetric,
            _rel(jet.hessian - np.swapaxes(jet.hessian, -1, -2), jet.hessian),
            _rel(jet.third - np.swapaxes(jet.third, -1, -2), jet.third),
            _rel(jet.third - np.swapaxes(jet.third, -2, -3), jet.third),
        )
        for j in range(0, samples, max(1, samples // 4)):
            one = fn(near[j])
            for part in range(4):
                batched = max(batched, _rel(np.asarray(one[part]) - jet[part][j], jet[part][j]))
    errors["jets_fd"] = (worst, rtol)
    errors["jets_symmetric"] = (symmetric, 1e-12)
    errors["jets_batched"] = (batched, 1e-12)
    errors["jet_components"] = (_jet_components_error(path, near), 1e-12)
    errors["components"] = (_components_error(path, lam, d), 1e-12)

    tangent = path.tangent(lam)
    errors["tangent"] = (
        float(max(np.max(np.abs(np.hypot(tangent[:, 0], tangent[:, 1]) - 1.0)),
                  np.max(np.abs(tangent - d[1] / np.hypot(d[1][:, 0], d[1][:, 1])[:, None])))),
        1e-12,
    )

    closed_poly = np.vstack([poly, poly[:1]]) if periodic else poly
    chords = np.hypot(*np.diff(closed_poly, axis=0).T)
    errors["length"] = (abs(path.length - float(np.sum(chords))) / path.length,
                        1e-6 + (extent / dense) ** 2 * max(k_max, 1.0) ** 2)

    box_lo, box_hi = poly.min(axis=0) - 0.5 * extent, poly.max(axis=0) + 0.5 * extent
    probes = rng.uniform(box_lo, box_hi, (samples, 2))
    dist = np.asarray(path.distance(probes))
    oracle = np.min(np.hypot(*(probes[:, None, :] - poly[None]).transpose(2, 0, 1)), axis=1)
    nearest = path.nearest_point(probes)
    spacing = float(np.max(chords))
    errors["distance_dense"] = (
        float(max(np.max(dist - oracle), np.max(oracle - dist) - spacing,
                  np.max(np.abs(np.hypot(*(probes - nearest).T) - dist)),
                  np.max(np.abs(path.s(nearest))
                         / np.hypot(*path.s_jet(nearest).gradient.T)))),
        tol_abs,
    )

    walk = np.linspace(lo + margin, hi - margin, 4 * samples, endpoint=not periodic)
    offset = 0.1 * reach
    side = path.point(walk) + offset * path.normal(walk)
    projected = np.asarray(path.project(side))
    errors["projection"] = (float(np.max(_angle_gap(projected, walk, domain))),
                            1e-7 * (1 + hi - lo))

    errors["warm_start"] = (_warm_start_error(path, side[::4], probes[:6]), 1e-13)
    errors["inverse_speed"] = (_inverse_speed_error(path, lam, 1e-4), rtol)

    rev = path.reversed()
    rev_pi = rev.pi(near)
    errors["reversed"] = (
        float(max(
            np.max(np.abs(rev.point(-lam) - pts)),
            np.max(_angle_gap(rev_pi, -np.asarray(path.pi(near)), rev.domain)),
            np.max(np.abs(rev.s(near) - path.s(near))),
            np.max(np.abs(rev.tangent(-lam) + tangent)),
            np.max(np.abs(rev.reversed().point(lam) - pts)),
            abs(rev.domain.lam_min + hi) + abs(rev.domain.lam_max + lo),
        )),
        tol_abs,
    )

    failed = [f"{name}: error {err:.3g} > tolerance {tol:.3g}"
              for name, (err, tol) in errors.items() if not err <= tol]
    return PathCheckResult(not failed, errors, "\n".join(failed))
