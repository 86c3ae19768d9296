"""The plain-numpy reference (reference.py, beside this file) against the C++ scheme: the same algorithm, and the C++
is built with -ffp-contract=off (no fused multiply-adds, as in numpy), so the same bits."""

import numpy as np
import pytest

import chute
import reference

TOLERANCE = 0.0  # bitwise; relative to the largest |h| and |u| if ever loosened
H_LEFT, H_RIGHT, X0, T_END, G = 1.0, 0.1, 0.5, 0.1, 9.81  # Stoker's dam break on [0, 1] m


def dam_break(cells, limiter="minmod"):
    """The shallow-water limit: K = 1, flat, frictionless, outflow ends (no wave reaches them)."""
    return chute.Scenario.default().with_values({
        "channel.length": 1.0, "channel.slope": 0.0, "physics.earth_pressure": 1.0, "physics.friction": "none",
        "initial.kind": "dam-break", "initial.position": X0, "initial.depth_left": H_LEFT,
        "initial.depth_right": H_RIGHT, "boundary.upstream": "outflow", "boundary.downstream": "outflow",
        "numerics.cells": cells, "numerics.limiter": limiter, "output.t_end": T_END, "output.times": [T_END]})


def agree(sc, tolerance=TOLERANCE):
    res = chute.run(sc)
    x, h, u, steps = reference.run(sc)
    assert steps == res.steps
    np.testing.assert_array_equal(x, res.x)
    assert np.max(np.abs(h - res.h[-1])) <= tolerance * np.max(res.h[-1])
    assert np.max(np.abs(u - res.u[-1])) <= tolerance * np.max(np.abs(res.u[-1]))
    return h, u


@pytest.mark.parametrize("limiter", chute.limiter_names())
def test_shallow_water_dam_break(limiter):
    # Stoker's dam break in the shallow-water limit (K = 1, flat, frictionless), outflow ends
    h, _ = agree(dam_break(200, limiter))
    assert h.max() == pytest.approx(1.0) and h.min() == pytest.approx(0.1)


def test_dry_dam_break_with_a_wall():
    # Ritter's dry bed: the wet/dry front, and a wall upstream (scenarios/dam_break.toml)
    agree(chute.Scenario.from_toml("scenarios/dam_break.toml").with_values({"numerics.cells": 200}))


@pytest.mark.parametrize("limiter", chute.limiter_names())
def test_savage_hutter_block_impact(limiter):
    # full model: Coulomb friction, K_act / K_pass, walls at both ends, a block sliding down 35 deg
    # onto the wall (about 450-700 steps). With fused multiply-adds in the C++ the one-ulp differences
    # grew to 3e-11 here with superbee (4e-8 after 1900 steps): bitwise agreement needs the same roundings.
    agree(block(limiter, 0.8))


def test_savage_hutter_block_heap():
    # the same block 3 s later (1602 steps): a heap against the wall, much of it held at rest
    h, u = agree(block("minmod", 3.0))
    assert h[-1] > 0.1 and np.count_nonzero((h > 1e-3) & (u == 0.0)) >= 10


def block(limiter, t_end):
    return chute.Scenario.default().with_values({
        "channel.slope": 35.0, "boundary.upstream": "wall", "initial.kind": "block", "initial.from": 0.2,
        "initial.to": 0.6, "initial.depth": 0.1, "numerics.cells": 200, "numerics.limiter": limiter,
        "output.t_end": t_end, "output.times": [t_end]})


def test_no_silo_gate():
    with pytest.raises(NotImplementedError, match="gate"):
        reference.run(chute.Scenario.default().with_values({"numerics.cells": 20, "output.t_end": 0.1}))


def test_exact_cell_averages():
    # the binding: mass and momentum balance of the exact solution (no wave has reached an end)
    h, m = chute._core.dam_break_cell_averages(H_LEFT, H_RIGHT, G, X0, np.linspace(0.0, 1.0, 1001), T_END)
    assert np.sum(h) * 1e-3 == pytest.approx(H_LEFT * X0 + H_RIGHT * (1.0 - X0), rel=1e-13)
    # momentum: what the pressure at the two still ends pushed in, t g (h_l^2 - h_r^2) / 2
    assert np.sum(m) * 1e-3 == pytest.approx(T_END * G * 0.5 * (H_LEFT**2 - H_RIGHT**2), rel=1e-13)
    assert h[0] == H_LEFT and h[-1] == H_RIGHT and np.all(np.diff(h[:500]) <= 0.0)
    with pytest.raises(ValueError, match="h_left > h_right"):
        chute._core.dam_break_cell_averages(0.1, 1.0, G, X0, np.linspace(0, 1, 11), T_END)
