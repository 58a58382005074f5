"""Stoker's profile (python/sphmovie/stoker.py) against the solution sphmovie solves (the values
of tests/unit/test_analytic.cpp: h0 = 1 m, h1 = 0.1 m give h2 = 0.39617 m, S = 3.1051 m/s,
u2 = 2.3214 m/s), and the SPH surface of a known particle layout."""

import math

import numpy as np
import pytest

from sphmovie.snapshot import Snapshot
from sphmovie.stoker import Stoker, plateau_depth, surface_profile

H2, S = 0.39617481679944294, 3.105133650668214


def test_reservoir_depth_follows_from_the_intermediate_state():
    st = Stoker.from_intermediate(0.1, H2, S, 0.4)
    assert st.h0 == pytest.approx(1.0, abs=1e-9)
    assert st.u2 == pytest.approx(2.3214, abs=1e-4)
    assert st.u2 == pytest.approx(2 * (math.sqrt(9.81 * st.h0) - st.c2), abs=1e-12)


def test_profile_pieces():
    st = Stoker.from_intermediate(0.1, H2, S, 0.4)
    t = 0.2
    c0 = math.sqrt(9.81)
    x = np.array([0.4 - c0 * t - 0.01, 0.4, st.fan_tail(t) + 0.01, st.bore(t) - 0.01,
                  st.bore(t) + 0.01])
    h = st.depth(x, t)
    assert h[0] == 1.0  # still reservoir
    assert h[1] == pytest.approx(4 * 9.81 / (9 * 9.81))  # fan at the gate: (2 c0)^2 / (9 g)
    assert h[2] == h[3] == H2
    assert h[4] == 0.1
    # continuous at the fan's tail, a jump at the bore
    tail = st.fan_tail(t)
    assert st.depth(np.array([tail - 1e-9]), t)[0] == pytest.approx(H2, abs=1e-6)
    np.testing.assert_array_equal(st.depth(np.array([0.3, 0.5]), 0.0), [1.0, 0.1])


def _columns(heights, dx=0.01):
    xs, ys = [], []
    for k, h in enumerate(heights):
        y = h - 0.5 * dx
        while y > 0:
            xs.append((k + 0.5) * dx)
            ys.append(y)
            y -= dx
    n = len(xs)
    z = np.zeros(n)
    return Snapshot(time=0.4, step=0, dx=dx, boundary_spacing=dx / 2, rho0=1000.0,
                    bounds=(0.0, 0.0, len(heights) * dx, 1.0), case_name="bore", title="",
                    x=np.array(xs), y=np.array(ys), u=z, v=z, p=z, rho=z + 1000.0,
                    kind=np.zeros(n, dtype=np.uint8))


def test_surface_and_plateau_depth():
    st = Stoker.from_intermediate(0.1, H2, S, 0.4)
    lo, hi = st.plateau(0.4)
    assert lo == pytest.approx(0.4 + (st.u2 - st.c2) * 0.4 + 0.1)
    assert hi == pytest.approx(0.4 + S * 0.4 - H2)
    # a surface at 0.30 m everywhere except 0.36 m over the plateau window
    xc = (np.arange(200) + 0.5) * 0.01
    heights = np.where((xc >= lo) & (xc <= hi), 0.36, 0.30)
    s = _columns(heights)
    xs, eta = surface_profile(s)
    np.testing.assert_allclose(xs, xc)
    np.testing.assert_allclose(eta, heights, atol=1e-12)
    assert plateau_depth(s, st) == pytest.approx(0.36)
    # before the bore has run one depth past the fan's tail there is no plateau
    early = _columns(heights)
    early = Snapshot(**{**early.__dict__, "time": 0.05})
    assert math.isnan(plateau_depth(early, st))
