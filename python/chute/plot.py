"""Figures of a Result, drawn with matplotlib's object API (no pyplot state; works on Agg)."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .results import SERIES_COLUMNS, Result

__all__ = ["panels", "series"]

MASS = "0.6"  # grey fill of the granular mass
SURFACE = "red"  # the free surface


def _axes(ax, n: int, figsize):
    """The n axes to draw into: new stacked ones on a new Figure, or the given ones."""
    if ax is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=figsize, layout="constrained")
        return fig, list(np.atleast_1d(fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]))
    axes = list(np.ravel(ax))
    if len(axes) != n:
        raise ValueError(f"ax has {len(axes)} axes for {n} panels")
    return axes[0].figure, axes


def panels(result: Result, times: Sequence[float] | None = None, *, window: float | None = 1.0, ax=None,
           exaggeration: float = 1.0):
    """Depth profiles stacked one panel per snapshot, like Figs. 3 and 9 of Pudasaini & Kroener (2008).

    times: s, the snapshots nearest to these (default: every snapshot). window: m, show the last
    ``window`` metres before the downstream end (None: the whole channel). ax: axes to draw into,
    one per panel (default: a new Figure). exaggeration: vertical exaggeration of the depth
    (1: true scale). The mass is grey, the free surface red, the flow runs left to right.
    Returns the matplotlib Figure.
    """
    if result.x.size == 0 or result.time.size == 0:
        raise ValueError("the result has no snapshots to plot")
    index = [result.snapshot(t) for t in times] if times is not None else list(range(result.time.size))
    if not index:
        raise ValueError("no times to plot")
    if not exaggeration > 0:
        raise ValueError(f"exaggeration must be > 0, got {exaggeration}")
    x = result.x
    dx = x[1] - x[0] if x.size > 1 else 2 * x[0]
    end = x[-1] + dx / 2  # m, downstream end of the channel
    start = max(0.0, end - window) if window is not None else 0.0
    shown = x >= start - dx / 2
    top = 1.1 * max(float(result.h[index][:, shown].max()), 1e-3)  # m, one depth scale for all panels

    width = 8.0  # inches
    height = max(width * top / (end - start) * exaggeration, 0.25)
    fig, axes = _axes(ax, len(index), (width + 0.9, len(index) * (height + 0.05) + 0.7))
    wall = result.scenario.get("boundary.downstream") == "wall"
    for a, k in zip(axes, index):
        h = result.h[k, shown]
        a.fill_between(x[shown], 0.0, h, color=MASS, linewidth=0)
        a.plot(x[shown], h, color=SURFACE, linewidth=1.2)
        if wall:
            a.axvline(end, color="k", linewidth=2)
        a.set_xlim(start, end)
        a.set_ylim(0.0, top)
        a.set_aspect(exaggeration, adjustable="box")
        a.set_yticks([0.0, round(top, 3 if top < 0.1 else 2)])
        a.text(0.01, 0.92, f"t = {result.time[k]:.2f} s", transform=a.transAxes, va="top", fontsize=8)
        a.tick_params(labelsize=7)
    axes[-1].set_xlabel("x (m), along the bed")
    axes[len(axes) // 2].set_ylabel("h (m)")
    return fig


def series(result: Result, names: Sequence[str] = ("u_max", "h_wall", "front"), *, ax=None):
    """The series ``names`` (see :class:`chute.Series`) against time, one panel each; returns the Figure."""
    unknown = [n for n in names if n not in result.series or n == "time"]
    if unknown:
        have = ", ".join(n for n in result.series if n != "time")
        raise KeyError(f"no series {', '.join(map(repr, unknown))}; have {have}")
    fig, axes = _axes(ax, len(names), (7.0, 1.0 + 1.8 * len(names)))
    t = result.series["time"]
    for a, name in zip(axes, names):
        units, long_name = SERIES_COLUMNS[name]
        a.plot(t, result.series[name], color="k", linewidth=1)
        a.set_ylabel(f"{name} ({units})")
        a.set_title(long_name, fontsize=8, loc="left")
    axes[-1].set_xlabel("t (s)")
    return fig
