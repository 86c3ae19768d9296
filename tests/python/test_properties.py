"""Properties of runs over random admissible scenarios (hypothesis): small grids, short runs, random
slope, friction angles with delta <= phi, earth pressure models, limiters, dam-break and block initial
states, wall / outflow / inflow ends. Every run completes with h >= 0, finite values, u = 0 in dry
cells, a mass balance volume(t) = volume(0) + released(t) - outflow(t) that closes to round-off, and
output that is bitwise the same when run again, and the same from chute_sim as from chute.run.
Fixed examples (derandomized, no database, no deadline): the file runs in well under a minute."""

import re
import subprocess

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import chute
from conftest import installed_program

PROPERTIES = settings(max_examples=300, deadline=None, derandomize=True, database=None,
                      suppress_health_check=[HealthCheck.too_slow])
BALANCE = 1e-12  # relative to the largest volume the channel has held ...
FLOOR = 1e-18  # m^3, ... or absolute, for runs that hold next to nothing (a subnormal inflow velocity)
CHUTE_SIM = installed_program("chute_sim")


def unit(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def scenarios(draw):
    length = draw(unit(0.5, 3.0))
    t_end = draw(unit(0.05, 0.6))
    phi = draw(unit(15.0, 45.0))
    v = {
        "channel.length": length,
        "channel.slope": draw(unit(-10.0, 60.0)),
        "material.internal_friction": phi,
        "material.bed_friction": draw(unit(0.0, 1.0)) * phi,  # delta <= phi
        "physics.earth_pressure": draw(st.one_of(st.sampled_from(["savage-hutter", "hydrostatic"]), unit(0.2, 4.0))),
        "physics.friction": draw(st.sampled_from(["coulomb", "none"])),
        "physics.net_driving": draw(st.booleans()),
        "numerics.cells": draw(st.integers(50, 200)),
        "numerics.limiter": draw(st.sampled_from(chute.limiter_names())),
        "numerics.cfl": draw(unit(0.1, 0.5)),
        "output.t_end": t_end,
        "output.series_interval": draw(st.sampled_from([0.0, 0.01])),
        "boundary.upstream": draw(st.sampled_from(["inflow", "wall", "outflow"])),
        "boundary.downstream": draw(st.sampled_from(["wall", "outflow"])),
    }
    if draw(st.booleans()):
        v["output.times"] = sorted(set(draw(st.lists(unit(0.0, t_end), min_size=1, max_size=4))))
    kind = draw(st.sampled_from(["dry", "dam-break", "block"]))
    v["initial.kind"] = kind
    if kind == "dam-break":
        left, right = draw(unit(0.0, 0.1)), draw(unit(0.0, 0.1))
        v.update({"initial.position": draw(unit(0.1, 0.9)) * length, "initial.depth_left": max(left, 1e-3),
                  "initial.depth_right": right, "initial.velocity": draw(unit(-1.0, 1.0))})
    elif kind == "block":
        a = draw(unit(0.0, 0.9))
        b = draw(unit(a + 0.05, 1.0))
        v.update({"initial.from": a * length, "initial.to": b * length,
                  "initial.depth": draw(unit(0.005, 0.1)), "initial.velocity": draw(unit(-1.0, 1.0))})
    if v["boundary.upstream"] == "inflow":
        v.update({"inflow.depth": draw(unit(0.01, 0.08)), "inflow.velocity": draw(unit(0.0, 1.5)),
                  "inflow.volume": draw(unit(0.5, 15.0))})
    return chute.Scenario.default().with_values(v)


def check_run(r):
    assert r.complete, r.message
    sc = r.scenario
    for name in ("h", "u"):
        assert np.isfinite(getattr(r, name)).all(), name
    assert (r.h >= 0).all(), r.h.min()
    dry = r.h <= sc["numerics.dry_ratio"] * sc.depth_scale
    assert (r.u[dry] == 0).all(), "u must be 0 in dry cells"
    s = r.series
    for name in ("time", "volume", "released", "outflow"):
        assert np.isfinite(s[name]).all(), name
    assert (s["volume"] >= 0).all() and (np.diff(s["released"]) >= 0).all()
    # mass balance: what is in the channel is what was there, plus what came in, less what left
    held = max(np.max(s["volume"]), s["volume"][0] + s["released"][-1])
    error = s["volume"] - (s["volume"][0] + s["released"] - s["outflow"])
    assert np.max(np.abs(error)) <= BALANCE * held + FLOOR, (np.max(np.abs(error)), held, sc.overrides)


@PROPERTIES
@given(scenarios())
def test_positive_finite_conservative_deterministic(sc):
    first = chute.run(sc)
    s = first.series
    event(f"initial {sc['initial.kind']}, upstream {sc['boundary.upstream']}, downstream {sc['boundary.downstream']}")
    event("material left" if s["outflow"][-1] > 0 else "nothing left")
    event("flow" if s["u_max"].max() > 0.1 else "no flow")
    check_run(first)
    second = chute.run(sc)
    for name in ("h", "u", "x", "time"):
        np.testing.assert_array_equal(getattr(first, name), getattr(second, name), err_msg=name)
    for name in first.series:
        np.testing.assert_array_equal(first.series[name], second.series[name], err_msg=name)
    assert first.steps == second.steps


@pytest.mark.skipif(CHUTE_SIM is None, reason="chute_sim is not installed")
@settings(PROPERTIES, max_examples=20)
@given(sc=scenarios())
def test_chute_sim_gives_the_same_datasets_as_the_python_api(sc, tmp_path_factory):
    folder = tmp_path_factory.mktemp("chute_sim")
    scenario, out = folder / "s.toml", folder / "out.h5"
    scenario.write_text(sc.toml)
    done = subprocess.run([CHUTE_SIM, "run", str(scenario), "-o", str(out), "-q"], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    written, computed = chute.load(out), chute.run(sc)
    for name in ("h", "u", "x", "time"):  # datasets, not file bytes: files carry timestamps
        np.testing.assert_array_equal(getattr(written, name), getattr(computed, name), err_msg=name)
    for name in computed.series:
        np.testing.assert_array_equal(written.series[name], computed.series[name], err_msg=name)


@pytest.mark.skipif(CHUTE_SIM is None, reason="chute_sim is not installed")
@pytest.mark.parametrize("binary", ["chute_sim", "_core"])
def test_no_threads_to_vary_the_result(binary):
    """The scheme runs on one thread (`#pragma omp simd` with -fopenmp-simd vectorises, it links no
    OpenMP runtime): no thread count can change a result, so there is none to test."""
    path = CHUTE_SIM if binary == "chute_sim" else chute._core.__file__
    libraries = subprocess.run(["ldd", path], capture_output=True, text=True, check=True).stdout
    assert not re.search(r"lib(g|i)?omp|libtbb|libpthread_workqueue", libraries), libraries


# Found by the test above (random examples): superbee at a small Courant number drove a thin layer at
# the rear of a sliding block (K = 0.5, no net driving force) to u_max = 22 m/s by t = 0.06 s and
# 5e9 m/s at t = 0.34 s, where the time step collapsed. The invariant-domain bound at the fronts
# (central_scheme.hpp, commit; docs/physics.md "Fronts") keeps every cell within the characteristics
# of its neighbours: every limiter now completes it without a speed beyond the block's.
COLLAPSE = {"channel.length": 1.0, "channel.slope": 0.0, "material.internal_friction": 15.0,
            "material.bed_friction": 0.0, "physics.earth_pressure": 0.5, "physics.net_driving": False,
            "numerics.cells": 155, "numerics.limiter": "superbee", "numerics.cfl": 0.1, "output.t_end": 0.5,
            "boundary.upstream": "wall", "boundary.downstream": "outflow", "initial.kind": "block",
            "initial.from": 1 / 3, "initial.to": 0.3833333333333333, "initial.depth": 0.09998258780519778,
            "initial.velocity": 0.5263081706712964}


@pytest.mark.parametrize("limiter", chute.limiter_names())
@pytest.mark.parametrize("cfl", [0.1, 0.45])
def test_every_limiter_completes_the_sliding_block(limiter, cfl):
    r = chute.run(chute.Scenario.default().with_values({**COLLAPSE, "numerics.limiter": limiter, "numerics.cfl": cfl}))
    check_run(r)
    # the block's own speed plus 2 sqrt(g K h) of its depth bounds every speed (Ritter's front)
    bound = 0.5263081706712964 + 2 * (9.81 * 0.5 * 0.09998258780519778) ** 0.5
    assert r.series["u_max"].max() < bound
