"""Running a scenario through the C++ solver (the GIL is released; Ctrl-C stops the run)."""

from __future__ import annotations

import os

import numpy as np

from . import _core
from .results import Result
from .scenario import Scenario

__all__ = ["run"]


def run(scenario: Scenario | str | os.PathLike, h=None, u=None) -> Result:
    """Run ``scenario`` (a Scenario or a TOML file) from t = 0 to output.t_end.

    ``h`` (m) and ``u`` (m/s), arrays of numerics.cells values, replace the scenario's initial
    state (u defaults to 0; dry cells get u = 0). A numerical fault returns an incomplete Result
    (``complete`` False, ``message`` says why); Ctrl-C raises KeyboardInterrupt.
    """
    if not isinstance(scenario, Scenario):
        scenario = Scenario.from_toml(scenario)
    if h is None and u is not None:
        raise ValueError("initial u needs an initial h")
    if h is not None:
        h = np.asarray(h, dtype=float)
        u = np.zeros_like(h) if u is None else np.asarray(u, dtype=float)
    # the scenario's own text and overrides, parsed by the same C++ path as chute_sim --set
    return Result(_core.run(scenario.text, scenario.source, list(scenario.overrides), h, u), scenario)
