"""The paper's Fig. 1 argument, measured: hysteresis against chattering under noise.

A plain (non-hybrid) threshold "kappa_0 when dist < c n_c, kappa_1 otherwise" is not
robust: while the true distance is near c n_c, arbitrarily small measurement noise
makes the measured distance cross the threshold back and forth, and every crossing is a
switch (and every switch into kappa_1 a new plan). The hysteresis supervisor H_K enters
kappa_0 at c10 n_c and leaves it only at c0 n_c > c10 n_c, so noise smaller than the
band (c0 - c10) n_c cannot make it switch back.

This script runs one noisy scenario over several noise seeds with

- ``hysteresis``: the scenario's supervisor (c10 < c0), and
- ``plain c=...``: a plain threshold c10 = c0 = c (``SwitchingRule(hysteresis=False)``)
  at each edge of the hysteresis band (c = c10 and c = c0 by default), all other
  fields (heading and speed bands) as the scenario's,

and prints, per variant, the mode switches, jumps, replans, the distance to the path
after the last switch into kappa_0, the final distance, how many runs converged and
the wall time; then a one-line verdict computed from those numbers.

Run (from the repository root):

    PYTHONPATH=src python examples/noise_hysteresis.py
    PYTHONPATH=src python examples/noise_hysteresis.py --scenario paper-sinusoid \\
        --position 0.02 --heading 0.03 --seeds 8 --duration 15 --figure noise.png

"converged" is the library's strict criterion (in kappa_0 at the end and the *true*
distance <= 1e-6 m); with measurement noise kappa_0 acts on noisy positions, so the
true distance settles at the noise level (millimetres) and no noisy run "converges" in
that sense. The distance statistics say how close it stays.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time

import numpy as np

from pathinvariant.pipeline import run as run_algorithm_1
from pathinvariant.scenarios import Scenario, load_scenario
from pathinvariant.scenarios.assembly import build_closed_loop
from pathinvariant.supervisor.switching import LOCAL, SwitchingRule

#: Theorem 1: without noise a solution has at most two jumps; a run with more mode
#: switches than this is counted as chattering
NOISE_FREE_BOUND = 2


def noisy_scenario(base, *, position: float, heading: float, seed: int,
                   duration: float | None = None, control_rate: float | None = None,
                   steer: float = 0.0):
    """``base`` with measurement noise (standard deviations [m], [rad], [rad]) drawn
    from ``seed`` and, optionally, another duration [s] and sampling rate [Hz] of the
    fixed-step integrator (noise needs ``simulation.integrator: fixed``, the default).
    The result is validated again like a scenario file."""
    noise = base.noise.model_copy(update={"position": float(position),
                                          "heading": float(heading),
                                          "steer": float(steer), "seed": int(seed)})
    sim = {}
    if duration is not None:
        sim["duration"] = float(duration)
    if control_rate is not None:
        sim.update(dt=1.0 / float(control_rate), control_rate=None)
    update = {"noise": noise, "simulation": base.simulation.model_copy(update=sim)}
    return Scenario.from_dict(base.model_copy(update=update).resolved_dict(),
                              source=base.name or "scenario")


def plain_threshold(rule: SwitchingRule, c: float) -> SwitchingRule:
    """The plain threshold c10 = c0 = c of the paper's Fig. 1, other fields as ``rule``."""
    return dataclasses.replace(rule, c0=float(c), c10=float(c), hysteresis=False)


def distance_after_last_capture(run) -> np.ndarray:
    """True distance to the path [m] from the last switch into kappa_0 to the end
    (empty if the run does not end in kappa_0)."""
    q = run.table["q"]
    if q[-1] != LOCAL:
        return np.empty(0)
    changes = np.nonzero(q != LOCAL)[0]
    start = changes[-1] + 1 if len(changes) else 0
    return run.table["distance"][start:]


def run_once(scenario, rule: SwitchingRule | None = None) -> dict:
    """One closed-loop run (``rule=None``: the scenario's hysteresis); its record."""
    clock = time.perf_counter()
    run = run_algorithm_1(scenario, rule=rule)
    wall = time.perf_counter() - clock
    m = run.metrics
    after = distance_after_last_capture(run)
    in_local = run.table["distance"][run.table["q"] == LOCAL]
    return {
        "seed": scenario.noise.seed,
        "switches": m.mode_switches,
        "jumps": m.jumps,
        "replans": m.replans,
        "termination": m.termination_cause,
        "end_time": m.duration,
        "final_mode": m.final_mode,
        "after_min": float(after.min()) if len(after) else float("nan"),
        "after_median": float(np.median(after)) if len(after) else float("nan"),
        "after_max": float(after.max()) if len(after) else float("nan"),
        "max_in_local": float(in_local.max()) if len(in_local) else float("nan"),
        "final_distance": m.final_distance,
        "converged": m.converged,
        "min_clearance": m.min_obstacle_clearance,
        "wall_s": wall,
        "run": run,
    }


def summarize(records: list[dict]) -> dict:
    """Statistics of one variant over its seeds."""
    switches = [r["switches"] for r in records]
    return {
        "runs": len(records),
        "switches_min": min(switches),
        "switches_median": statistics.median(switches),
        "switches_max": max(switches),
        "switches_mean": statistics.fmean(switches),
        "chattering": sum(n > NOISE_FREE_BOUND for n in switches),
        "jumps_total": sum(r["jumps"] for r in records),
        "replans_total": sum(r["replans"] for r in records),
        "truncated": sum(r["termination"] != "t_end" for r in records),
        "ended_local": sum(r["final_mode"] == "kappa_0" for r in records),
        "after_min": float(np.nanmin([r["after_min"] for r in records])),
        "after_median": float(np.nanmedian([r["after_median"] for r in records])),
        "after_max": float(np.nanmax([r["after_max"] for r in records])),
        "final_max": max(r["final_distance"] for r in records),
        "local_max": float(np.nanmax([r["max_in_local"] for r in records])),
        "converged": sum(r["converged"] for r in records),
        "min_clearance": min(r["min_clearance"] for r in records),
        "wall_s": sum(r["wall_s"] for r in records),
    }


def experiment(base, *, seeds, position: float, heading: float, duration: float,
               control_rate: float | None = None, plain: tuple[float, ...] | None = None,
               steer: float = 0.0) -> dict:
    """Run every variant over every seed; ``{label: [record, ...]}``.

    ``plain`` are the thresholds c of the plain variants (default: the scenario's c10
    and c0, the two edges of its hysteresis band).
    """
    sup = base.supervisor
    plain = (sup.c10, sup.c0) if plain is None else tuple(plain)
    results: dict[str, list[dict]] = {"hysteresis": []}
    for c in plain:
        results[f"plain c={c:g}"] = []
    for seed in seeds:
        scenario = noisy_scenario(base, position=position, heading=heading, seed=seed,
                                  duration=duration, control_rate=control_rate,
                                  steer=steer)
        hysteresis = build_closed_loop(scenario).rule
        results["hysteresis"].append(run_once(scenario))
        for c in plain:
            results[f"plain c={c:g}"].append(run_once(scenario, plain_threshold(hysteresis, c)))
    return results


def verdict(summaries: dict, *, leave_distance: float, position_noise: float) -> str:
    """One line, from the numbers: does hysteresis stay within Theorem 1's noise-free
    bound (two switches) where a plain threshold chatters (more than two)?"""
    hyst = summaries["hysteresis"]
    plains = {k: v for k, v in summaries.items() if k != "hysteresis"}
    worst_label, worst = max(plains.items(), key=lambda kv: (kv[1]["chattering"],
                                                             kv[1]["switches_mean"]))
    plain_text = (f"{worst_label}: more than {NOISE_FREE_BOUND} switches in "
                  f"{worst['chattering']} of {worst['runs']} runs, up to "
                  f"{worst['switches_max']}, mean {worst['switches_mean']:.1f}")
    if worst["chattering"] == 0:
        return (f"VERDICT: NOT shown with these settings: no plain threshold chattered "
                f"({plain_text}); the threshold must be crossed while the noise is active "
                "and comparable to the approach per sample.")
    if hyst["chattering"] == 0:
        return (f"VERDICT: hysteresis stays bounded (at most {hyst['switches_max']} "
                f"switch(es) in each of {hyst['runs']} noisy runs); the plain threshold "
                f"chatters ({plain_text}).")
    margin = leave_distance - hyst["local_max"]
    return (f"VERDICT: only partly shown: the plain threshold chatters ({plain_text}), but "
            f"hysteresis also exceeded {NOISE_FREE_BOUND} switches in {hyst['chattering']} "
            f"run(s) (up to {hyst['switches_max']}, mean {hyst['switches_mean']:.1f}): under "
            f"kappa_0 the true distance reached {hyst['local_max']:.3f} m, only "
            f"{margin:.3f} m = {margin / position_noise:.1f} noise std below c0 n_c = "
            f"{leave_distance:.3f} m.")


def print_table(summaries: dict, *, file=sys.stdout) -> None:
    head = (f"{'variant':<16s} {'runs':>4s} {'switches min/med/max':>21s} {'mean':>5s} "
            f"{'>' + str(NOISE_FREE_BOUND):>3s} {'jumps':>5s} "
            f"{'replans':>7s} {'cut':>3s} {'end k0':>6s} "
            f"{'dist after capture min/med/max [m]':>35s} {'max in k0':>9s} {'final max [m]':>13s} "
            f"{'conv':>4s} {'clear [m]':>9s} {'wall [s]':>8s}")
    print(head, file=file)
    for label, s in summaries.items():
        sw = f"{s['switches_min']}/{s['switches_median']:g}/{s['switches_max']}"
        dist = f"{s['after_min']:.2e}/{s['after_median']:.2e}/{s['after_max']:.3f}"
        print(f"{label:<16s} {s['runs']:>4d} {sw:>21s} {s['switches_mean']:>5.1f} "
              f"{s['chattering']:>3d} {s['jumps_total']:>5d} "
              f"{s['replans_total']:>7d} {s['truncated']:>3d} {s['ended_local']:>6d} "
              f"{dist:>35s} {s['local_max']:>9.3f} {s['final_max']:>13.2e} {s['converged']:>4d} "
              f"{s['min_clearance']:>9.3f} {s['wall_s']:>8.2f}", file=file)


def save_figure(results: dict, file, *, seed_index: int) -> None:
    """Distance to the path (measured and true) and mode against time, one seed for
    every variant."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9.0, 2.4 * len(results)), layout="constrained")
    axes = fig.subplots(len(results), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (label, records) in zip(axes, results.items(), strict=True):
        record = records[seed_index]
        run = record["run"]
        t = run.solution.t
        q = run.table["q"]
        system = run.setup.system
        measured = [system.measurement(system.measured(ti, zi)).distance
                    for ti, zi in zip(t, run.solution.x, strict=True)]
        rule = run.setup.rule
        ax.fill_between(t, 0, 1, where=q == LOCAL, transform=ax.get_xaxis_transform(),
                        color="tab:blue", alpha=0.15, lw=0, step="post",
                        label=r"$\kappa_0$ active")
        ax.plot(t, measured, color="0.6", lw=0.7, label="measured distance")
        ax.plot(t, run.table["distance"], color="black", lw=1.4, label="true distance")
        ax.axhline(rule.enter_distance, color="tab:blue", ls="--", lw=1,
                   label=r"enter $\kappa_0$ ($c_{10} n_c$)" if rule.hysteresis
                   else r"threshold ($c_{10} = c_0$)")
        if rule.hysteresis:
            ax.axhline(rule.leave_distance, color="tab:purple", ls="--", lw=1,
                       label=r"leave $\kappa_0$ ($c_0 n_c$)")
        switches = t[np.flatnonzero(np.diff(q) != 0) + 1]
        # every switch as a red tick along the top, so a burst shows even at 25 s scale
        ax.vlines(switches, 0.9, 1.0, transform=ax.get_xaxis_transform(), color="tab:red",
                  lw=1.2, label="switch")
        if len(switches) > 2:  # a zoom on the burst: the mode against time
            lo, hi = switches.min() - 0.2, switches.max() + 0.2
            inset = ax.inset_axes([0.3, 0.4, 0.3, 0.42])
            window = (t >= lo) & (t <= hi)
            inset.step(t[window], q[window], where="post", color="tab:red", lw=1.2)
            inset.set_yticks([0, 1], [r"$\kappa_0$", r"$\kappa_1$"], fontsize=8)
            inset.set_xlim(lo, hi)
            inset.set_ylim(-0.2, 1.2)
            inset.tick_params(labelsize=7)
            inset.set_title(f"mode: {len(switches)} switches in {hi - lo:.1f} s", fontsize=8)
        ax.set_ylim(0, 1.6 * rule.tube)
        ax.set_ylabel("distance [m]")
        count = record["switches"]
        ax.set_title(f"{label}, noise seed {record['seed']}: {count} switch"
                     f"{'' if count == 1 else 'es'}, {record['replans']} replans", fontsize=10)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    fig.savefig(file, dpi=100)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", default="paper-sinusoid")
    parser.add_argument("--seeds", type=int, default=8, help="number of noise seeds")
    parser.add_argument("--position", type=float, default=0.02, help="std [m]")
    parser.add_argument("--heading", type=float, default=0.03, help="std [rad]")
    parser.add_argument("--duration", type=float, default=25.0, help="[s]")
    parser.add_argument("--control-rate", type=float, default=100.0, help="[Hz]")
    parser.add_argument("--plain", type=float, nargs="+", metavar="C",
                        help="thresholds of the plain variants (default: c10 and c0)")
    parser.add_argument("--per-seed", action="store_true", help="print every run")
    parser.add_argument("--figure", metavar="PNG",
                        help="distance/mode figure of the seed where the plain variants "
                             "switch most")
    args = parser.parse_args(argv)

    base = load_scenario(args.scenario)
    probe = noisy_scenario(base, position=args.position, heading=args.heading, seed=0,
                           duration=args.duration, control_rate=args.control_rate)
    setup = build_closed_loop(probe)
    print(f"{args.scenario}: tube n_c = {setup.tube:.3g} m, c10 = {base.supervisor.c10:g}, "
          f"c0 = {base.supervisor.c0:g} (enter {setup.rule.enter_distance:.3g} m, leave "
          f"{setup.rule.leave_distance:.3g} m); noise std position {args.position:g} m, "
          f"heading {args.heading:g} rad; {probe.simulation.integrator} integrator, control "
          f"{1 / probe.simulation.step:g} Hz; {args.duration:g} s; noise seeds "
          f"0..{args.seeds - 1}; planner seed {base.planner.seed}")
    results = experiment(base, seeds=range(args.seeds), position=args.position,
                         heading=args.heading, duration=args.duration,
                         control_rate=args.control_rate,
                         plain=None if args.plain is None else tuple(args.plain))
    if args.per_seed:
        for label, records in results.items():
            for r in records:
                print(f"  {label:<16s} seed {r['seed']}: {r['switches']:2d} switches, "
                      f"{r['replans']:2d} replans, {r['termination']} at "
                      f"{r['end_time']:5.2f} s, final {r['final_mode']} "
                      f"{r['final_distance']:.2e} m")
    summaries = {label: summarize(records) for label, records in results.items()}
    print_table(summaries)
    print(f"switches: mode changes q 0<->1 per run; >{NOISE_FREE_BOUND}: runs with more "
          f"switches than Theorem 1's noise-free bound (chattering); jumps also count "
          "replans of an overdue plan; "
          "cut: runs stopped before the horizon by the closed loop's max_jumps (their "
          "counts are lower bounds); end k0: runs ending in kappa_0; dist after capture: "
          "true distance from the last switch into kappa_0 to the end; max in k0: largest "
          "true distance under kappa_0 [m]")
    print(verdict(summaries, leave_distance=setup.rule.leave_distance,
                  position_noise=args.position))
    if args.figure:
        plain_switches = [sum(records[i]["switches"] for label, records in results.items()
                              if label != "hysteresis") for i in range(args.seeds)]
        save_figure(results, args.figure, seed_index=int(np.argmax(plain_switches)))
        print(f"figure -> {args.figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
