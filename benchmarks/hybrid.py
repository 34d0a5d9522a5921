"""Overhead of the hybrid simulator per integrator step, against bare scipy / bare RK4.

Run:  PYTHONPATH=src python benchmarks/hybrid.py

Prints steps per second for
- a trivial flow (x' = -x, 6 states, no sets): bare ``RK45.step()`` loop, ``solve_ivp``,
  ``simulate`` (adaptive), and bare RK4 loop vs ``simulate`` (fixed step);
- the same flow with flow-set and jump-set indicators checked at every step;
- a right-hand side costing about 20 us (like the closed loop's);
- a bouncing ball with guards (jumps per second, event location included);
- a 13-state sampled-data system shaped like the closed loop (6 plant states, 7 memory
  states, one feedback evaluation per step, 2 jump guards), fixed-step RK4: the
  simulator's own cost per step (the total minus the system's work: 4 flow-map, 1
  feedback and the guard evaluations, timed alone), guard / indicator calls per step,
  and the ratio to a bare hand-written RK4 loop doing the same work.

Times are CPU time of this process (``time.process_time``), best of a few runs: on a
shared machine wall time also counts the time other processes run.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.integrate import RK45, solve_ivp

from pathinvariant.hybrid import HybridSystem, simulate
from pathinvariant.hybrid.examples import BouncingBall
from pathinvariant.hybrid.fixed_step import rk4_step

T_END = 20.0  # [s]
MAX_STEP = 0.01  # [s]
DT = 0.001  # [s]


def decay(t, x):
    return -x


class Decay(HybridSystem):
    """x' = -x, C = everything, D = empty (the defaults: no indicator calls)."""

    def flow_map(self, t, x):
        return -x


class DecayWithSets(Decay):
    """The same flow with (always true / always false) indicators evaluated per step."""

    def in_flow_set(self, t, x):
        return x[0] < 10.0

    def in_jump_set(self, t, x):
        return x[0] > 10.0


class Costly(Decay):
    """x' = -x plus about 20 us of work per evaluation."""

    def flow_map(self, t, x):
        y = x
        for _ in range(12):
            y = np.tanh(y)
        return -x + 0.0 * y


class SampledData(HybridSystem):
    """13 states (6 plant + 7 memory) like the closed loop; u held over each step.

    Indicators written out as the closed loop writes them (D = {any guard >= 0},
    C = {all guards <= 0}); guard and indicator calls are counted.
    """

    def __init__(self):
        self.guard_calls = 0
        self.indicator_calls = 0

    def feedback(self, t, z):
        return np.array([-z[5] - z[4], -z[3] - 0.1 * z[2]])

    def flow_map_with_input(self, t, z, u):
        dz = np.zeros_like(z)
        dz[:6] = (z[4], z[0] * 0.0 + 0.1, z[3], u[1], z[5], u[0])
        return dz

    def jump_guards(self, t, z):
        self.guard_calls += 1
        return np.array([z[0] - 1e3, t - 1e6])

    def in_jump_set(self, t, z):
        self.indicator_calls += 1
        return bool(np.any(self.jump_guards(t, z) >= 0.0))

    def in_flow_set(self, t, z):
        self.indicator_calls += 1
        return bool(np.all(self.jump_guards(t, z) <= 0.0))


class SampledDataGuardedSets(SampledData):
    """The same system with C declared by the same guards: flow_guards = jump_guards."""

    flow_guards = SampledData.jump_guards


def sampled_z0():
    z = np.zeros(13)
    z[:6] = (0.0, 0.0, 0.1, 0.05, 0.2, 0.0)
    return z


def system_work(system, steps):
    """Seconds per step of the system's own work: 4 F, 1 feedback, 1 guard call."""
    z = sampled_z0()
    fmap, fb, guards = system.flow_map_with_input, system.feedback, system.jump_guards
    start = time.process_time()
    for k in range(steps):
        t = k * SD_DT
        u = fb(t, z)
        fmap(t, z, u)
        fmap(t, z, u)
        fmap(t, z, u)
        fmap(t, z, u)
        guards(t, z)
    return (time.process_time() - start) / steps


def bare_sampled_rk4(system, steps):
    """Hand-written RK4 + sample-and-hold + one guard call per step (no bookkeeping)."""
    z = sampled_z0()
    fmap, fb, guards = system.flow_map_with_input, system.feedback, system.jump_guards
    h = SD_DT
    for k in range(steps):
        t = k * h
        u = fb(t, z)
        k1 = fmap(t, z, u)
        k2 = fmap(t + h / 2, z + h / 2 * k1, u)
        k3 = fmap(t + h / 2, z + h / 2 * k2, u)
        k4 = fmap(t + h, z + h * k3, u)
        z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        guards(t + h, z)
    return steps


SD_T_END = 5.0  # [s]
SD_DT = 0.001  # [s] (1 kHz; the closed loop runs at 100 Hz by default)


def sampled_data_case(rounds=7):
    """Interleaved rounds, best of each, in CPU time of this process (the machine's
    load varies from run to run and wall time counts the time others run)."""
    steps = round(SD_T_END / SD_DT)
    print(f" 13-state sampled data, 2 guards, fixed-step RK4, dt {SD_DT}, {steps} steps, "
          f"best of {rounds} interleaved rounds")
    variants = (("indicators C, D overridden", SampledData),
                ("flow_guards = jump_guards", SampledDataGuardedSets))
    best = {"work": np.inf, "bare": np.inf}
    calls = {}
    for _ in range(rounds):
        best["work"] = min(best["work"], system_work(SampledData(), steps))
        start = time.process_time()
        bare_sampled_rk4(SampledData(), steps)
        best["bare"] = min(best["bare"], (time.process_time() - start) / steps)
        for label, cls in variants:
            system = cls()
            start = time.process_time()
            sol = simulate(system, sampled_z0(), (0.0, SD_T_END), integrator="fixed",
                           dt=SD_DT, max_jumps=0)
            per = (time.process_time() - start) / sol.n_steps
            best[label] = min(best.get(label, np.inf), per)
            calls[label] = (system.guard_calls / sol.n_steps,
                            system.indicator_calls / sol.n_steps, sol.termination_cause.name)
    work, bare = best["work"], best["bare"]
    print(f"  system's own work (4 F + feedback + guards)  {1e6 * work:7.1f} us/step")
    print(f"  bare RK4 loop (same work, no bookkeeping)    {1e6 * bare:7.1f} us/step  "
          f"(arithmetic + loop {1e6 * (bare - work):5.1f} us/step)")
    for label, _ in variants:
        per = best[label]
        guards, indicators, cause = calls[label]
        print(f"  simulate, {label:<32s} {1e6 * per:7.1f} us/step  "
              f"simulator {1e6 * (per - work):5.1f} us/step  ratio to bare {per / bare:4.2f}  "
              f"guard calls/step {guards:.2f}  indicator calls/step {indicators:.2f}  ({cause})")


def best_of(fn, repeat=3):
    times = []
    for _ in range(repeat):
        start = time.process_time()
        result = fn()
        times.append(time.process_time() - start)
    return min(times), result


def bare_rk45(fun):
    solver = RK45(fun, 0.0, np.ones(6), T_END, max_step=MAX_STEP, rtol=1e-8, atol=1e-10)
    steps = 0
    while solver.status == "running":
        solver.step()
        steps += 1
    return steps


def bare_rk4(fun):
    x = np.ones(6)
    steps = round(T_END / DT)
    for k in range(steps):
        x, _ = rk4_step(fun, k * DT, x, DT)
    return steps


def line(label, seconds, steps, baseline=None):
    rate = steps / seconds
    text = f"  {label:<44s} {rate:10.0f} steps/s  {1e6 * seconds / steps:7.1f} us/step"
    if baseline is not None:
        text += f"  (overhead {1e6 * (seconds / steps - baseline):+6.1f} us/step)"
    print(text)
    return seconds / steps


def main(argv=None) -> int:
    argparse.ArgumentParser(description=__doc__.split("\n\n")[0]).parse_args(argv)
    print(f"x' = -x, 6 states, t in [0, {T_END}] s")
    print(" adaptive RK45, rtol 1e-8, atol 1e-10, max_step", MAX_STEP)
    s, n = best_of(lambda: bare_rk45(decay))
    base = line("bare RK45.step() loop", s, n)
    s, r = best_of(lambda: solve_ivp(decay, (0, T_END), np.ones(6), max_step=MAX_STEP,
                                     rtol=1e-8, atol=1e-10))
    line("solve_ivp", s, len(r.t) - 1, base)
    s, sol = best_of(lambda: simulate(Decay(), np.ones(6), (0, T_END), max_step=MAX_STEP))
    line("simulate (no sets)", s, sol.n_steps, base)
    s, sol = best_of(lambda: simulate(DecayWithSets(), np.ones(6), (0, T_END),
                                      max_step=MAX_STEP))
    line("simulate (C and D indicators every step)", s, sol.n_steps, base)
    s, sol = best_of(lambda: simulate(Decay(), np.ones(6), (0, T_END), max_step=MAX_STEP,
                                      output_dt=0.05))
    line("simulate (output_dt = 0.05)", s, sol.n_steps, base)

    print(" fixed-step RK4, dt", DT)
    s, n = best_of(lambda: bare_rk4(decay))
    base = line("bare rk4_step loop", s, n)
    s, sol = best_of(lambda: simulate(Decay(), np.ones(6), (0, T_END), integrator="fixed",
                                      dt=DT))
    line("simulate fixed (no sets)", s, sol.n_steps, base)
    s, sol = best_of(lambda: simulate(DecayWithSets(), np.ones(6), (0, T_END),
                                      integrator="fixed", dt=DT))
    line("simulate fixed (C and D indicators)", s, sol.n_steps, base)

    costly = Costly()
    start = time.process_time()
    for _ in range(2000):
        costly.flow_map(0.0, np.ones(6))
    cost = (time.process_time() - start) / 2000
    print(f" right-hand side costing {1e6 * cost:.1f} us per evaluation")
    s, n = best_of(lambda: bare_rk45(costly.flow_map), repeat=1)
    base = line("bare RK45.step() loop", s, n)
    s, sol = best_of(lambda: simulate(costly,
                                      np.ones(6), (0, T_END), max_step=MAX_STEP), repeat=1)
    line("simulate", s, sol.n_steps, base)

    print(" bouncing ball with guards, restitution 0.9, 300 jumps")
    ball = BouncingBall(restitution=0.9)
    s, sol = best_of(lambda: simulate(ball, [1.0, 0.0], (0, 100.0), max_jumps=300))
    print(f"  {sol.jump_count / s:10.0f} jumps/s  ({1e3 * s / sol.jump_count:.2f} ms/jump, "
          f"{sol.n_steps} steps, {sol.termination_cause.name})")

    sampled_data_case()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
