"""Run directories read back: metrics, run.json, the snapshot index, and the errors."""

import numpy as np
import pytest

from sphmovie import Run, SnapshotEntry


def test_reads_a_run_directory(run_factory):
    d = run_factory()
    run = Run(d)
    m = run.metrics
    assert list(m)[:3] == ["t", "dt", "steps"] and "front_x" in m
    assert all(isinstance(c, np.ndarray) and c.dtype == float for c in m.values())
    assert m["t"].size == 31 and m["t"][-1] == pytest.approx(0.3)
    assert run.info["status"] == "completed" and run.status == "completed"
    assert run.kind == "dam_break"
    assert run.index == [SnapshotEntry("00000.sphsnap", 0.0, 0, True, False),
                         SnapshotEntry("00001.sphsnap", 0.3, 3000, True, True)]
    assert len(run) == 2
    assert run.snapshot(1).n == 5 and run.snapshot(-1).time == 0.3
    assert [s.time for s in run] == [0.0, 0.3]
    assert [s.time for s in run.snapshots(panels=True)] == [0.3]
    assert run.snapshot_at(0.2).time == 0.3
    assert run.case == d / "case.toml" and run.case.is_file()
    assert run.setting("physics.gravity") == 9.81
    assert run.setting("fluid.0.max") == [0.5, 0.5]
    assert run.setting("fluid.3.max", "none") == "none"
    assert run.column_width() == 0.5


def test_not_a_run_directory(tmp_path):
    with pytest.raises(ValueError, match="not a sphmovie run directory"):
        Run(tmp_path)
    with pytest.raises(FileNotFoundError, match="no such run directory"):
        Run(tmp_path / "missing")
    f = tmp_path / "file.txt"
    f.write_text("x")
    with pytest.raises(NotADirectoryError):
        Run(f)


def test_interrupted_run_without_run_json(run_factory):
    d = run_factory(kind="bore", run_json=False)
    # an interrupted append can leave half a record at the end
    with open(d / "metrics.csv", "a") as f:
        f.write("0.31,6e-05,3100,3.1")
    run = Run(d)
    assert run.metrics["t"].size == 31
    assert run.kind == "bore" and run.status == "incomplete"
    assert run.setting("physics.gravity", 9.81) == 9.81
    with pytest.raises(FileNotFoundError, match="run.json"):
        run.info


def test_damaged_metrics_row_names_file_and_line(run_factory):
    d = run_factory()
    lines = (d / "metrics.csv").read_text().splitlines()
    lines[3] = "0.02,1,2"
    (d / "metrics.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=r"metrics\.csv:4: 3 fields"):
        Run(d).metrics
    lines[3] = ",".join(["x"] * len(lines[0].split(",")))
    (d / "metrics.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=r"metrics\.csv:4: a field is not a number"):
        Run(d).metrics


def test_damaged_run_json(run_factory):
    d = run_factory()
    (d / "run.json").write_text("{")
    with pytest.raises(ValueError, match="run.json: not valid JSON"):
        Run(d).info


def test_damaged_snapshot_in_a_run(run_factory):
    d = run_factory()
    p = d / "snapshots" / "00001.sphsnap"
    p.write_bytes(p.read_bytes()[:-3])
    run = Run(d)
    assert run.snapshot(0).n == 4
    with pytest.raises(ValueError, match="00001.sphsnap: truncated"):
        list(run)


def test_reference_values(run_factory):
    run = Run(run_factory(reference={"column_width_a": 0.25, "stoker_h2": None,
                                     "flag": True}))
    assert run.reference("column_width_a") == 0.25 and run.column_width() == 0.25
    assert run.reference("stoker_h2") is None and run.reference("flag") is None
    assert run.reference("missing") is None
    assert Run(run_factory("noref")).reference("column_width_a") is None
    assert Run(run_factory("nojson", run_json=False)).column_width() == 0.5
