"""read_run: settings, metrics and the snapshot index as pandas DataFrames; the plot helpers."""

import math

import numpy as np
import pytest

import pandas as pd  # required: run_pytest.cmake fails loudly without it

import sphmovie
from sphmovie import Run, read_run, read_snapshot


def test_read_run_frames(run_factory):
    d = run_factory(kind="dam_break")
    r = read_run(d)
    assert r.dir == d
    assert r.settings["metrics"]["kind"] == "dam_break"
    assert r.info["status"] == "completed" and r.status == "completed"
    assert r.setting("physics.gravity") == 9.81
    # metrics: a DataFrame with every column of metrics.csv, in order, as floats
    assert isinstance(r.metrics, pd.DataFrame)
    assert list(r.metrics.columns)[:3] == ["t", "dt", "steps"]
    assert "front_x" in r.metrics and len(r.metrics) == 31
    assert r.metrics["t"].iloc[-1] == pytest.approx(0.3)
    assert r.metrics["front_x"].iloc[-1] == pytest.approx(0.5 + 1.2 * 0.3)
    assert all(r.metrics.dtypes == np.float64)
    # the same values as the numpy reader
    np.testing.assert_array_equal(r.metrics["front_x"].to_numpy(), Run(d).metrics["front_x"])
    # index: file, t, step, frame, panel, path
    assert isinstance(r.index, pd.DataFrame)
    assert list(r.index.columns) == ["file", "t", "step", "frame", "panel", "path"]
    assert list(r.index.file) == ["00000.sphsnap", "00001.sphsnap"]
    assert list(r.index.t) == [0.0, 0.3]
    assert r.index.step.dtype == np.int64 and list(r.index.step) == [0, 3000]
    assert r.index.frame.dtype == bool and list(r.index.panel) == [False, True]
    # the index's paths and snapshot(i) read the same snapshot
    s = read_snapshot(r.index.path.iloc[-1])
    assert s.time == 0.3 and s.n == 5
    np.testing.assert_array_equal(r.snapshot(-1).p, s.p)
    # pandas' own tools work on them
    assert r.index[r.index.panel].t.tolist() == [0.3]
    assert r.metrics.set_index("t")["ekin"].loc[0.1] == pytest.approx(1.0)


def test_read_run_without_run_json(run_factory):
    """An interrupted run (no run.json yet) still gives its metrics and index."""
    r = read_run(run_factory(kind="bore", run_json=False))
    assert r.settings == {} and r.info == {} and r.status == "incomplete"
    assert "bore_x" in r.metrics
    assert len(r.index) == 2


def test_read_run_no_snapshots(run_factory):
    d = run_factory()
    (d / "snapshots" / "index.csv").unlink()
    r = read_run(d)
    assert len(r.index) == 0 and list(r.index.columns)[0] == "file"
    assert len(r.metrics) == 31


def test_read_run_bad_paths(tmp_path):
    with pytest.raises(FileNotFoundError):
        read_run(tmp_path / "nope")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="not a sphmovie run directory"):
        read_run(tmp_path / "empty")


def test_plot_helpers(run_factory):
    fig = sphmovie.plot_run(read_run(run_factory(kind="bore",
                                                 reference={"stoker_bore_speed": 3.0})))
    assert len(fig.axes) >= 2
    fig = sphmovie.plot_run(run_factory("dam", kind="dam_break"))  # a directory; tests/data
    assert len(fig.axes) >= 2
    fig = sphmovie.plot_energy(Run(run_factory("e", kind="none")))
    assert fig.axes and all(math.isfinite(v) for v in fig.axes[0].get_xlim())
    with pytest.raises(AttributeError):
        sphmovie.no_such_helper  # noqa: B018
