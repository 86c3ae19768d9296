"""Shared fixtures: the paper's benchmark on a coarse grid (200 cells, to t = 3 s), run once."""

import os
import shutil
import signal
import sys
import sysconfig
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

import chute  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "benchmarks"))  # the developer tool benchmarks/bench.py imports as `bench`
COARSE = {"numerics.cells": 200, "output.t_end": 3.0}


def installed_program(name):
    """The program from this environment's scripts folder (where the wheel puts it), else from PATH."""
    return shutil.which(name, path=os.pathsep.join([sysconfig.get_path("scripts"), os.environ.get("PATH", "")]))


def restore_sigint():
    """preexec_fn of a child that a test stops with SIGINT. A shell without job control (`pytest &`, CI
    scripts) starts a background command with SIGINT ignored, and a child inherits that: Python then
    installs no KeyboardInterrupt and the signal does nothing. The child gets the default back."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.fixture
def sigint_raises():
    """SIGINT raises KeyboardInterrupt in this process during the test, even where pytest was started
    with SIGINT ignored (restore_sigint); the handler it found is put back afterwards."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.fixture(scope="session")
def coarse():
    return chute.Scenario.default().with_values(COARSE)


@pytest.fixture(scope="session")
def coarse_result(coarse):
    return chute.run(coarse)


FIVE_COLOURS = [{"name": c, "volume": 3.0} for c in ("grey", "blue", "green", "yellow", "red")]


@pytest.fixture(scope="session")
def stratified_result():
    """The paper's Fig. 8 release, 5 x 3 l, on 200 cells to rest (9 s)."""
    return chute.run(chute.Scenario.default().with_values({
        "inflow.materials": FIVE_COLOURS, "numerics.cells": 200, "output.t_end": 9.0,
        "output.times": [2.0, 4.0, 9.0]}))
