"""Figures of a Result, drawn with matplotlib's object API (no pyplot state; works on Agg).

Depth panels as in Pudasaini & Kroener (2008): the mass grey, the free surface red, the flow from left
to right, the panel number k on the left and the time on the right (the paper's panel k is at
t = 1.00 + (k - 2) * 0.2655 s). Two views: ``"bed"``, the paper's "horizontal settings" (the bed drawn
horizontal, the depth vertical), and ``"inclined"``, the true geometry (the bed falling at the slope
angle zeta towards the wall, the depth normal to the bed).
"""

from __future__ import annotations

import contextlib
import copy
import math
import os
import shutil
from typing import Mapping, Sequence

import numpy as np

from .results import SERIES_COLUMNS, Result

__all__ = ["save", "panels", "compare", "series", "shock_position", "u_max_vs_distance", "wall_force", "animate",
           "paper_time", "paper_panel", "VIEWS"]

MASS = "0.6"  # grey fill of the granular mass
SURFACE = "red"  # the free surface
VIEWS = ("bed", "inclined")
PANEL_START, PANEL_STEP = 1.00, 0.2655  # s, the paper's panel 2 and the spacing of its panels
# line styles of overlaid variants (Fig. 10: dotted dark, solid green, dashed red, then more)
STYLES = [("k", ":"), ("green", "-"), ("red", "--"), ("blue", "-."), ("orange", "-"), ("purple", "--")]


def paper_time(k: int) -> float:
    """s, the time of the paper's panel k (Figs. 3-10): 1.00 + (k - 2) * 0.2655."""
    return PANEL_START + (k - 2) * PANEL_STEP


def paper_panel(t: float, tol: float = 5e-4) -> int | None:
    """The paper's panel number k >= 1 whose time is within tol (s) of t, else None."""
    k = round((t - PANEL_START) / PANEL_STEP) + 2
    return k if k >= 1 and abs(paper_time(k) - t) <= tol else None


@contextlib.contextmanager
def _replacing(path: str | os.PathLike):
    """Yields a temporary name beside ``path`` (same extension) that replaces ``path`` only once it is
    complete: a failed or interrupted write never leaves a half-written image."""
    path = os.fspath(path)
    head, tail = os.path.split(path)
    temporary = os.path.join(head, f".{tail}.{os.getpid()}.tmp{os.path.splitext(path)[1]}")
    try:
        yield temporary
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)


def save(figure, path: str | os.PathLike, dpi: float = 150.0) -> None:
    """Save a figure to ``path`` (format from the extension) atomically."""
    with _replacing(path) as temporary:
        figure.savefig(temporary, dpi=dpi)


def _new_figure(rows: int, cols: int, figsize, **kw):
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.subplots(rows, cols, squeeze=False, **kw)


class _Frame:
    """The shown part of the channel and one depth scale (m) for every panel of a figure."""

    def __init__(self, results: Sequence[Result], index: Sequence[Sequence[int]], window, view, exaggeration):
        if view not in VIEWS:
            raise ValueError(f"view must be one of {', '.join(VIEWS)}, got {view!r}")
        if not exaggeration > 0:
            raise ValueError(f"exaggeration must be > 0, got {exaggeration}")
        if window is not None and not window > 0:
            raise ValueError(f"window must be > 0 m (None: the whole channel), got {window}")
        r = results[0]
        x = r.x
        self.dx = x[1] - x[0] if x.size > 1 else 2 * x[0]
        self.end = x[-1] + self.dx / 2  # m, downstream end
        self.start = max(0.0, self.end - window) if window is not None else 0.0
        self.view, self.e = view, float(exaggeration)
        self.zeta = math.radians(r.scenario.get("channel.slope"))
        self.wall = r.scenario.get("boundary.downstream") == "wall"
        depth = [float(res.h[k][x >= self.start - self.dx / 2].max()) for res, ks in zip(results, index) for k in ks]
        self.top = 1.1 * max(max(depth), 1e-3)

    def like(self, result: Result) -> "_Frame":
        """The same frame for another result: its own slope (the inclined view) and downstream end."""
        other = copy.copy(self)
        other.zeta = math.radians(result.scenario.get("channel.slope"))
        other.wall = result.scenario.get("boundary.downstream") == "wall"
        return other

    def shown(self, x):
        return x >= self.start - self.dx / 2

    def xy(self, x, h):
        """Plot coordinates of the point at depth h above the bed at x (m)."""
        if self.view == "bed":
            return x, h
        s, c = math.sin(self.zeta), math.cos(self.zeta)
        return x * c + self.e * h * s, (self.end - x) * s + self.e * h * c  # bed at the wall is y = 0

    def size(self) -> tuple[float, float]:
        """inches, (width, height) of one panel."""
        (x0, x1), (y0, y1) = self.limits()
        if self.view == "bed":
            return 8.0, max(8.0 * (y1 - y0) / (x1 - x0) * self.e, 0.25)
        return 3.2, max(3.2 * (y1 - y0) / (x1 - x0), 0.5)

    def limits(self):
        corners = [self.xy(xb, h) for xb in (self.start, self.end) for h in (0.0, self.top)]
        xs, ys = zip(*corners)
        return (min(xs), max(xs)), (min(ys), max(ys))

    def draw(self, a, result: Result, k: int, *, fill=True, color=SURFACE, linestyle="-", label=None,
             strata="isochrons"):
        """One snapshot k of result into axes a; strata: how materials are filled (see :func:`panels`)."""
        shown = self.shown(result.x)
        x, h = result.x[shown], result.h[k, shown]
        bx, by = self.xy(x, 0.0 * h)
        sx, sy = self.xy(x, h)
        tops = _layer_tops(result, k, strata)
        if fill and tops:  # the layers, first on the bed
            below = 0.0 * h
            for m, top in tops:
                top = top[shown]
                lx, ly = self.xy(x, below)
                ux, uy = self.xy(x, top)
                a.fill(np.r_[lx, ux[::-1]], np.r_[ly, uy[::-1]], color=_colour(result.materials[m], m), linewidth=0)
                below = top
        elif fill:
            a.fill(np.r_[bx, sx[::-1]], np.r_[by, sy[::-1]], color=MASS, linewidth=0)
        a.plot(sx, sy, color=color, linestyle=linestyle, linewidth=1.2, label=label)

    def finish(self, a, t: float):
        """Limits, bed, wall and the panel number / time labels of one panel at time t (s)."""
        (x0, x1), (y0, y1) = self.limits()
        if self.wall:
            a.plot(*zip(self.xy(self.end, 0.0), self.xy(self.end, self.top)), color="k", linewidth=2)
        if self.view == "inclined":
            a.plot(*zip(self.xy(self.start, 0.0), self.xy(self.end, 0.0)), color="k", linewidth=0.8)
            a.set_aspect("equal", adjustable="box")
        else:
            a.set_aspect(self.e, adjustable="box")
            a.set_yticks([0.0, round(self.top, 3 if self.top < 0.1 else 2)])
        a.set_xlim(x0, x1)
        a.set_ylim(y0, y1)
        a.tick_params(labelsize=7)
        # labels top left in the bed view, bottom left (below the bed) in the inclined view
        at, va = ((0.01, 0.95), "top") if self.view == "bed" else ((0.02, 0.03), "bottom")
        k = paper_panel(t)
        if k is not None:
            a.text(*at, f"{k}", transform=a.transAxes, va=va, fontsize=8, weight="bold")
        a.annotate(f"t = {t:.2f} s", at, xycoords="axes fraction", xytext=(16, 0), textcoords="offset points",
                   va=va, fontsize=8)

    def axis_labels(self, bottom, left):
        if self.view == "bed":
            bottom.set_xlabel("x (m), along the bed" + (f"; depth x{self.e:g}" if self.e != 1 else ""))
            left.set_ylabel("h (m)")
        else:
            bottom.set_xlabel("horizontal distance (m)" + (f"; depth x{self.e:g}" if self.e != 1 else ""))
            left.set_ylabel("height above the wall foot (m)")


def _colour(name: str, m: int):
    """A material's fill: its name if that is a colour (grey as the mass), else the m-th of tab10."""
    from matplotlib.colors import is_color_like

    if name.lower() in ("grey", "gray"):
        return MASS
    return name if is_color_like(name) else f"C{m % 10}"


STRATA = ("isochrons", "tracers")


def _layer_tops(result: Result, k: int, strata: str) -> list:
    """The material fills of snapshot k, bed upwards, as (material, top above the bed in m) pairs;
    empty without materials.

    "isochrons": the deposit's layers (Result.isochrons) taken by the snapshot's time, capped by its
    depth, and above them the rest of the column (the heap still growing and the stream) in the colour
    of the release being deposited, the first whose isochron is later (the last one's at the end).
    "tracers": each column's tracer shares stacked in release order (Result.strata): the depth-averaged
    composition of the column, not a vertical order."""
    if strata not in STRATA:
        raise ValueError(f"strata must be one of {', '.join(STRATA)}, got {strata!r}")
    if not result.materials:
        return []
    if strata == "tracers":
        return [] if result.strata is None else [(m, result.strata[k, m]) for m in range(len(result.materials))]
    if result.isochrons is None:
        return []
    h, t = result.h[k], result.time[k]
    done = int(np.count_nonzero(result.isochron_time <= t))  # taken in order: times do not decrease
    tops = [(m, np.minimum(result.isochrons[m], h)) for m in range(done)]
    return tops + [(min(done, len(result.materials) - 1), h)]


def _index(result: Result, times) -> list[int]:
    if result.x.size == 0 or result.time.size == 0:
        raise ValueError("the result has no snapshots to plot")
    index = [result.snapshot(t) for t in times] if times is not None else list(range(result.time.size))
    if not index:
        raise ValueError("no times to plot")
    return index


def panels(result: Result, times: Sequence[float] | None = None, *, window: float | None = 1.0, ax=None,
           exaggeration: float = 1.0, view: str = "bed", strata: str = "isochrons"):
    """Depth profiles, one panel per snapshot, like Figs. 3 and 9 of Pudasaini & Kroener (2008).

    times: s, the snapshots nearest to these (default: every snapshot). window: m, show the last
    ``window`` metres before the downstream end (None: the whole channel). ax: axes to draw into,
    one per panel (default: a new Figure; stacked for the bed view, a grid of up to 4 columns for
    the inclined view). exaggeration: vertical exaggeration of the depth (1: true scale).
    view: "bed" (bed horizontal) or "inclined" (true geometry). A result with ``inflow.materials``
    shows its materials, each in its own colour (its name if that is a colour; Fig. 8), as strata:
    "isochrons" (default) the deposit's layers, each between the isochrons of its release and the one
    before (paper sec. IV E; the column above the layers taken by a panel's time in the colour of
    the release being deposited); "tracers" each column's tracer shares stacked (the depth-averaged
    composition of a column, which puts the releases side by side, not a vertical order).
    Returns the matplotlib Figure.
    """
    index = _index(result, times)
    if strata not in STRATA:
        raise ValueError(f"strata must be one of {', '.join(STRATA)}, got {strata!r}")
    frame = _Frame([result], [index], window, view, exaggeration)
    n = len(index)
    if ax is None:
        w, h = frame.size()
        cols = 1 if view == "bed" else min(n, 4)
        rows = -(-n // cols)
        fig, grid = _new_figure(rows, cols, (cols * (w + 0.3) + 0.6, rows * (h + 0.05) + 0.7))
        axes = list(grid.ravel())
        for a in axes[n:]:
            a.remove()
        axes = axes[:n]
    else:
        axes = list(np.ravel(ax))
        if len(axes) != n:
            raise ValueError(f"ax has {len(axes)} axes for {n} panels")
        fig = axes[0].figure
    for a, k in zip(axes, index):
        frame.draw(a, result, k, strata=strata)
        frame.finish(a, result.time[k])
    frame.axis_labels(axes[-1], axes[len(axes) // 2] if view == "bed" else axes[0])
    return fig


def compare(results: Mapping[str, Result], times: Sequence[float], *, overlay: bool = False,
            window: float | None = 1.0, exaggeration: float = 1.0, view: str = "bed"):
    """Variants side by side as the paper's Figs. 3-7 and 10: one column per variant (the dict's
    order, titled by its keys), one row per time (s, nearest snapshot), one depth scale for all.

    overlay: instead one column with every variant's free surface in its own line style (Fig. 10),
    the first variant's mass grey. window, exaggeration, view: as for :func:`panels`. Returns the Figure.
    """
    if not results:
        raise ValueError("no results to compare")
    names, res = list(results), list(results.values())
    index = [_index(r, times) for r in res]
    frame = _Frame(res, index, window, view, exaggeration)
    w, h = frame.size()
    rows, cols = len(index[0]), 1 if overlay else len(res)
    if view == "bed" and not overlay:
        w = max(2.5, 10.0 / cols)
        h = max(w * frame.size()[1] / frame.size()[0], 0.25)
    fig, grid = _new_figure(rows, cols, (cols * (w + 0.3) + 0.6, rows * (h + 0.1) + 1.0),
                            sharex="col", sharey="col")
    frames = [frame.like(r) for r in res]  # each variant on its own slope
    for i in range(rows):
        for j, (name, r, ks) in enumerate(zip(names, res, index)):
            if overlay:
                color, ls = STYLES[j % len(STYLES)]
                frame.draw(grid[i, 0], r, ks[i], fill=j == 0, color=color, linestyle=ls, label=name)
            else:
                frames[j].draw(grid[i, j], r, ks[i])
        for j in range(cols):
            frames[j].finish(grid[i, j], res[j].time[index[j][i]])
            if i < rows - 1:
                grid[i, j].tick_params(labelbottom=False)
    for j in range(cols):
        if not overlay:
            grid[0, j].set_title(names[j], fontsize=9)
    if overlay:
        grid[0, 0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, 0.8), frameon=False)
    frame.axis_labels(grid[-1, 0], grid[rows // 2, 0])
    return fig


def _columns(result: Result, names: Sequence[str], what: str):
    missing = [n for n in names if n not in result.series]
    if missing:
        raise KeyError(f"{what} needs the series column(s) {', '.join(map(repr, missing))}, which this result "
                       f"does not have (have {', '.join(result.series)}); they come with the shock and wall "
                       f"diagnostics of chute's solver")
    return [np.asarray(result.series[n]) for n in names]


def _one_axes(ax, figsize):
    if ax is None:
        fig, grid = _new_figure(1, 1, figsize)
        return fig, grid[0, 0]
    return ax.figure, ax


def _units(name: str, default: str) -> str:
    return SERIES_COLUMNS.get(name, (default, name))[0]


def series(result: Result, names: Sequence[str] = ("u_max", "h_wall", "front"), *, ax=None):
    """The series ``names`` (see :class:`chute.Series`) against time, one panel each; returns the Figure."""
    unknown = [n for n in names if n not in result.series or n == "time"]
    if unknown:
        have = ", ".join(n for n in result.series if n != "time")
        raise KeyError(f"no series {', '.join(map(repr, unknown))}; have {have}")
    if ax is None:
        fig, grid = _new_figure(len(names), 1, (7.0, 1.0 + 1.8 * len(names)), sharex=True)
        axes = list(grid[:, 0])
    else:
        axes = list(np.ravel(ax))
        if len(axes) != len(names):
            raise ValueError(f"ax has {len(axes)} axes for {len(names)} series")
        fig = axes[0].figure
    t = result.series["time"]
    for a, name in zip(axes, names):
        units, long_name = SERIES_COLUMNS.get(name, ("", name))
        a.plot(t, result.series[name], color="k", linewidth=1)
        a.set_ylabel(f"{name} ({units})")
        a.set_title(long_name, fontsize=8, loc="left")
    axes[-1].set_xlabel("t (s)")
    return fig


def shock_position(result: Result, *, ax=None):
    """Shock position (m from the inlet) against time (s), Fig. 11 top; the wall is the dashed line.

    Reads the series columns ``time`` and ``shock`` (samples without a shock, NaN, are left out);
    KeyError if the result has no ``shock`` column. Returns the Figure.
    """
    t, shock = _columns(result, ["time", "shock"], "shock_position")
    fig, a = _one_axes(ax, (6.0, 3.5))
    ok = np.isfinite(shock)
    a.plot(t[ok], shock[ok], color="k", linewidth=1.2, label="simulation")
    length = result.scenario.get("channel.length")
    a.axhline(length, color="0.4", linestyle="--", linewidth=1)
    a.text(0.01, length, " wall", va="bottom", fontsize=8, transform=a.get_yaxis_transform())
    a.set_xlabel("t (s)")
    a.set_ylabel(f"shock position ({_units('shock', 'm')}), from the inlet")
    a.set_ylim(top=length * 1.03)
    return fig


def u_max_vs_distance(result: Result, *, whole: bool = False, ax=None):
    """Maximum velocity u_max (m/s) against its position x_u_max (m from the inlet), Fig. 11 bottom.

    By default only the samples from impact (the first with h_wall above the front depth) until
    the silo gate has closed (released stops growing): the velocity just in front of the shock as the
    shock travels upslope, the paper's range. whole: every sample. KeyError if a column is missing.
    Returns the Figure.
    """
    t, u, x, h_wall, released = _columns(result, ["time", "u_max", "x_u_max", "h_wall", "released"],
                                         "u_max_vs_distance")
    keep = np.ones(t.size, bool)
    if not whole and t.size:
        hit = np.flatnonzero(h_wall > result.scenario.front_depth)
        t_hit = t[hit[0]] if hit.size else np.inf
        t_closed = t[np.argmax(released >= released.max())] if released.max() > 0 else np.inf
        keep = (t >= t_hit) & (t <= t_closed)
    fig, a = _one_axes(ax, (6.0, 3.5))
    a.plot(x[keep], u[keep], color="k", linewidth=1.2, label="simulation")
    a.set_xlabel(f"distance from the inlet x_u_max ({_units('x_u_max', 'm')})")
    a.set_ylabel(f"u_max ({_units('u_max', 'm s-1')})")
    return fig


def wall_force(result: Result, *, ax=None):
    """Force of the mass on the wall (series column ``wall_force``) against time; KeyError if missing."""
    t, force = _columns(result, ["time", "wall_force"], "wall_force")
    fig, a = _one_axes(ax, (6.0, 3.0))
    a.plot(t, force, color="k", linewidth=1.2)
    a.set_xlabel("t (s)")
    a.set_ylabel(f"wall force ({_units('wall_force', 'N')})")
    return fig


def animate(result: Result, path: str | os.PathLike, *, fps: float = 5.0, view: str = "bed",
            window: float | None = 1.0, exaggeration: float = 1.0, times: Sequence[float] | None = None,
            dpi: float = 100.0) -> str:
    """Write the snapshots (all, or those nearest to ``times`` in s) as an animation, one frame each.

    ``path`` ending .gif: Pillow; .mp4: ffmpeg, which must be on PATH. fps: frames per second.
    view, window, exaggeration: as for :func:`panels`; the depth scale is fixed over all frames.
    More frames: run with more ``output.times``. Returns the path.
    """
    from matplotlib import animation

    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    if ext == ".gif":
        writer = animation.PillowWriter(fps=fps)
    elif ext == ".mp4":
        if shutil.which("ffmpeg") is None:
            raise RuntimeError("writing MP4 needs ffmpeg on PATH (apt-get install ffmpeg); or write a .gif")
        writer = animation.FFMpegWriter(fps=fps)
    else:
        raise ValueError(f"animate writes .gif or .mp4, not {path!r}")
    if not fps > 0:
        raise ValueError(f"fps must be > 0, got {fps}")
    index = _index(result, times)
    frame = _Frame([result], [index], window, view, exaggeration)
    w, h = frame.size()
    fig, grid = _new_figure(1, 1, (w + 0.8, h + 0.9))
    a = grid[0, 0]
    with _replacing(path) as temporary, writer.saving(fig, temporary, dpi):
        for k in index:
            a.clear()
            frame.draw(a, result, k)
            frame.finish(a, result.time[k])
            frame.axis_labels(a, a)
            writer.grab_frame()
    return path
