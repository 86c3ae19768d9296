"""Every figure the chute commands write, inspected as matplotlib objects, not only that a file was
written: it fits a letter page, every panel has at least two ticks inside its limits on each axis and
shows them labelled (or a panel in its row or column sharing the axis does), its axes are labelled in
words with units, every colour is explained by a legend (or a colour bar), no raw scenario key is
shown as a label, and it carries a caption naming the grid and the limiter. The commands run in this
process (chute.cli.main) on coarse grids; chute.plot.save and the GIF writer are wrapped to catch
each figure and each film frame as it is written."""

import re
import warnings

import numpy as np
import pytest
from matplotlib import animation
from matplotlib.collections import PolyCollection, QuadMesh
from matplotlib.colors import to_rgba
from matplotlib.patches import Patch
from matplotlib.text import Text
from PIL import Image

import bench
import chute
import chute.studies as st
from chute import cli

UNITS = re.compile(r"\((m|s|m/s|N/m|Pa|m³|m²)\)(; depth ×[0-9.]+)?$")
RAW = re.compile(r"[A-Za-z_]=|=[A-Za-z0-9]|\b[ms]-1\b")  # "zeta=15", "h_s=4", "m s-1"


def labelled(axis) -> list[str]:
    """The labels of the major ticks inside the axis' limits that are drawn."""
    lo, hi = sorted(axis.get_view_interval())
    eps = 1e-9 * (hi - lo)
    return [t.label1.get_text() for t in axis.get_major_ticks()
            if lo - eps <= t.get_loc() <= hi + eps and t.label1.get_visible() and t.label1.get_text()]


def ticks_inside(axis) -> int:
    lo, hi = sorted(axis.get_view_interval())
    eps = 1e-9 * (hi - lo)
    return sum(lo - eps <= loc <= hi + eps for loc in axis.get_majorticklocs())


def legend_colours(fig) -> set:
    legends = list(fig.legends) + [a.get_legend() for a in fig.axes if a.get_legend() is not None]
    colours = set()
    for legend in legends:
        for handle in legend.legend_handles:
            colour = handle.get_facecolor() if isinstance(handle, Patch) else handle.get_color()
            colours.add(tuple(np.round(to_rgba(colour), 3)))
    return colours


def greyscale(colour) -> bool:
    r, g, b, _ = to_rgba(colour)
    return r == g == b


def check(fig):
    """The checks every figure a command writes must pass; returns the figure's texts."""
    fig.draw_without_rendering()  # tick positions and labels as saved
    width, height = fig.get_size_inches() - 1e-9
    assert (width <= 8.5 and height <= 11) or (width <= 11 and height <= 8.5), (width, height)
    bars = {c.colorbar.ax for a in fig.axes for c in a.collections if getattr(c, "colorbar", None) is not None}
    panels = [a for a in fig.axes if a not in bars]
    boxes = {a: a.get_position() for a in panels}
    for a in panels:
        for name, same in (("x", ("x0", "x1")), ("y", ("y0", "y1"))):
            axis = getattr(a, f"{name}axis")
            assert ticks_inside(axis) >= 2, (name, boxes[a])
            # its own labelled ticks, or those of a panel with its scale in its column (x) or row (y)
            beside = [b for b in panels if getattr(b, f"get_{name}lim")() == getattr(a, f"get_{name}lim")() and
                      all(abs(getattr(boxes[b], side) - getattr(boxes[a], side)) < 1e-6 for side in same)]
            assert any(len(labelled(getattr(b, f"{name}axis"))) >= 2 for b in beside), \
                (name, [labelled(getattr(b, f"{name}axis")) for b in beside])
    texts = [t.get_text() for t in fig.findobj(Text) if t.get_text() and t.get_visible()]
    labels = [a.get_xlabel() for a in panels] + [a.get_ylabel() for a in panels] + \
             [b.get_ylabel() for b in bars] + [t.get_text() for t in fig.texts if t.get_gid() in ("xlabel", "ylabel")]
    labels = [text for text in labels if text]
    assert len(labels) >= 2 and all(UNITS.search(text) for text in labels), labels
    assert not [text for text in texts if RAW.search(text)]
    known = legend_colours(fig)
    for a in panels:
        for line in a.lines:
            if not greyscale(line.get_color()):  # black and grey: the bed, the wall
                assert tuple(np.round(to_rgba(line.get_color()), 3)) in known, line.get_color()
        for c in a.collections:
            if isinstance(c, PolyCollection):
                assert {tuple(np.round(colour, 3)) for colour in c.get_facecolors()} <= known
            if isinstance(c, QuadMesh):
                assert c.colorbar is not None
    captions = [t.get_text() for t in fig.texts if t.get_gid() == "caption"]
    assert len(captions) == 1 and " cells " in captions[0] and " limiter" in captions[0], captions
    return texts


@pytest.fixture
def written(monkeypatch):
    """The figures the commands save, {path: (Figure, dpi)}, and the texts of every film frame, each
    frame checked as it is grabbed."""
    figures, frames = {}, []
    save, grab = chute.plot.save, animation.PillowWriter.grab_frame

    def capture(fig, path, dpi=150.0):
        figures[str(path)] = (fig, dpi)
        save(fig, path, dpi)

    def grab_checked(self, **kw):
        check(self.fig)
        frames.append([t.get_text() for t in self.fig.axes[0].texts])
        grab(self, **kw)

    monkeypatch.setattr(chute.plot, "save", capture)
    monkeypatch.setattr(animation.PillowWriter, "grab_frame", grab_checked)
    return figures, frames


def check_files(figures):
    """Each figure as checked, and its file of the figure's size at the dpi it was saved with."""
    for path, (fig, dpi) in figures.items():
        check(fig)
        with Image.open(path) as image:
            expected = fig.get_size_inches() * dpi
            assert np.all(np.abs(np.array(image.size) - expected) <= 1), (path, image.size, expected)  # no bbox growth


def test_chute_plot_figures(coarse_result, tmp_path, written, capsys):
    figures, _ = written
    result = tmp_path / "coarse.h5"
    coarse_result.save(result)
    runs = [["--dpi", "40"], ["--view", "inclined", "--times", "1", "2", "3"], ["--window", "0", "--exaggeration", "3"],
            ["--window", "0.4", "--times", "2.5"], ["--kind", "xt"]]
    for i, options in enumerate(runs):
        with warnings.catch_warnings():
            warnings.simplefilter("default")  # as outside pytest: the command prints the warning
            assert cli.main(["plot", str(result), "-o", str(tmp_path / f"{i}.png"), "--dpi", "40", *options]) == 0
    check_files(figures)
    panels = figures[str(tmp_path / "0.png")][0]
    assert len(panels.axes) == coarse_result.time.size == 10
    assert len({round(a.get_position().x0, 6) for a in panels.axes}) > 1  # a grid, not a column
    caption = [t.get_text() for t in panels.texts if t.get_gid() == "caption"][0]
    assert caption.startswith("coarse.h5: $\\zeta$ = 50°") and "200 cells" in caption
    assert figures[str(tmp_path / "3.png")][0].axes[0].get_xlim() == pytest.approx((1.6, 2.0))
    assert "the x-t diagram has only 10 snapshots" in capsys.readouterr().err
    assert cli.main(["plot", str(result), "-o", str(tmp_path / "x.png"), "--kind", "xt", "--times", "1"]) == 2
    assert "--times apply to --kind panels, not xt" in capsys.readouterr().err


def test_chute_study_figures(tmp_path, written, monkeypatch):
    """Every study's figure, on 100 cells (the figures' structure does not depend on the grid)."""
    figures, _ = written
    monkeypatch.setattr(st, "FAST_CELLS", 100)
    assert cli.main(["study", "-o", str(tmp_path), "--fast", "--workers", "1", "--dpi", "30", "--results"]) == 0
    assert set(figures) == {str(tmp_path / f"{name}.png") for name in st.STUDIES}
    check_files(figures)
    # the variants' results: one file each, named in plain characters
    assert sorted(p.name for p in tmp_path.glob("fig05_*.h5")) == [
        "fig05_zeta15_s0.h5", "fig05_zeta15_sne0.h5", "fig05_zeta20_s0.h5", "fig05_zeta20_sne0.h5"]
    assert sorted(p.name for p in tmp_path.glob("fig10_*.h5")) == [
        "fig10_K1.h5", "fig10_ideal_fluid.h5", "fig10_savage-hutter_K.h5"]
    files = [p.name for p in tmp_path.glob("*.h5")]
    assert len(files) == sum(len(s.variants) for s in st.STUDIES.values())
    assert all(re.fullmatch(r"[A-Za-z0-9._-]+\.h5", name) for name in files)
    fig = {name: figures[str(tmp_path / f"{name}.png")][0] for name in st.STUDIES}
    assert [a.get_title(loc="left") for a in fig["fig04"].axes[:5]] == \
        [f"({c}) $\\zeta$ = {z}°" for c, z in zip("abcde", (15, 25, 30, 35, 50))]
    assert [a.get_title(loc="left") for a in fig["fig05"].axes[:2]] == \
        ["(a) $\\zeta$ = 15°, $s$ = 0", "(b) $\\zeta$ = 15°, $s \\neq 0$"]
    assert [t.get_text() for t in fig["fig07_height"].legends[0].get_texts()][:4] == \
        [f"$h_s$ = {h} cm" for h in (4, 6, 8, 10)]
    assert [t.get_text() for t in fig["fig10"].legends[0].get_texts()] == \
        ["Savage–Hutter $K$, Coulomb friction", "$K$ = 1, Coulomb friction", "$K$ = 1, no friction",
         "mass, Savage–Hutter $K$, Coulomb friction"]
    assert [t.get_text() for t in fig["fig08"].legends[0].get_texts()] == \
        [f"{c}, release {i + 1} (3 l)" for i, c in enumerate(("grey", "blue", "green", "yellow", "red"))] + \
        ["free surface"]
    caption = [t.get_text() for t in fig["fig06_phi"].texts if t.get_gid() == "caption"][0]
    assert caption.startswith("Fig. 6 left (study fig06_phi): $\\zeta$ = 50°, $\\delta$ = 22°,") and "\\phi" not in caption
    assert len(fig["fig09"].axes) == 22 and fig["fig09"].get_size_inches()[1] <= 11


def test_chute_animate_frames(coarse_result, coarse, tmp_path, written, capsys):
    """A film runs the result's scenario again with evenly spaced frames from t = 0; each frame is checked."""
    _, frames = written
    result, film = tmp_path / "coarse.h5", tmp_path / "film.gif"
    coarse_result.save(result)
    assert cli.main(["animate", str(result), "-o", str(film), "--frames", "6", "--dpi", "30"]) == 0
    assert "running it with 7 snapshots every 0.5 s from 0 to 3 s" in capsys.readouterr().err
    assert frames == [[f"t = {t:.2f} s"] for t in np.arange(7) * 0.5]
    with Image.open(film) as gif:
        assert gif.n_frames == 7
    frames.clear()
    assert cli.main(["animate", str(result), "-o", str(film), "--snapshots", "--view", "inclined", "--dpi", "30"]) == 0
    assert frames == [[f"t = {t:.2f} s"] for t in coarse_result.time]
    # a run from initial arrays: its scenario does not reproduce it
    block = np.where(np.arange(200) < 20, 0.1, 0.0)
    chute.run(coarse, h=block).save(tmp_path / "block.h5")
    assert cli.main(["animate", str(tmp_path / "block.h5"), "-o", str(film), "--frames", "3"]) == 1
    assert "does not reproduce its final depths" in capsys.readouterr().err
    assert cli.main(["animate", str(result), "-o", str(tmp_path / "film.avi")]) == 1
    assert "animate writes .gif or .mp4" in capsys.readouterr().err


def test_chute_bench_work_precision_figure():
    """The figure of `chute bench --figure` from a real (chute-only, coarse) peer comparison."""
    peers = bench.peer_comparison([200, 800, 3200], repeat=1)
    fig = bench.work_precision_plot(peers)
    check(fig)
    assert len(fig.axes[0].get_legend().get_texts()) == len({(m.code, m.limiter, m.cfl) for m in peers})


def test_work_precision_figure_keeps_two_ticks_on_a_narrow_range():
    """Measured CPU times and errors within 1 % of each other (a tiny grid, where overhead dominates)
    still give two labelled ticks on each axis: the range widens to the ticks around it."""
    peers = [bench.Measurement("chute", "minmod", 0.45, cells, 10, error, error, [cpu])
             for cells, error, cpu in ((100, 1.01e-3, 0.0101), (200, 1.02e-3, 0.0102))]
    check(bench.work_precision_plot(peers))
