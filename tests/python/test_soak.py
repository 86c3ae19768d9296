"""Soak check: scenarios/soak.toml runs more than 10^6 time steps (sloshing in a closed box, wet and
dry cells coming and going); the mass balance must stay at round-off for the whole run."""

import subprocess

import numpy as np

import chute
from conftest import REPO
from test_cli import command


def test_a_million_steps_keep_the_mass_balance_at_round_off(tmp_path):
    out = tmp_path / "soak.h5"
    r = subprocess.run(command("chute_sim") + ["run", str(REPO / "scenarios" / "soak.toml"), "-o", str(out), "-q"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    result = chute.load(out)
    assert result.complete and result.steps >= 1_000_000
    volume = result.series["volume"]
    drift = np.abs(volume - volume[0]) / volume[0]
    # a closed box: nothing enters or leaves; 1e-12 is ~5000 ulps, round-off over 1.2e6 steps is far below
    assert drift.max() < 1e-12, drift.max()
    assert (result.h >= 0).all() and np.isfinite(result.u).all()
    assert result.series["u_max"][-1] > 0.0  # still moving at the end: the soak exercised the scheme throughout
    print(f"soak: {result.steps} steps, worst relative mass drift {drift.max():.2e}, drift at the end {drift[-1]:.2e}")
