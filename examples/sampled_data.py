"""Path invariance under a zero-order hold: emulated kappa_0 against the sampled-data design.

Every run is ``pathinvariant.run`` on a scenario: the car starts on the path at the
nominal speed (Lemma 1 holds, so Algorithm 1 starts in kappa_0), kappa_0 is held over
each control period (``simulation.control_rate``), the plant is integrated at 1 ms
between samples (two clocks) and stored at that resolution (``output_dt: 0.001``), and
the run's Metrics give the largest distance to the path in the final window (the last
5 s of 25 s) at the control instants (``max_distance_at_samples``) and between them
(``max_distance_between_samples``).

- Sweep: control rate 10..400 Hz on the circle r = 1.5, the sinusoid y = sin x and the
  ellipse a = 3, b = 1.5, rotation 0.3, at 1 m/s, for ``emulation`` (the continuous law
  evaluated at the samples) and ``prediction`` (control/sampled.py), and ``prediction``
  through the steering servo of the actuator table (angle commands, 50 ms, 5 rad/s).
- Latency (``actuators.latency``): one whole sample and half a sample, compensated by
  prediction over the pending commands.
- Actuators (``--actuators``): the sampled design through the drive's speed loop
  (``speed_interface: speed``), the steering servo, and both, at 20 and 100 Hz.
- The paper's car: wheelbase 0.27 m, steering +-0.35 rad, 20 Hz, circle r = 1.7 m at
  0.1 and 1 m/s, its steering commanded by an angle through a servo (first-order lag
  50 ms, rate limit 5 rad/s), with and without the 1-degree steps of its packet; with
  the steps, the sampled design sends the grid angle nearest to its plan's
  (``steer_schedule: nearest``) or feeds the quantization's error back
  (``noise_shaping``, the default).

Usage::

    python examples/sampled_data.py [--quick] [--figure docs/figures/sampled-data.png]
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import pathinvariant as pi
from pathinvariant.scenarios import Scenario

CAR = {"wheelbase": 0.3, "max_steer": 0.6}  # the built-ins' car
PAPER_CAR = {"wheelbase": 0.27, "max_steer": 0.35}  # the paper's experimental car
PLANT_STEP = 0.001  # [s]
RATES = (10, 20, 50, 100, 200, 400)  # [Hz]
PATHS = {  # the three paths of issue 10 and the parameter of the start on each
    "circle r=1.5": ({"type": "circle", "radius": 1.5}, 0.0),
    "sinusoid y=sin x": ({"type": "sinusoid", "amplitude": 1.0, "wavenumber": 1.0,
                          "x_range": [0.0, 60.0]}, 1.0),
    "ellipse a=3 b=1.5 rot 0.3": ({"type": "ellipse", "a": 3.0, "b": 1.5, "rotation": 0.3},
                                  0.0),
}


def on_path_scenario(path: dict, lam: float, *, car: dict, speed: float, rate: float,
                     design: str, duration: float, actuators: dict | None = None) -> Scenario:
    """The scenario of one run: on the path at sigma(lam), heading along it, steering at
    its curvature, speed v_r; kappa_0 ``design`` held at ``rate`` [Hz]."""
    data = {"car": car, "path": path, "initial_state": {"position": [0.0, 0.0]},
            "local_controller": {"nominal_speed": speed, "sampled": design},
            "simulation": {"duration": duration, "control_rate": rate, "dt": PLANT_STEP,
                           "output_dt": PLANT_STEP},
            "actuators": actuators or {}}
    curve = Scenario.from_dict(data).build_path()
    p, d1 = curve.point(lam), curve.point(lam, 1)
    data["initial_state"] = {"position": [float(p[0]), float(p[1])],
                             "heading": math.atan2(float(d1[1]), float(d1[0])),
                             "steer": math.atan(float(curve.curvature(lam)) * car["wheelbase"])}
    return Scenario.from_dict(data)


def invariance(path: dict, lam: float, *, car: dict = CAR, speed: float = 1.0, rate: float,
               design: str, duration: float, actuators: dict | None = None) -> dict:
    """One run; the final window's distance to the path at and between the samples."""
    run = pi.run(on_path_scenario(path, lam, car=car, speed=speed, rate=rate, design=design,
                                  duration=duration, actuators=actuators))
    m = run.metrics
    if m.initial_mode != "kappa_0" or m.jumps:
        raise RuntimeError(f"expected a run in kappa_0 without jumps, got {m}")
    late = run.table["t"] >= m.final_window_start
    return {"rate": rate, "design": design, "speed": speed,
            "latency": (actuators or {}).get("latency", 0.0),
            "at_samples": m.max_distance_at_samples,
            "between_samples": m.max_distance_final_window,  # at the plant's resolution
            "termination": m.termination_cause, "min_speed": m.min_speed,
            "commands_deg": sorted({round(math.degrees(c), 4)
                                    for c in run.table["u2"][late]})[:8],
            "wall_s": run.timings.simulate}


SERVO = "servo 50 ms 5 rad/s"  # the servo of the sweep: the actuator table's (below)


def sweep(rates, duration: float) -> dict:
    results = {}
    for name, (path, lam) in PATHS.items():
        rows = []
        for rate in rates:
            for design, actuators in (("emulation", "ideal"), ("prediction", "ideal"),
                                      ("prediction", SERVO)):
                row = invariance(path, lam, rate=rate, design=design, duration=duration,
                                 actuators=ACTUATORS[actuators])
                row["actuators"] = actuators
                rows.append(row)
                print(f"{name:26s} {rate:5g} Hz {design:10s} {actuators:20s} at samples "
                      f"{row['at_samples']:.2e} m, between {row['between_samples']:.2e} m "
                      f"({row['wall_s']:.1f} s)", flush=True)
        results[name] = rows
    return results


def latency_table(duration: float) -> list:
    rows = []
    for name, (path, lam) in PATHS.items():
        for rate in (20, 100):
            for latency in (0.0, 1.0, 0.5):
                row = invariance(path, lam, rate=rate, design="prediction",
                                 duration=duration, actuators={"latency": latency})
                row["path"] = name
                rows.append(row)
                print(f"latency {latency:3g} sample(s) {name:26s} {rate:4g} Hz: between "
                      f"{row['between_samples']:.2e} m", flush=True)
    return rows


#: the actuators of the actuator table: the ideal car, the drive's speed loop (critically
#: damped, 0.2 s), the steering servo (50 ms lag, 5 rad/s), and both (the Ackermann command)
ACTUATORS = {
    "ideal": {},
    "speed loop 0.2 s": {"speed_interface": "speed", "speed_time_constant": 0.2},
    "servo 50 ms 5 rad/s": {"interface": "steer_angle", "steer_time_constant": 0.05,
                            "steer_rate_limit": 5.0},
    "servo + speed loop": {"interface": "steer_angle", "steer_time_constant": 0.05,
                           "steer_rate_limit": 5.0, "speed_interface": "speed",
                           "speed_time_constant": 0.2},
}


def actuator_table(duration: float) -> list:
    """The sampled design at 20 and 100 Hz on the three paths through each actuator."""
    rows = []
    for name, (path, lam) in PATHS.items():
        for rate in (20, 100):
            for label, actuators in ACTUATORS.items():
                row = invariance(path, lam, rate=rate, design="prediction",
                                 duration=duration, actuators=actuators)
                row.update(path=name, actuators=label)
                rows.append(row)
                print(f"{label:20s} {name:26s} {rate:4g} Hz: at samples "
                      f"{row['at_samples']:.2e} m, between {row['between_samples']:.2e} m",
                      flush=True)
    return rows


def paper_car(duration: float) -> list:
    """The paper's car on the circle r = 1.7 m at 20 Hz, at 0.1 and 1 m/s, its steering
    commanded by an angle through a servo (lag 50 ms, 5 rad/s), with and without the
    1-degree steps of its packet."""
    rows = []
    for step_deg in (0.0, 1.0):
        actuators = {"interface": "steer_angle", "steer_time_constant": 0.05,
                     "steer_rate_limit": 5.0, "steer_step_deg": step_deg}
        # with steps: emulation (nearest), the sampled design with either schedule
        designs = ((("emulation", None), ("prediction", None)) if not step_deg else
                   (("emulation", "nearest"), ("prediction", "nearest"),
                    ("prediction", "noise_shaping")))
        for speed, length in ((0.1, 4 * duration), (1.0, duration)):
            for design, schedule in designs:
                chosen = actuators if design == "emulation" or schedule is None else {
                    **actuators, "steer_schedule": schedule}
                row = invariance({"type": "circle", "radius": 1.7}, 0.0, car=PAPER_CAR,
                                 speed=speed, rate=20, design=design, duration=length,
                                 actuators=chosen)
                row.update(quantum_deg=step_deg, steer_schedule=schedule)
                rows.append(row)
                print(f"paper car r=1.7 {speed:g} m/s 20 Hz servo, quantum {step_deg:g} deg, "
                      f"{design:10s} {schedule or '':13s}: between "
                      f"{row['between_samples']:.2e} m, commands {row['commands_deg']}",
                      flush=True)
            # the Ackermann command: the speed through the drive's loop (0.2 s) too
            row = invariance({"type": "circle", "radius": 1.7}, 0.0, car=PAPER_CAR,
                             speed=speed, rate=20, design="prediction", duration=length,
                             actuators={**actuators, "speed_interface": "speed",
                                        "speed_time_constant": 0.2})
            row.update(quantum_deg=step_deg, speed_loop=0.2,
                       steer_schedule="noise_shaping" if step_deg else None)
            rows.append(row)
            print(f"paper car r=1.7 {speed:g} m/s 20 Hz servo + speed loop, quantum "
                  f"{step_deg:g} deg, prediction: between {row['between_samples']:.2e} m",
                  flush=True)
    return rows


def save_figure(results: dict, latency: list, file) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 4.6), layout="constrained")
    axes = fig.subplots(1, len(results), sharey=True)
    floor = 1e-16  # rounding: the circle reaches it
    for ax, (name, rows) in zip(axes, results.items(), strict=True):
        for design, actuators, color in (("emulation", "ideal", "tab:red"),
                                         ("prediction", "ideal", "tab:blue"),
                                         ("prediction", SERVO, "tab:purple")):
            mine = [r for r in rows
                    if r["design"] == design and r.get("actuators", "ideal") == actuators]
            rates = [r["rate"] for r in mine]
            label = design if actuators == "ideal" else f"{design} through the servo"
            ax.loglog(rates, [max(r["between_samples"], floor) for r in mine], "o-",
                      color=color, label=f"{label}: between samples (1 ms)")
            ax.loglog(rates, [max(r["at_samples"], floor) for r in mine], "x--",
                      color=color, alpha=0.6, label=f"{label}: at samples")
        late = [r for r in latency if r["path"] == name and r["latency"] == 1.0]
        ax.loglog([r["rate"] for r in late], [max(r["between_samples"], floor) for r in late],
                  "^", color="tab:green", markersize=8, fillstyle="none",
                  label="prediction, 1 sample latency compensated")
        ax.loglog([20, 100], [1e-6, 1e-8], "k_", markersize=16, markeredgewidth=2,
                  label="issue 10 target (20 Hz, 100 Hz)")
        ax.set_title(name)
        ax.set_xlabel("control rate [Hz]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("max distance to the path, last 5 s of 25 s [m]")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=8)
    fig.suptitle("Path invariance under a zero-order hold (pathinvariant.run), 1 m/s, "
                 f"plant at 1 ms; servo: angle commands, {SERVO[6:]}")
    fig.savefig(file, dpi=100)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="rates 20 and 100 Hz, 16 s runs")
    parser.add_argument("--figure", help="write the figure (PNG) here")
    parser.add_argument("--json", help="write every figure measured (JSON) here")
    parser.add_argument("--actuators", action="store_true",
                        help="only the actuator table (speed loop, servo, both)")
    parser.add_argument("--paper-car", action="store_true", dest="paper_car",
                        help="only the paper's car (with the speed loop too)")
    args = parser.parse_args(argv)
    tables = {"actuators": actuator_table, "paper_car": paper_car}
    only = [name for name in tables if getattr(args, name)]
    if only:
        rows = {name: tables[name](16.0 if args.quick else 25.0) for name in only}
        if args.json:
            with open(args.json, "w", encoding="utf-8") as out:
                json.dump(rows, out, indent=1)
        return 0
    rates = (20, 100) if args.quick else RATES
    duration = 16.0 if args.quick else 25.0
    results = {"sweep": sweep(rates, duration), "latency": latency_table(duration),
               "paper_car": paper_car(duration)}
    if args.figure:
        save_figure(results["sweep"], results["latency"], args.figure)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as out:
            json.dump(results, out, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
