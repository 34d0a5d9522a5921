"""kappa_eta: the exact QP against quadprog and OSQP, the CLF and barrier algebra."""

from __future__ import annotations

import math

import numpy as np
import osqp
import pytest
import quadprog
from scipy import sparse

from pathinvariant.control._backend import ARRAY, SCALAR
from pathinvariant.control.speed_filter import (
    ActiveConstraints,
    QPStatus,
    SpeedFilter,
    solve_speed_qp,
)
from pathinvariant.control.speed_reference import SpeedReference


def _instances(n, seed):
    rng = np.random.default_rng(seed)
    scale = 10.0 ** rng.uniform(-3, 2, size=(3, n))
    a, c, lower = rng.normal(size=(3, n)) * scale
    penalty = 10.0 ** rng.uniform(-2, 4, n)
    # a share of exact zeros and ties, where active sets meet
    a[:: 17] = 0.0
    lower[:: 23] = 0.0
    c[:: 29] = 0.0
    return a, c, lower, penalty


def _quadprog(a, c, lower, penalty):
    if math.isinf(penalty):
        G = np.eye(1)
        C = np.array([[-a, 1.0]])
        b = np.array([-c, lower])
    else:
        G = np.diag([1.0, 2.0 * penalty])
        C = np.array([[-a, 1.0], [1.0, 0.0]])
        b = np.array([-c, lower])
    try:
        x = quadprog.solve_qp(G, np.zeros(len(G)), C, b)[0]
    except ValueError:  # "constraints are inconsistent, no solution"
        return None
    return (x[0], x[1] if len(x) > 1 else 0.0)


def test_matches_quadprog_on_thousands_of_random_instances():
    a, c, lower, penalty = _instances(4000, seed=1)
    v, d, status, active = solve_speed_qp(ARRAY, a, c, lower, 1.0)  # warm-up, shapes
    assert v.shape == a.shape
    worst = 0.0
    for i in range(a.size):
        got = solve_speed_qp(SCALAR, a[i], c[i], lower[i], penalty[i])
        ref = _quadprog(a[i], c[i], lower[i], penalty[i])
        assert got[2] == QPStatus.OPTIMAL  # the slack keeps every instance feasible
        scale = 1.0 + abs(got[0]) + abs(ref[0])
        worst = max(worst, abs(got[0] - ref[0]) / scale, abs(got[1] - ref[1]) / (1 + abs(ref[1])))
    assert worst <= 1e-9, worst


def test_batched_equals_scalar():
    a, c, lower, penalty = _instances(500, seed=2)
    p = 37.0
    v, d, status, active = solve_speed_qp(ARRAY, a, c, lower, p)
    for i in range(0, 500, 7):
        sv, sd, ss, sa = solve_speed_qp(SCALAR, float(a[i]), float(c[i]), float(lower[i]), p)
        assert sv == pytest.approx(v[i], rel=1e-14, abs=1e-300)
        assert sd == pytest.approx(d[i], rel=1e-14, abs=1e-300)
        assert int(ss) == status[i] and int(sa) == active[i]


def test_hard_clf_matches_quadprog_and_reports_infeasibility():
    a, c, lower, _ = _instances(3000, seed=3)
    n_infeasible = 0
    for i in range(a.size):
        v, d, status, _ = solve_speed_qp(SCALAR, a[i], c[i], lower[i], math.inf)
        ref = _quadprog(a[i], c[i], lower[i], math.inf)
        if ref is None:
            n_infeasible += 1
            assert status == QPStatus.INFEASIBLE and math.isnan(v)
        else:
            assert status == QPStatus.OPTIMAL and d == 0.0
            assert abs(v - ref[0]) <= 1e-9 * (1 + abs(ref[0]))
    assert n_infeasible > 300  # the random set does exercise infeasibility
    v, _, status, _ = solve_speed_qp(SCALAR, 1.0, -1.0, 0.5, math.inf)  # v <= -1 and v >= 0.5
    assert status == QPStatus.INFEASIBLE and math.isnan(v)


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")
def test_matches_osqp_on_random_instances():
    a, c, lower, penalty = _instances(300, seed=4)
    for i in range(a.size):
        P = sparse.csc_matrix(np.diag([1.0, 2.0 * penalty[i]]))
        A = sparse.csc_matrix(np.array([[a[i], -1.0], [1.0, 0.0]]))
        solver = osqp.OSQP()
        solver.setup(P, np.zeros(2), A, np.array([-np.inf, lower[i]]),
                     np.array([c[i], np.inf]), verbose=False, eps_abs=1e-10, eps_rel=1e-10,
                     polishing=True, max_iter=200000)
        res = solver.solve()
        v, d, status, _ = solve_speed_qp(SCALAR, a[i], c[i], lower[i], penalty[i])
        assert status == QPStatus.OPTIMAL
        assert abs(v - res.x[0]) <= 1e-5 * (1 + abs(v)), (i, v, res.x)
        assert abs(d - res.x[1]) <= 1e-5 * (1 + abs(d)), (i, d, res.x)


def test_active_sets_are_reported():
    # unconstrained optimum v = 0 is feasible
    assert solve_speed_qp(SCALAR, 1.0, 1.0, -1.0, 10.0)[3] == ActiveConstraints.NONE
    # barrier forces v = 2
    v, d, _, act = solve_speed_qp(SCALAR, 0.0, 1.0, 2.0, 10.0)
    assert (v, d, act) == (2.0, 0.0, ActiveConstraints.BARRIER)
    # CLF wants v <= -1; slack takes part of it
    v, d, _, act = solve_speed_qp(SCALAR, 1.0, -1.0, -10.0, 10.0)
    assert v == pytest.approx(-20 / 21) and d == pytest.approx(1 / 21)
    assert act == ActiveConstraints.CLF
    # both: barrier v >= 1 against CLF v <= -1
    v, d, _, act = solve_speed_qp(SCALAR, 1.0, -1.0, 1.0, 10.0)
    assert (v, d) == (1.0, 2.0) and act == ActiveConstraints.CLF | ActiveConstraints.BARRIER


def test_non_finite_data_is_reported_not_hidden():
    v, d, status, _ = solve_speed_qp(SCALAR, math.nan, 1.0, 0.0, 10.0)
    assert status == QPStatus.INVALID and math.isnan(v)
    v, _, status, _ = solve_speed_qp(ARRAY, np.array([1.0, np.inf]), np.ones(2), np.zeros(2), 1.0)
    assert status.tolist() == [QPStatus.OPTIMAL, QPStatus.INVALID] and math.isnan(v[1])


def test_clf_derivative_includes_the_reference_rate():
    """With the hard CLF active, the filter's v_par makes dV/dt (finite differences along
    eta' = (eta2, eta3, v_par) with the reference moving in t) equal -c_V V exactly: the
    filter's L_f V must contain the reference's rate r3' for that to hold."""
    f = SpeedFilter(clf_rate=1.2, clf_coupling=0.7, slack_penalty=math.inf)
    ref = SpeedReference("0.4 + 0.3*sin(2*t)")

    def V(t, eta2, eta3):
        r2, r3, _ = ref(t, None, 0.0, eta2, eta3)
        e2, e3 = eta2 - r2, eta3 - r3
        return 0.5 * e2**2 + 0.5 * (e3 + 0.7 * e2) ** 2

    t, eta2, eta3 = 0.3, 0.9, 0.6  # far above the reference and the barrier
    sol = f(eta2, eta3, *ref(t, None, 0.0, eta2, eta3))
    assert ActiveConstraints.CLF in sol.active and ActiveConstraints.BARRIER not in sol.active
    v, h = sol.v_par, 1e-6
    numeric = (V(t + h, eta2 + h * eta3, eta3 + h * v)
               - V(t - h, eta2 - h * eta3, eta3 - h * v)) / (2 * h)
    assert numeric == pytest.approx(-1.2 * V(t, eta2, eta3), rel=1e-7)
    assert sol.clf == pytest.approx(V(t, eta2, eta3), rel=1e-14)


def test_barrier_bound_keeps_eta2_above_delta_on_the_boundary():
    f = SpeedFilter(barrier_delta=0.02, barrier_rates=(2.0, 3.0))
    sol = f(0.02, 0.0, -1.0, 0.0, 0.0)  # on b = 0, reference pulls below
    assert sol.barrier == 0.0 and sol.psi1 == 0.0
    assert sol.v_par >= 0.0 and ActiveConstraints.BARRIER in sol.active


def _track(filt, t_end=25.0, dt=0.005):
    """Classical RK4 on eta' = (eta2, eta3, kappa_eta) (fixed step: the k = 0 case is stiff)."""
    ref = SpeedReference("sin(t)")

    def rhs(t, z):
        r = ref(t, None, z[0], z[1], z[2])
        return np.array([z[1], z[2], filt(z[1], z[2], *r).v_par])

    ts = np.arange(0.0, t_end + dt / 2, dt)
    zs = np.empty((ts.size, 3))
    zs[0] = (0.0, 0.1, 0.0)
    for i, t in enumerate(ts[:-1]):
        z = zs[i]
        k1 = rhs(t, z)
        k2 = rhs(t + dt / 2, z + dt / 2 * k1)
        k3 = rhs(t + dt / 2, z + dt / 2 * k2)
        k4 = rhs(t + dt, z + dt * k3)
        zs[i + 1] = z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ts, zs.T


def test_tracks_sin_t_above_the_barrier_and_never_crosses_it():
    t, (_, eta2, _) = _track(SpeedFilter(barrier_delta=0.02))
    assert eta2.min() >= 0.02 - 1e-9
    assert eta2.min() <= 0.021  # the barrier is reached (sin(t) < 0 half the time)
    tracking = (np.sin(t) > 0.3) & (t > 10)
    assert np.abs(eta2 - np.sin(t))[tracking].max() <= 0.05
    # the paper's V (clf_coupling = 0; docs/mathematics.md section 2 item 2) is not a CLF:
    # eta2 drifts off the reference
    with pytest.warns(UserWarning, match="k = 0 is not a control Lyapunov function"):
        design = SpeedFilter(barrier_delta=0.02, clf_coupling=0.0)
    t0, (_, e0, _) = _track(design)
    assert np.abs(e0 - np.sin(t0))[(np.sin(t0) > 0.3) & (t0 > 10)].max() >= 0.5


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match="barrier_delta = 0: expected a number > 0"):
        SpeedFilter(barrier_delta=0)
    with pytest.raises(ValueError, match="clf_coupling = -1: expected a number >= 0"):
        SpeedFilter(clf_coupling=-1)
    with pytest.raises(ValueError, match=r"barrier_rates = 3: expected two rates \(c1, c2\)"):
        SpeedFilter(barrier_rates=3)
    with pytest.raises(ValueError, match=r"barrier_rates\[1\] = -2: expected a number > 0"):
        SpeedFilter(barrier_rates=(1, -2))
    with pytest.raises(ValueError, match="slack_penalty = 0: expected a number > 0"):
        SpeedFilter(slack_penalty=0)
    assert SpeedFilter(slack_penalty=math.inf).slack_penalty == math.inf


def test_undefined_reference_values_are_nan_for_one_time_and_many():
    ref = SpeedReference("sqrt(1 - t)", units="eta2")
    assert all(math.isnan(v) for v in ref.profile(2.0))
    assert all(math.isnan(v) for v in ref(2.0, None, 0.0, 0.5, 0.0))
    with np.errstate(invalid="ignore"):
        many = ref.profile(np.array([0.0, 2.0]))
    assert not math.isnan(float(many[0][0])) and math.isnan(float(many[0][1]))
