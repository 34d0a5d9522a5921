"""Path invariance under a zero-order hold: emulated kappa_0 against the sampled-data design.

The car starts on the path at the nominal speed and is driven by kappa_0 held over each
control period; the plant is integrated at 1 ms between samples (two clocks), and the
distance to the path is measured at that resolution after the run has settled, at the
control instants and between them (``max_distance_between_samples``).

- Sweep: control rate 10..400 Hz on the circle r = 1.5, the sinusoid y = sin x and the
  ellipse a = 3, b = 1.5, rotation 0.3, at 1 m/s, for ``emulation`` (the continuous law
  evaluated at the samples) and ``prediction`` (control/sampled.py).
- Latency: one whole sample and half a sample, compensated by prediction.
- The paper's car: wheelbase 0.27 m, steering +-0.35 rad, 20 Hz, circle r = 1.7 m at
  0.1 and 1 m/s, its steering commanded by an angle through a servo (first-order lag
  50 ms, rate limit 5 rad/s), with and without the 1-degree steps of its packet.

Usage::

    python examples/sampled_data.py [--quick] [--figure docs/figures/sampled-data.png]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

from pathinvariant.analysis.local_run import LocalClosedLoop
from pathinvariant.analysis.sampled import max_distance_between_samples
from pathinvariant.car import Car, State, SteeringServo
from pathinvariant.control import LocalController
from pathinvariant.control.sampled import SampledLocalController
from pathinvariant.hybrid import HybridSystem, simulate
from pathinvariant.paths import Circle, Ellipse, Sinusoid

CAR = Car(wheelbase=0.3, max_steer=0.6)  # the built-ins' car
PAPER_CAR = Car(wheelbase=0.27, max_steer=0.35)  # the paper's experimental car
PLANT_STEP = 0.001  # [s]
RATES = (10, 20, 50, 100, 200, 400)  # [Hz]


def paths() -> dict:
    """The three paths of issue 10 and the parameter of the start on each."""
    return {
        "circle r=1.5": (Circle(1.5), 0.0),
        "sinusoid y=sin x": (Sinusoid(1.0, 1.0, x_range=(0.0, 60.0)), 1.0),
        "ellipse a=3 b=1.5 rot 0.3": (Ellipse(3.0, 1.5, rotation=0.3), 0.0),
    }


def start_on_path(car: Car, path, lam: float) -> np.ndarray:
    """On the path at sigma(lam), heading along it, steering at its curvature, speed v_r."""
    p, d1 = path.point(lam), path.point(lam, 1)
    steer = math.atan(float(path.curvature(lam)) * car.wheelbase)
    return np.array([p[0], p[1], math.atan2(d1[1], d1[0]), steer, 0.0, 0.0])


def invariance(car, path, lam0, *, speed: float, rate: float, design: str,
               latency_samples: float = 0.0, duration: float = 25.0,
               since: float = 15.0) -> dict:
    """One run; the distance to the path after ``since`` [s] at and between samples."""
    period = 1.0 / rate
    k0 = LocalController(car, path, speed)
    controller = k0 if design == "emulation" else SampledLocalController(
        k0, period, latency=latency_samples * period)
    started = time.perf_counter()
    sol = simulate(LocalClosedLoop(controller, 0.8 * path.max_tube(car)),
                   start_on_path(car, path, lam0), (0.0, duration), max_jumps=0,
                   integrator="fixed", dt=PLANT_STEP, control_period=period,
                   control_delay=latency_samples * period)
    distance = np.asarray(path.distance(sol.x[:, : State.HEADING]))
    error = max_distance_between_samples(sol.t, distance, period, since=since)
    return {"rate": rate, "design": design, "latency": latency_samples, "speed": speed,
            "at_samples": error.at_samples, "between_samples": error.between_samples,
            "termination": sol.termination_cause.value,
            "min_speed": float(speed + sol.x[:, State.SPEED_OFFSET].min()),
            "wall_s": time.perf_counter() - started}


def sweep(rates, duration: float, since: float) -> dict:
    results = {}
    for name, (path, lam0) in paths().items():
        rows = []
        for rate in rates:
            for design in ("emulation", "prediction"):
                rows.append(invariance(CAR, path, lam0, speed=1.0, rate=rate, design=design,
                                       duration=duration, since=since))
                print(f"{name:26s} {rate:5g} Hz {design:10s} at samples "
                      f"{rows[-1]['at_samples']:.2e} m, between {rows[-1]['between_samples']:.2e}"
                      f" m ({rows[-1]['wall_s']:.1f} s)", flush=True)
        results[name] = rows
    return results


def latency_table(duration: float, since: float) -> list:
    rows = []
    for name, (path, lam0) in paths().items():
        for rate in (20, 100):
            for latency in (0.0, 1.0, 0.5):
                row = invariance(CAR, path, lam0, speed=1.0, rate=rate, design="prediction",
                                 latency_samples=latency, duration=duration, since=since)
                row["path"] = name
                rows.append(row)
                print(f"latency {latency:3g} sample(s) {name:26s} {rate:4g} Hz: between "
                      f"{row['between_samples']:.2e} m", flush=True)
    return rows


class ServoLoop(HybridSystem):
    """The extended car whose steering follows an angle command through a servo."""

    def __init__(self, controller, car: Car, servo: SteeringServo, nominal_speed: float):
        self.controller, self.car, self.servo, self.v_r = controller, car, servo, nominal_speed

    def feedback(self, t, x):
        return np.array(self.controller(t, x))

    def flow_map_with_input(self, t, x, u):
        return self.car.servo_rhs(x, float(u[0]), float(u[1]), self.v_r, self.servo)


class EmulatedAngleCommand:
    """ZOH emulation through a servo: command x4 + tau u2 (so that x4' = u2 at first),
    quantized by the servo."""

    def __init__(self, k0: LocalController, servo: SteeringServo):
        self.k0, self.servo = k0, servo

    def __call__(self, t, x):
        u1, u2 = self.k0(t, x)
        angle = x[State.STEER] + self.servo.time_constant * u2
        return u1, self.servo.command(angle, self.k0.car.max_steer)


def paper_car(duration_fast: float, since_fast: float) -> list:
    """The paper's car on the circle r = 1.7 m at 20 Hz, at 0.1 and 1 m/s: ideal
    actuators, and a servo (lag 50 ms, 5 rad/s, 1-degree commands)."""
    path, period = Circle(1.7), 0.05
    rows = []
    for quantum in (0.0, math.radians(1.0)):
        servo = SteeringServo(time_constant=0.05, rate_limit=5.0, quantum=quantum)
        for speed, duration, since in ((0.1, 6 * duration_fast, 6 * since_fast),
                                       (1.0, duration_fast, since_fast)):
            k0 = LocalController(PAPER_CAR, path, speed)
            for design in ("emulation", "prediction"):
                controller = (EmulatedAngleCommand(k0, servo) if design == "emulation" else
                              SampledLocalController(k0, period, servo=servo))
                sol = simulate(ServoLoop(controller, PAPER_CAR, servo, speed),
                               start_on_path(PAPER_CAR, path, 0.0), (0.0, duration),
                               max_jumps=0, integrator="fixed", dt=PLANT_STEP,
                               control_period=period)
                distance = np.asarray(path.distance(sol.x[:, : State.HEADING]))
                error = max_distance_between_samples(sol.t, distance, period, since=since)
                late = sol.t >= since
                row = {"speed": speed, "design": design, "quantum_deg": math.degrees(quantum),
                       "at_samples": error.at_samples, "between_samples": error.between_samples,
                       "commands_deg": sorted({round(math.degrees(c), 4)
                                               for c in sol.u[late, 1]})[:8]}
                rows.append(row)
                print(f"paper car r=1.7 {speed:g} m/s 20 Hz servo, quantum "
                      f"{row['quantum_deg']:g} deg, {design:10s}: between "
                      f"{row['between_samples']:.2e} m, commands {row['commands_deg']}",
                      flush=True)
    return rows


def save_figure(results: dict, file) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 3.8), layout="constrained")
    axes = fig.subplots(1, len(results), sharey=True)
    for ax, (name, rows) in zip(axes, results.items(), strict=True):
        for design, color in (("emulation", "tab:red"), ("prediction", "tab:blue")):
            mine = [r for r in rows if r["design"] == design]
            rates = [r["rate"] for r in mine]
            floor = 1e-16  # rounding: the circle reaches it
            ax.loglog(rates, [max(r["between_samples"], floor) for r in mine], "o-",
                      color=color, label=f"{design}: between samples (1 ms)")
            ax.loglog(rates, [max(r["at_samples"], floor) for r in mine], "x--",
                      color=color, alpha=0.6, label=f"{design}: at samples")
        ax.set_title(name)
        ax.set_xlabel("control rate [Hz]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("max distance to the path after 15 s [m]")
    axes[-1].legend(fontsize=7)
    fig.suptitle("Path invariance under a zero-order hold, 1 m/s, plant at 1 ms")
    fig.savefig(file, dpi=100)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="rates 20 and 100 Hz, 16 s runs")
    parser.add_argument("--figure", help="write the figure (PNG) here")
    parser.add_argument("--json", help="write every figure measured (JSON) here")
    args = parser.parse_args(argv)
    rates = (20, 100) if args.quick else RATES
    duration, since = (16.0, 10.0) if args.quick else (25.0, 15.0)
    results = {"sweep": sweep(rates, duration, since),
               "latency": latency_table(duration, since),
               "paper_car": paper_car(duration, since)}
    if args.figure:
        save_figure(results["sweep"], args.figure)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as out:
            json.dump(results, out, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
