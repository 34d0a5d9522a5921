"""TransverseLinearization against the reference vectors, sympy, and its own claims."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from sympy_oracle import Y1, Y2, SympyJetPath, lie_oracle

from pathinvariant.car import Car, State
from pathinvariant.control.transverse import (
    TransverseLinearization,
    TransverseStatus,
)

#: copy of ../shared/reference/circle_tfl_vectors.json (symbolic values, 50 digits)
REFERENCE = Path(__file__).parent / "data" / "circle_tfl_vectors.json"


def _reference_cases():
    return json.loads(REFERENCE.read_text())["cases"]


def _circle_reference_path(radius):
    """The reference file's outputs: alpha = y1^2 + y2^2 - r^2, pi = atan2(y2, y1)."""
    return SympyJetPath(Y1**2 + Y2**2 - radius**2, sp.atan2(Y2, Y1))


def _rel(a, b):
    return abs(a - b) / max(1.0, abs(b))


def test_matches_reference_vectors_scalar_and_batched():
    cases = _reference_cases()
    assert len(cases) == 150
    worst = 0.0
    by_params = {}
    for case in cases:
        by_params.setdefault(tuple(case["params"][k] for k in ("r", "L", "v")), []).append(case)
    for (r, wheelbase, v), group in by_params.items():
        tfl = TransverseLinearization(Car(wheelbase, 1.5), _circle_reference_path(r), v)
        states = np.array([c["state"] for c in group])
        batch = tfl(states)
        for i, case in enumerate(group):
            ts = tfl(np.array(case["state"]))
            assert ts.status == TransverseStatus.REGULAR
            assert bool(ts.heading_condition) == case["heading_condition"]
            got = {
                "xi1": ts.xi[0], "xi2": ts.xi[1], "xi3": ts.xi[2],
                "eta1": ts.eta[0], "eta2": ts.eta[1], "eta3": ts.eta[2],
                "Lf3_alpha": ts.lf3_alpha, "Lf3_pi": ts.lf3_pi, "det_D": ts.det,
            }
            for key, value in got.items():
                worst = max(worst, _rel(value, case[key]))
                batched = {"xi1": batch.xi[0], "eta3": batch.eta[2],
                           "Lf3_pi": batch.lf3_pi, "det_D": batch.det}.get(key)
                if batched is not None:
                    worst = max(worst, _rel(float(batched[i]), case[key]))
            for row in range(2):
                for col in range(2):
                    worst = max(worst, _rel(ts.decoupling_matrix[row][col], case["D"][row][col]))
                    worst = max(worst, _rel(float(batch.decoupling_matrix[row][col][i]),
                                            case["D"][row][col]))
    assert worst <= 1e-10, worst


def test_library_circle_matches_reference_vectors_scalar_and_batched():
    """The library's Circle (its float jet_components on one state, arrays on many)."""
    from pathinvariant.paths import Circle

    worst = 0.0
    for case in _reference_cases():
        r, wheelbase, v = (case["params"][k] for k in ("r", "L", "v"))
        tfl = TransverseLinearization(Car(wheelbase, 1.5), Circle(r), v)
        state = np.array(case["state"])
        one, batch = tfl(state), tfl(state[None, :])
        assert type(one.det) is float
        for key, got, got_batch in (
            ("xi1", one.xi[0], batch.xi[0]), ("xi2", one.xi[1], batch.xi[1]),
            ("xi3", one.xi[2], batch.xi[2]), ("eta1", one.eta[0], batch.eta[0]),
            ("eta2", one.eta[1], batch.eta[1]), ("eta3", one.eta[2], batch.eta[2]),
            ("Lf3_alpha", one.lf3_alpha, batch.lf3_alpha), ("Lf3_pi", one.lf3_pi, batch.lf3_pi),
            ("det_D", one.det, batch.det),
        ):
            worst = max(worst, _rel(got, case[key]), _rel(float(got_batch[0]), case[key]))
        for row in range(2):
            for col in range(2):
                worst = max(worst, _rel(one.decoupling_matrix[row][col], case["D"][row][col]))
    assert worst <= 1e-10, worst


PATHS = {
    # graph curve y2 = f(y1): s = y2 - f(y1), pi = y1
    "sinusoid": (Y2 - 0.5 * sp.sin(1.3 * Y1 + 0.2), Y1),
    "polynomial": (Y2 - (0.1 - 0.3 * Y1 + 0.2 * Y1**2 - 0.05 * Y1**3), Y1),
    # ellipse with an angle-like tangential output
    "ellipse": ((Y1 / 2.0) ** 2 + (Y2 / 1.2) ** 2 - 1, sp.atan2(Y2 / 1.2, Y1 / 2.0)),
    # circle with the distance-like implicit function
    "circle_distance": (sp.sqrt((Y1 - 0.3) ** 2 + (Y2 + 0.1) ** 2) - 1.4,
                        sp.atan2(Y2 + 0.1, Y1 - 0.3)),
}


@pytest.mark.parametrize("name", sorted(PATHS))
def test_matches_sympy_lie_derivatives(name):
    s_expr, pi_expr = PATHS[name]
    wheelbase, v_r = 0.25, 0.4
    tfl = TransverseLinearization(Car(wheelbase, 1.2), SympyJetPath(s_expr, pi_expr), v_r)
    oracle = lie_oracle(s_expr, pi_expr, wheelbase, v_r)
    rng = np.random.default_rng(7)
    states = np.column_stack([
        rng.uniform(0.5, 1.5, 40), rng.uniform(-0.8, 0.8, 40), rng.uniform(-np.pi, np.pi, 40),
        rng.uniform(-1.0, 1.0, 40), rng.uniform(-0.3, 0.5, 40), rng.uniform(-1, 1, 40),
    ])
    batch = tfl(states)
    for i, state in enumerate(states):
        ref = oracle(state)
        ts = tfl(state)
        pairs = [(ts.xi[k], ref["xi"][k]) for k in range(3)]
        pairs += [(ts.eta[k], ref["eta"][k]) for k in range(3)]
        pairs += [(ts.lf3_alpha, ref["Lf3_alpha"]), (ts.lf3_pi, ref["Lf3_pi"])]
        pairs += [(ts.decoupling_matrix[r][c], ref["D"][r][c]) for r in range(2) for c in range(2)]
        pairs += [(float(batch.lf3_pi[i]), ref["Lf3_pi"]), (float(batch.xi[2][i]), ref["xi"][2])]
        for got, want in pairs:
            assert _rel(got, want) <= 1e-10, (got, want)


def _random_states(n, seed=0):
    rng = np.random.default_rng(seed)
    return np.column_stack([
        rng.uniform(0.6, 1.4, n), rng.uniform(-1, 1, n), rng.uniform(-3, 3, n),
        rng.uniform(-0.5, 0.5, n), rng.uniform(-0.05, 0.3, n), rng.uniform(-0.5, 0.5, n),
    ])


def test_feedback_produces_the_requested_third_derivatives():
    """d^3/dt^3 (pi, alpha) = L_f^3 + D u equals (v_par, v_perp) under kappa_fb."""
    tfl = TransverseLinearization(Car(0.3, 0.6), _circle_reference_path(1.0), 0.1)
    states = _random_states(50)
    v_par = np.linspace(-2, 2, 50)
    v_perp = np.linspace(3, -1, 50)
    ts = tfl(states)
    u1, u2 = ts.feedback(v_par, v_perp)
    (d11, d12), (d21, d22) = ts.decoupling_matrix
    np.testing.assert_allclose(ts.lf3_pi + d11 * u1 + d12 * u2, v_par, atol=1e-9)
    np.testing.assert_allclose(ts.lf3_alpha + d21 * u1 + d22 * u2, v_perp, atol=1e-9)
    for i in (0, 17, 49):
        s1, s2 = tfl(states[i]).feedback(float(v_par[i]), float(v_perp[i]))
        assert math.isclose(s1, u1[i], rel_tol=1e-12, abs_tol=1e-12)
        assert math.isclose(s2, u2[i], rel_tol=1e-12, abs_tol=1e-12)


def test_xi_eta_are_time_derivatives_along_the_flow():
    """xi2, xi3 (eta2, eta3) are the 1st/2nd time derivatives of alpha (pi) along the car."""
    car = Car(0.3, 0.6)
    tfl = TransverseLinearization(car, _circle_reference_path(1.0), 0.1)
    x = np.array([1.1, 0.2, 2.0, 0.2, 0.1, 0.3])
    u = (0.7, -0.4)
    h = 1e-4
    # central differences along the exact flow with constant input (RK4, tiny steps)
    def step(x, dt):
        def f(z):
            return car.extended_rhs(z, u[0], u[1], 0.1)
        k1 = f(x)
        k2 = f(x + dt / 2 * k1)
        k3 = f(x + dt / 2 * k2)
        k4 = f(x + dt * k3)
        return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    xp, xm = step(x, h), step(x, -h)
    ts, tp, tm = tfl(x), tfl(xp), tfl(xm)
    for chain in ("xi", "eta"):
        c, cp, cm = getattr(ts, chain), getattr(tp, chain), getattr(tm, chain)
        for k in range(2):
            assert math.isclose((cp[k] - cm[k]) / (2 * h), c[k + 1], rel_tol=1e-6, abs_tol=1e-8)


def test_singularities_are_detected_with_their_reason():
    tfl = TransverseLinearization(Car(0.3, 0.6), _circle_reference_path(1.0), 0.1)
    on_path = np.array([1.0, 0.0, math.pi / 2, 0.0, 0.0, 0.0])
    stopped = on_path.copy()
    stopped[State.SPEED_OFFSET] = -0.1
    centre = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    statuses = [tfl(on_path).status, tfl(stopped).status, tfl(centre).status]
    assert statuses == [TransverseStatus.REGULAR, TransverseStatus.ZERO_SPEED,
                        TransverseStatus.NOT_FINITE]
    assert "speed" in statuses[1].message
    u1, u2 = tfl(stopped).feedback(0.0, 0.0)
    assert math.isnan(u1) and math.isnan(u2)
    batch = tfl(np.stack([on_path, stopped, centre]))
    assert batch.status.tolist() == [0, 1, 3]
    bu1, _ = batch.feedback(np.zeros(3), np.zeros(3))
    assert np.isfinite(bu1[0]) and np.isnan(bu1[1:]).all()


def test_parallel_gradients_are_detected():
    # pi = y1 + s-direction component: grad pi parallel to grad s at y1 = 0
    path = SympyJetPath(Y2 - Y1**2, Y1 * (1 + Y2) - Y2)  # grad pi = (1+y2, y1-1)
    tfl = TransverseLinearization(Car(0.3, 0.6), path, 0.5)
    # at y = (-0.0, 0.0): grad s = (0, 1), grad pi = (1, -1): not parallel -> regular
    assert tfl(np.array([0.0, 0.0, 0.0, 0, 0, 0])).status == TransverseStatus.REGULAR
    # at y = (0, -1): grad s = (0, 1), grad pi = (0, -1): parallel
    ts = tfl(np.array([0.0, -1.0, 0.0, 0, 0, 0]))
    assert ts.status == TransverseStatus.PARALLEL_GRADIENTS
    assert "parallel" in ts.status.message


def test_bad_arguments_are_refused():
    path = _circle_reference_path(1.0)
    with pytest.raises(TypeError, match="car = 'car': expected a pathinvariant.car.Car"):
        TransverseLinearization("car", path, 0.1)
    with pytest.raises(TypeError, match="path = 3: expected a pathinvariant Path"):
        TransverseLinearization(Car(0.3, 0.6), 3, 0.1)
    with pytest.raises(ValueError, match="nominal_speed = 0.0: expected a nonzero number"):
        TransverseLinearization(Car(0.3, 0.6), path, 0.0)
    with pytest.raises(ValueError, match="min_speed = -1: expected a number > 0"):
        TransverseLinearization(Car(0.3, 0.6), path, 0.1, min_speed=-1)
    tfl = TransverseLinearization(Car(0.3, 0.6), path, 0.1)
    with pytest.raises(ValueError, match=r"x: expected an extended state of shape \(\.\.\., 6\)"):
        tfl(np.zeros(4))


def test_near_zero_speed_is_reported_not_inverted():
    from pathinvariant.control import TransverseLinearization
    from pathinvariant.paths import Circle

    tfl = TransverseLinearization(Car(0.3, 0.6), Circle(1.0), 1.0)
    x = [1.0, 0.0, math.pi / 2, 0.0, -1.0 + 1e-5, 0.0]  # speed 1e-5 m/s: det D ~ 1e-10
    ts = tfl(x)
    assert ts.status.name == "ZERO_SPEED"
    u1, u2 = ts.feedback(0.0, 1.0)
    assert math.isnan(u1) and math.isnan(u2)
