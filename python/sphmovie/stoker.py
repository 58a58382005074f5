"""Stoker's wet-bed dam-break solution as a depth profile, and the SPH surface to compare with it.

The solution itself (h2, the bore speed S) is solved by sphmovie and written into run.json's
"reference" (stoker_h2, stoker_bore_speed, pond_depth, gate_x); here it is only laid out in x
for a time t (the reservoir depth follows from the fan: u2 = 2 (c0 - c2)): the still reservoir h0, the rarefaction fan h = (2 c0 - xi)^2 / (9 g)
with xi = (x - x0) / t, the intermediate state h2 between the fan's tail (u2 - c2) t and the
bore S t, and the still pond h1 beyond the bore.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .snapshot import Snapshot


@dataclass(frozen=True)
class Stoker:
    h0: float  # reservoir depth (m)
    h1: float  # pond depth (m)
    h2: float  # intermediate depth (m)
    speed: float  # bore speed S (m/s)
    x0: float  # gate (m)
    g: float = 9.81

    @classmethod
    def from_intermediate(cls, h1: float, h2: float, speed: float, x0: float,
                          g: float = 9.81) -> "Stoker":
        """The solution with intermediate depth h2 over a pond h1; the reservoir depth h0 is
        the one whose fan ends in that state, c0 = u2 / 2 + c2."""
        probe = cls(0.0, h1, h2, speed, x0, g)
        c0 = 0.5 * probe.u2 + probe.c2
        return cls(c0 * c0 / g, h1, h2, speed, x0, g)

    @property
    def c2(self) -> float:
        return math.sqrt(self.g * self.h2)

    @property
    def u2(self) -> float:
        """Flow speed of the intermediate state (Rankine-Hugoniot across the bore)."""
        h1, h2 = self.h1, self.h2
        return (h2 - h1) * math.sqrt(self.g * (h2 + h1) / (2.0 * h1 * h2))

    def fan_tail(self, t: float) -> float:
        return self.x0 + (self.u2 - self.c2) * t

    def bore(self, t: float) -> float:
        return self.x0 + self.speed * t

    def depth(self, x: np.ndarray, t: float) -> np.ndarray:
        """Water depth h(x, t) (m)."""
        x = np.asarray(x, dtype=float)
        if t <= 0:
            return np.where(x < self.x0, self.h0, self.h1)
        c0 = math.sqrt(self.g * self.h0)
        xi = (x - self.x0) / t
        fan = (2.0 * c0 - xi) ** 2 / (9.0 * self.g)
        return np.select([xi < -c0, xi <= self.u2 - self.c2, xi < self.speed],
                         [self.h0, fan, self.h2], self.h1)

    def plateau(self, t: float) -> tuple[float, float]:
        """The stretch (m) where the intermediate state is flat enough to measure its depth:
        from 0.1 m past the fan's tail (ten spacings of the paper's lattice) to one depth h2
        short of the bore, the length over which a breaking bore's front rises. Empty
        (lo >= hi) while the bore has not run far enough."""
        return self.fan_tail(t) + 0.1, self.bore(t) - self.h2


def surface_profile(s: Snapshot, dx: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The fluid's surface per column of width dx (the run's spacing by default): the top edge
    (centre + dx/2) of the highest fluid particle in each column; NaN where a column is empty.
    Returns the columns' centres and the surface heights (m)."""
    dx = s.dx if dx is None else dx
    f = s.fluid
    x, y = s.x[f], s.y[f]
    xmin = s.bounds[0]
    col = np.floor((x - xmin) / dx).astype(np.int64)
    n = int(col.max()) + 1 if col.size else 0
    top = np.full(n, -np.inf)
    np.maximum.at(top, col, y + 0.5 * dx)
    top[~np.isfinite(top)] = np.nan
    return xmin + (np.arange(n) + 0.5) * dx, top


def plateau_depth(s: Snapshot, stoker: Stoker) -> float:
    """Mean SPH surface over Stoker's plateau (Stoker.plateau) at the snapshot's time; NaN when
    the plateau is empty."""
    lo, hi = stoker.plateau(s.time)
    xc, eta = surface_profile(s)
    m = (xc >= lo) & (xc <= hi) & np.isfinite(eta)
    return float(np.mean(eta[m])) if lo < hi and m.any() else math.nan
