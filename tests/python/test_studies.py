"""chute.studies: the paper's studies have the paper's parameters, and run in parallel processes."""

import numpy as np
import pytest

import chute
import chute.studies as st
from conftest import REPO

BENCHMARK = {"channel.slope": 50.0, "material.internal_friction": 33.0, "material.bed_friction": 22.0,
             "inflow.depth": 0.06, "inflow.velocity": 0.37, "inflow.volume": 15.0, "channel.length": 2.0,
             "numerics.limiter": "minmod", "physics.earth_pressure": "savage-hutter", "physics.friction": "coulomb",
             "physics.net_driving": True}

# study -> (varied keys, their values per variant in order); every other benchmark key keeps its value
PAPER = {
    "fig03": {"numerics.limiter": ["minmod", "woodward", "superbee"]},
    "fig04": {"channel.slope": [15.0, 25.0, 30.0, 35.0, 50.0]},
    "fig05": {"channel.slope": [15.0, 15.0, 20.0, 20.0], "physics.net_driving": [False, True, False, True]},
    "fig06_phi": {"material.internal_friction": [30.0, 35.0, 40.0, 45.0]},
    "fig06_delta": {"material.bed_friction": [10.0, 15.0, 20.0, 25.0]},
    "fig07_velocity": {"inflow.velocity": [0.25, 0.37, 0.5, 0.75]},
    "fig07_height": {"inflow.depth": [0.04, 0.06, 0.08, 0.10]},
    "fig09": {},
    "fig10": {"physics.earth_pressure": ["savage-hutter", "hydrostatic", "hydrostatic"],
               "physics.friction": ["coulomb", "coulomb", "none"]},
    "fig11": {},
}


def test_registry_covers_every_figure():
    assert list(st.STUDIES) == ["fig03", "fig04", "fig05", "fig06_phi", "fig06_delta", "fig07_velocity",
                                "fig07_height", "fig08", "fig09", "fig10", "fig11", "inflow_models"]
    figures = {s.figure_name.split()[1] for s in st.STUDIES.values()}
    assert figures == {str(k) for k in range(3, 12)}


@pytest.mark.parametrize("name", list(PAPER))
def test_study_scenarios_have_the_papers_parameters(name):
    study = st.STUDIES[name]
    scenarios = study.scenarios()
    varied = PAPER[name]
    assert len(scenarios) == len(study.variants)
    for key, values in varied.items():
        got = [sc.get(key) for sc in scenarios.values()]
        assert got == (pytest.approx(values) if isinstance(values[0], float) else values), key
    for key, value in BENCHMARK.items():
        if key not in varied:
            assert {sc.get(key) for sc in scenarios.values()} == {value}, key
    for sc in scenarios.values():
        assert sc.get("numerics.cells") == 2000
        # every panel time is a snapshot of the run (output.times, output.every, or t_end)
        snapshots = sc.snapshot_times
        assert all(min(abs(t - s) for s in snapshots) < 1e-9 for t in study.times), name


def test_fast_scenarios_are_coarse():
    for study in st.STUDIES.values():
        if study.available:
            assert {sc.get("numerics.cells") for sc in study.scenarios(fast=True).values()} == {st.FAST_CELLS}


def test_panel_times_are_the_papers():
    assert st.panel_times(2, 4, 8, 15) == (1.0, 1.531, 2.593, 4.4515)
    assert st.STUDIES["fig09"].times == st.panel_times(*range(1, 23)) and len(st.STUDIES["fig09"].times) == 22
    assert st.STUDIES["fig05"].exaggeration == 2.0  # "the vertical axis is amplified by a factor of 2"
    assert st.STUDIES["fig07_velocity"].scenarios()["u_s=0.25"].get("output.t_end") == 14.0  # 15 l take 10 s


def test_stratified_study_releases_five_materials():
    study = st.STUDIES["fig08"]
    assert study.requires == ("inflow.materials",) and study.available
    sc = study.scenarios()["stratified"]  # 5 x 3 l in the paper's order
    assert sc.get("inflow.volume") == 15.0
    assert sc.get("inflow.materials") == [{"name": c, "volume": 3.0} for c in ("grey", "blue", "green", "yellow", "red")]


def test_a_study_needing_an_unknown_key_is_unavailable():
    study = st.Study("demo", "Fig. 0", "needs a key no build has", {"one": {}}, requires=("inflow.no_such_key",))
    assert not study.available
    with pytest.raises(st.StudyUnavailable, match="demo .Fig. 0. needs the scenario key.s. inflow.no_such_key"):
        study.scenarios(fast=True)


def test_run_study_in_parallel_processes():
    results = st.run_study("fig03", fast=True, workers=2)
    assert list(results) == ["minmod", "woodward", "superbee"]
    assert all(isinstance(r, chute.Result) and r.complete for r in results.values())
    assert [r.scenario.get("numerics.limiter") for r in results.values()] == list(results)
    assert all(r.h.shape[1] == st.FAST_CELLS for r in results.values())
    # the same numbers as a run in this process (the code path is deterministic) ...
    here = chute.run(st.STUDIES["fig03"].scenarios(fast=True)["superbee"])
    np.testing.assert_array_equal(results["superbee"].h, here.h)
    # ... and the limiters do differ
    assert not np.array_equal(results["minmod"].h, results["superbee"].h)
    fig = st.STUDIES["fig03"].figure(results)
    assert len(fig.axes) == len(st.STUDIES["fig03"].times) * 3
    with pytest.raises(KeyError, match="no study 'fig99'"):
        st.run_study("fig99")


def test_scenario_files_validate():
    files = sorted((REPO / "scenarios").glob("*.toml"))
    assert {f.name for f in files} >= {"pudasaini2008.toml", "dam_break.toml", "reflected_bore.toml"}
    for f in files:
        chute.Scenario.from_toml(f)


def test_dam_break_demo_meets_ritter():
    r = chute.run(chute.Scenario.from_toml(REPO / "scenarios/dam_break.toml"))
    assert r.complete
    h0, x0, c0 = 0.1, 1.0, np.sqrt(9.81 * 0.1)
    for k, t in enumerate(r.time):
        at_dam = np.interp(x0, r.x, r.h[k])
        assert at_dam == pytest.approx(4 / 9 * h0, rel=0.03)  # Ritter: h(x0) = 4 h0 / 9 for all t > 0
        xi = (r.x - x0) / t
        exact = np.where(xi < 2 * c0, np.minimum((2 * c0 - xi) ** 2 / (9 * 9.81), h0), 0.0)
        assert np.abs(r.h[k] - exact).max() < 0.05 * h0, t


def test_reflected_bore_demo_meets_rankine_hugoniot():
    r = chute.run(chute.Scenario.from_toml(REPO / "scenarios/reflected_bore.toml"))
    heap = r.h[-1][-20:].mean()
    assert heap == pytest.approx(0.0577, rel=0.02)
    jump = r.x[np.argmax(r.h[-1] > (0.01 + 0.0577) / 2)]
    assert jump == pytest.approx(0.790, abs=0.02)
