"""The hypotheses of the paper's Lemma 1 at a start, each checked and named.

Lemma 1: from a start in the tube N_Gamma, heading along the path, with the speed above
the barrier and in the barrier's second set S2, kappa_0 makes the path invariant and
attractive in finite time. :func:`check_lemma1` lists which of these hold at a state,
so the supervisor can start in kappa_0 (Algorithm 1, lines 1-4) only where they do.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pathinvariant.car import KINEMATIC_STATE_DIM, State

__all__ = ["Hypothesis", "check_lemma1", "extended_start"]


@dataclass(frozen=True)
class Hypothesis:
    """One hypothesis of Lemma 1 at the start: its name, whether it holds, and why."""

    name: str
    holds: bool
    message: str


def extended_start(initial_state) -> np.ndarray:
    """The 6-state start: (x1..x4) with x5 = 0 (speed v_r) and x6 = 0."""
    x4 = np.asarray(initial_state, dtype=float)
    if x4.shape != (KINEMATIC_STATE_DIM,):
        raise ValueError(f"initial_state: expected (x1, x2, x3, x4), got shape {x4.shape}")
    return np.concatenate([x4, [0.0, 0.0]])


def check_lemma1(controller, x0, tube: float) -> list[Hypothesis]:
    """The hypotheses of the paper's Lemma 1 at the extended start x0.

    i) x0 in the tube N_Gamma (distance < tube), ii) the heading condition
    <grad pi, (cos x3, sin x3)> > 0, iii) the velocity condition, which in the paper's
    eta2 units reads eta2 > delta (b(eta) < 0), together with v_r + x5 > 0, iv) the
    start in the barrier's second set S2 = {psi1 = b' + c1 b <= 0} (paper eq. (set-S2)):
    the high-order barrier keeps eta2 >= delta only from S1 n S2, and v) the
    linearization regular at x0.

    Examples
    --------
    >>> from pathinvariant import Car, Circle, LocalController, SpeedReference
    >>> kappa_0 = LocalController(Car(0.3, 0.6), Circle(1.5), nominal_speed=1.0,
    ...                           reference=SpeedReference(1.0, units="m/s"))
    >>> on_path = extended_start([1.5, 0.0, 1.5707963, 0.0])
    >>> all(h.holds for h in check_lemma1(kappa_0, on_path, tube=0.2))
    True
    >>> wrong_way = extended_start([1.5, 0.0, -1.5707963, 0.0])
    >>> [h.name for h in check_lemma1(kappa_0, wrong_way, tube=0.2) if not h.holds]
    ['heading', 'speed', 'barrier']
    """
    x0 = np.asarray(x0, dtype=float)
    distance = float(controller.path.distance(x0[: State.HEADING]))
    ts = controller.linearization(x0)
    speed = controller.nominal_speed + x0[State.SPEED_OFFSET]
    delta = controller.speed_filter.barrier_delta
    gp_e = ts.decoupling_matrix[0][0]
    c1 = controller.speed_filter.barrier_rates[0]
    psi1 = -ts.eta[2] + c1 * (delta - ts.eta[1])  # b = delta - eta2, b' = -eta3
    return [
        Hypothesis("tube", distance < tube,
                   f"distance to the path {distance:.6g} m must be below the tube {tube:g} m"),
        Hypothesis("regular", ts.status == 0,
                   f"linearization at the start: {ts.status.message}"),
        Hypothesis("heading", bool(gp_e > 0),
                   f"heading condition <grad pi, (cos x3, sin x3)> = {gp_e:.6g} must be > 0"),
        Hypothesis("speed", bool(speed > 0 and ts.eta[1] > delta),
                   f"velocity condition: v_r + x5 = {speed:.6g} m/s must be > 0 and "
                   f"eta2 = {ts.eta[1]:.6g} must exceed barrier_delta = {delta:g}"),
        Hypothesis("barrier", bool(psi1 <= 0),
                   f"barrier set S2: psi1 = -eta3 + c1 (delta - eta2) = {psi1:.6g} must be "
                   f"<= 0 (eta3 = {ts.eta[2]:.6g}: eta2 is falling too fast towards delta)"),
    ]
