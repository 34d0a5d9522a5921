"""`pathinvariant run` end to end on a short closed-loop run."""

import json

import numpy as np
import yaml
from PIL import Image

from pathinvariant.cli import main


def test_closed_loop_outputs_and_animation(tmp_path):
    out = tmp_path / "out"
    # 16 s: the start on the workspace edge is first driven out of the clearance margin
    # (issue 9, item 1); its plan is 7.6 m, on the path by ~10 s
    code = main(["run", "paper-circle-outside", "--out", str(out), "--duration", "16",
                 "--animate", "--frames", "12", "--no-progress"])
    metrics = json.loads((out / "metrics.json").read_text())
    assert code == 0 and metrics["converged"] and metrics["jumps"] == 1
    names = sorted(p.name for p in out.iterdir())
    assert names == ["animation.gif", "local_eta2.png", "local_overview.png", "local_speed.png",
                     "local_xi.png", "local_xi_log.png", "local_xy.png", "metrics.json",
                     "plan_0.csv", "scenario.yaml", "scene.png", "states.png",
                     "trajectory.csv"]
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["t", "j", "q"] and "omega" in header and "eta2" in header
    rows = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    assert rows[-1, 0] == 16.0 and set(np.unique(rows[:, 2])) == {0.0, 1.0}
    resolved = yaml.safe_load((out / "scenario.yaml").read_text())
    assert resolved["simulation"]["duration"] == 16.0  # --duration is what was run
    assert resolved["local_controller"]["tube"] == 0.2
    with Image.open(out / "animation.gif") as gif:
        assert gif.n_frames == 12


def test_a_rerun_from_the_written_scenario_repeats_the_run(tmp_path):
    first, second = tmp_path / "a", tmp_path / "b"
    main(["run", "paper-circle-center", "--out", str(first), "--duration", "3",
          "--no-figures", "--no-progress"])
    main(["run", str(first), "--out", str(second), "--no-figures",
          "--no-progress"])
    a = np.loadtxt(first / "trajectory.csv", delimiter=",", skiprows=1)
    b = np.loadtxt(second / "trajectory.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(a, b)
