import json

import numpy as np
import pytest

from pathinvariant.results import atomic_output_dir, write_csv, write_json


def test_files_appear_only_on_success(tmp_path):
    out = tmp_path / "run"
    with atomic_output_dir(out) as stage:
        write_json(stage / "metrics.json", {"a": np.float64(1.5), "b": np.arange(3), "c": np.nan})
        assert not out.exists()
    data = json.loads((out / "metrics.json").read_text())
    assert data == {"a": 1.5, "b": [0, 1, 2], "c": None}
    assert [p.name for p in tmp_path.iterdir()] == ["run"]  # staging folder removed


def test_nothing_written_when_the_block_fails(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "old.txt").write_text("keep")
    with pytest.raises(RuntimeError, match="boom"):
        with atomic_output_dir(out) as stage:
            (stage / "metrics.json").write_text("{}")
            raise RuntimeError("boom")
    assert sorted(p.name for p in out.iterdir()) == ["old.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_out_must_be_a_folder(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(NotADirectoryError, match="exists and is not a folder"):
        with atomic_output_dir(f):
            pass


def test_csv_round_trip_and_shape_check(tmp_path):
    data = np.array([[0.1, 1.0 / 3.0], [2.0, -1e-17]])
    write_csv(tmp_path / "t.csv", ["t", "x"], data)
    back = np.loadtxt(tmp_path / "t.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(back, data)
    with pytest.raises(ValueError, match=r"expected \(N, 3\)"):
        write_csv(tmp_path / "u.csv", ["a", "b", "c"], data)


def test_a_new_run_replaces_the_old_folder_whole(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "plan_0.csv").write_text("from an earlier run")
    with atomic_output_dir(out) as stage:
        (stage / "metrics.json").write_text("{}")
    assert sorted(p.name for p in out.iterdir()) == ["metrics.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


@pytest.mark.parametrize("dtype", [np.float64, np.float32, np.int64])
def test_write_csv_writes_the_bytes_of_the_csv_module(tmp_path, dtype):
    import csv

    rng = np.random.default_rng(4)
    data = rng.normal(size=(300, 5)) * 10.0 ** rng.integers(-30, 30, size=(300, 5))
    if np.dtype(dtype).kind == "f":
        data[::7, 0], data[::11, 1], data[::13, 2] = np.nan, -np.inf, -0.0
        data[::17, 3] = 5e-324
    data = data.astype(dtype) if np.dtype(dtype).kind == "f" else rng.integers(
        -10**12, 10**12, size=(300, 5))
    columns = ["a", "b", "c", "d", "e"]
    write_csv(tmp_path / "fast.csv", columns, data)
    with open(tmp_path / "csv.csv", "w", encoding="utf-8", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(columns)
        writer.writerows(data.tolist())
    assert (tmp_path / "fast.csv").read_bytes() == (tmp_path / "csv.csv").read_bytes()
