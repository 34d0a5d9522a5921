"""A run that streams its trajectory to its output folder gives the folder and the
metrics of the same run held in memory (the in-memory run is the oracle), holds one
chunk at a time, and leaves nothing half-written when it is interrupted."""

import dataclasses
import filecmp
import math

import numpy as np
import pytest

import pathinvariant as pi
from pathinvariant.analysis.metrics import COLUMNS, measure, measure_chunks
from pathinvariant.cli import main
from pathinvariant.results import INCOMPLETE, read_table, read_trajectory, run_folder
from pathinvariant.scenarios import ScenarioError

#: metrics that are wall-clock times, not properties of the arc
WALL_CLOCK = {"planner_time", "shortcut_time"}


def _assert_same_metrics(a, b, atol=1e-12):
    for name, va in a.to_dict().items():
        vb = getattr(b, name)
        if name in WALL_CLOCK:
            continue
        if isinstance(va, float) and isinstance(vb, float):
            assert vb == pytest.approx(va, rel=1e-12, abs=atol), name
        else:
            assert va == vb, name


def test_a_streamed_run_writes_the_folder_of_the_run_in_memory(tmp_path):
    # kappa_1, one plan, one switch into kappa_0; the circle's distance is closed-form,
    # so every value of every row is the same to the last bit
    memory = pi.run("paper-circle-center", duration=12.0)
    memory.save(tmp_path / "memory", figures=False)
    streamed = pi.run("paper-circle-center", duration=12.0, out=tmp_path / "streamed",
                      figures=False, chunk_rows=97)
    assert streamed.table is None and streamed.folder == tmp_path / "streamed"
    assert memory.metrics.jumps == 1 and memory.metrics.samples == 1202
    _assert_same_metrics(memory.metrics, streamed.metrics)
    assert filecmp.cmp(tmp_path / "memory" / "trajectory.csv",
                       tmp_path / "streamed" / "trajectory.csv", shallow=False)
    assert filecmp.cmp(tmp_path / "memory" / "plan_0.csv",
                       tmp_path / "streamed" / "plan_0.csv", shallow=False)
    assert sorted(p.name for p in (tmp_path / "streamed").iterdir()) == [
        "metrics.json", "plan_0.csv", "scenario.yaml", "trajectory.csv"]
    again = pi.load_run(tmp_path / "streamed")
    _assert_same_metrics(memory.metrics, again.metrics)


def test_the_same_metrics_on_a_path_whose_distance_is_iterated(tmp_path):
    # the sinusoid's projection iterates over a batch: its last bits depend on the chunk
    memory = pi.run("paper-sinusoid", duration=15.0)
    streamed = pi.run("paper-sinusoid", duration=15.0, out=tmp_path / "s", figures=False,
                      chunk_rows=256)
    _assert_same_metrics(memory.metrics, streamed.metrics)
    table = read_table(tmp_path / "s" / "trajectory.csv")
    for name in COLUMNS:
        np.testing.assert_allclose(table[name], memory.table[name], rtol=0, atol=1e-12,
                                   equal_nan=True, err_msg=name)


def test_an_adaptive_run_streams_its_inputs_too(tmp_path):
    settings = {"simulation.integrator": "adaptive", "simulation.output_dt": 0.05,
                "simulation.control_rate": None}
    memory = pi.run("local-sinusoid", duration=4.0, settings=settings)
    streamed = pi.run("local-sinusoid", duration=4.0, settings=settings, out=tmp_path / "a",
                      figures=False, chunk_rows=16)
    _assert_same_metrics(memory.metrics, streamed.metrics)
    table = read_table(tmp_path / "a" / "trajectory.csv")
    np.testing.assert_allclose(table["u1"], memory.table["u1"], rtol=0, atol=1e-12)
    assert np.isfinite(table["u2"]).all()


@pytest.mark.parametrize("cuts", [[1], [1, 2, 3], [500, 501], [7, 300, 301, 302, 900]])
def test_measuring_in_chunks_is_measuring_at_once(cuts):
    # cuts next to the jump (pre- and post-jump samples in different chunks) included
    run = pi.run("paper-circle-outside", duration=10.0)
    jump = int(run.solution.jump_indices[0])
    cuts = sorted({c for c in cuts + [jump, jump + 1] if c < len(run.table["t"])})
    chunks = [{c: v[a:b] for c, v in run.table.items()}
              for a, b in zip([0, *cuts], [*cuts, None], strict=True)]
    from pathinvariant.analysis.metrics import arc_skeleton

    whole = measure(run.setup, run.solution, run.table, list(run.plans))
    parts = measure_chunks(run.setup, arc_skeleton(run.solution), chunks, list(run.plans))
    _assert_same_metrics(whole, parts, atol=0.0)
    assert whole.local_time > 0 and whole.jumps == 1


def test_figures_of_a_long_run_read_the_file_back_decimated(tmp_path):
    run = pi.run("paper-circle-center", duration=12.0)
    run.save(tmp_path / "m", figures=False)
    table = read_table(tmp_path / "m" / "trajectory.csv", max_rows=100)
    jump = int(run.solution.jump_indices[0])
    n = len(run.table["t"])
    # every 13th of the 1202 rows, the jump's two samples and the last row
    assert 90 <= len(table["t"]) <= 100 + 3
    # the last row and both samples of the jump are kept, in order
    assert table["t"][-1] == run.table["t"][-1]
    k = int(np.flatnonzero(np.diff(table["j"]))[0])
    assert (table["t"][k], table["t"][k + 1]) == (run.table["t"][jump],
                                                   run.table["t"][jump + 1])
    assert np.all(np.diff(table["t"]) >= 0) and n == 1202
    pi.run("paper-circle-center", duration=12.0, out=tmp_path / "f", chunk_rows=64)
    assert {"scene.png", "states.png"} <= {p.name for p in (tmp_path / "f").iterdir()}


class Interrupt:
    """progress(t) that presses Ctrl-C at t = 3 s."""

    def __call__(self, t):
        if t >= 3.0:
            raise KeyboardInterrupt


def test_an_interrupted_run_leaves_no_folder(tmp_path):
    out = tmp_path / "runs" / "long"
    with pytest.raises(KeyboardInterrupt):
        pi.run("paper-circle-center", duration=12.0, out=out, progress=Interrupt(),
               chunk_rows=32)
    assert not out.exists()
    assert list((tmp_path / "runs").iterdir()) == []  # no staging folder either


def test_an_interrupted_run_leaves_an_earlier_folder_as_it_was(tmp_path):
    out = tmp_path / "run"
    pi.run("local-sinusoid", duration=1.0, out=out, figures=False)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    with pytest.raises(KeyboardInterrupt):
        pi.run("paper-circle-center", duration=12.0, out=out, force=True,
               progress=Interrupt(), figures=False)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


def test_ctrl_c_in_the_cli_exits_130_with_one_line(tmp_path, capsys, monkeypatch):
    import pathinvariant.analysis.metrics as metrics

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(metrics, "measure_chunks", interrupted)  # during the metrics
    out = tmp_path / "out"
    assert main(["run", "local-sinusoid", "--out", str(out), "--duration", "1",
                 "--no-figures"]) == 130
    assert capsys.readouterr().err.splitlines() == [
        f"pathinvariant run: error: interrupted: {out} left as it was (nothing half-written)"]
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_a_staging_folder_is_marked_incomplete_until_the_run_is_whole(tmp_path):
    out = tmp_path / "out"
    with run_folder(out) as staging:
        assert (staging / INCOMPLETE).read_text().startswith("an unfinished run for")
        assert staging.parent == tmp_path and staging.name.startswith(".out.")
        (staging / "metrics.json").write_text("{}")
    assert [p.name for p in out.iterdir()] == ["metrics.json"]


def test_stream_true_needs_a_folder_and_memory_is_bounded_when_held():
    with pytest.raises(ScenarioError, match=r"simulation.stream = true: a streamed run "
                                            r"needs an output folder"):
        pi.run("local-sinusoid", duration=1.0, settings={"simulation.stream": True})
    with pytest.raises(ScenarioError) as info:
        pi.run("local-sinusoid", duration=30.0, settings={"limits.samples": 1000})
    assert info.value.problems == [
        "simulation.duration = 30.0: 3,001 samples held in memory (output_dt = 0.01 s, "
        "~3.6 MB) exceed limits.samples = 1,000; raise simulation.output_dt or "
        "limits.samples, or stream it to a folder (run --out DIR, "
        "pathinvariant.run(..., out=DIR))"]


def test_stream_false_holds_a_run_with_a_folder_in_memory(tmp_path):
    run = pi.run("local-sinusoid", duration=1.0, out=tmp_path / "o", figures=False,
                 settings={"simulation.stream": False})
    assert run.table is not None and run.solution is not None
    assert len(next(read_trajectory(tmp_path / "o" / "trajectory.csv"))["t"]) == 101


def test_a_broken_trajectory_is_refused_with_its_row(tmp_path):
    run = pi.run("local-sinusoid", duration=1.0, out=tmp_path / "o", figures=False)
    file = tmp_path / "o" / "trajectory.csv"
    lines = file.read_text().splitlines(keepends=True)
    lines[5] = "nan" + lines[5][lines[5].index(","):]
    file.write_text("".join(lines))
    with pytest.raises(ValueError, match=r"trajectory.csv: row 5: a time or state that is "
                                         r"not a finite number"):
        list(read_trajectory(file))
    assert math.isfinite(run.metrics.final_distance)
    assert dataclasses.is_dataclass(run)


@pytest.mark.parametrize("chunk_rows", [4096, 40])
def test_a_run_of_one_chunk_is_measured_from_memory_as_from_its_file(tmp_path, monkeypatch,
                                                                     chunk_rows):
    import pathinvariant.results as results

    seen = []
    chunks = results.TrajectoryWriter.chunks

    def compared(self):
        held = list(chunks(self))
        seen.append((held, list(read_trajectory(self.file, chunk_rows=self.chunk_rows)),
                     bool(self._held)))
        return iter(held)

    monkeypatch.setattr(results.TrajectoryWriter, "chunks", compared)
    pi.run("paper-sinusoid", duration=1.0, out=tmp_path / "o", figures=False,
           chunk_rows=chunk_rows)
    [(held, read, one_chunk)] = seen
    assert one_chunk == (chunk_rows == 4096)
    assert len(held) == len(read) == (1 if chunk_rows == 4096 else 3)
    assert np.isnan(read[0]["eta2_ref"]).any()  # kappa_1's samples: NaN in memory and file
    for mine, theirs in zip(held, read, strict=True):
        assert list(mine) == list(theirs)
        for name in mine:
            assert mine[name].tobytes() == theirs[name].tobytes(), name
