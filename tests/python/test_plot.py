"""chute.plot on the Agg backend: the figures' structure, and the pixels of a saved PNG."""

import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.image import imread

import chute


def colours(path):
    image = imread(path)[..., :3]
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    red = (r > 0.8) & (g < 0.3) & (b < 0.3)
    grey = (np.abs(r - g) < 0.02) & (np.abs(g - b) < 0.02) & (r > 0.5) & (r < 0.7)
    return red.sum(), grey.sum()


def test_panels_one_axis_per_time(coarse_result, tmp_path):
    fig = chute.plot.panels(coarse_result, times=[1.0, 2.0, 3.0])
    assert isinstance(fig, Figure) and len(fig.axes) == 3
    labels = [[t.get_text() for t in ax.texts] for ax in fig.axes]
    assert labels == [["t = 1.00 s"], ["t = 2.06 s"], ["t = 3.00 s"]]  # the nearest snapshots
    assert all(ax.get_xlim() == (1.0, 2.0) for ax in fig.axes)  # the last metre before the wall
    path = tmp_path / "panels.png"
    fig.savefig(path, dpi=80)
    red, grey = colours(path)
    assert red > 500 and grey > 10000  # the free surface and the mass behind it


def test_panels_colours_follow_the_mass(coarse_result, tmp_path):
    """Less mass in the window, fewer grey pixels: the fill is the depth, not decoration."""
    grey = []
    for t in (1.0, 3.0):
        path = tmp_path / f"t{t}.png"
        chute.plot.panels(coarse_result, times=[t]).savefig(path, dpi=80)
        grey.append(colours(path)[1])
    assert grey[1] > 1.5 * grey[0]


def test_panels_defaults_and_options(coarse_result):
    fig = chute.plot.panels(coarse_result, window=None, exaggeration=4.0)
    assert len(fig.axes) == coarse_result.time.size
    assert fig.axes[0].get_xlim() == (0.0, 2.0) and fig.axes[0].get_aspect() == 4.0
    target = Figure()
    axes = target.subplots(2, 1)
    assert chute.plot.panels(coarse_result, [1.0, 2.0], ax=axes) is target
    with pytest.raises(ValueError, match="2 axes for 3 panels"):
        chute.plot.panels(coarse_result, [1.0, 2.0, 3.0], ax=axes)


def test_series_figure(coarse_result):
    fig = chute.plot.series(coarse_result)
    assert [ax.get_ylabel() for ax in fig.axes] == ["u_max (m s-1)", "h_wall (m)", "front (m)"]
    np.testing.assert_array_equal(fig.axes[0].lines[0].get_ydata(), coarse_result.series.u_max)
    np.testing.assert_array_equal(fig.axes[2].lines[0].get_xdata(), coarse_result.series.time)
    with pytest.raises(KeyError, match="no series 'speed'"):
        chute.plot.series(coarse_result, ["speed"])
