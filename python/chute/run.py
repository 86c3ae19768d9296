"""Running a scenario through the C++ solver (the GIL is released; Ctrl-C stops the run), and
continuing a run from a checkpoint."""

from __future__ import annotations

import os

import numpy as np

from . import _core
from .results import Result
from .scenario import Scenario

__all__ = ["run", "resume"]


def run(scenario: Scenario | str | os.PathLike, h=None, u=None, *,
        checkpoint: str | os.PathLike | None = None) -> Result:
    """Run ``scenario`` (a Scenario or a TOML file) from t = 0 to output.t_end.

    ``h`` (m) and ``u`` (m/s), arrays of numerics.cells values, replace the scenario's initial
    state (u defaults to 0; dry cells get u = 0). A numerical fault returns an incomplete Result
    (``complete`` False, ``message`` says why); Ctrl-C raises KeyboardInterrupt.

    ``checkpoint``: a file that receives checkpoints every ``output.checkpoint_interval`` seconds or
    ``output.checkpoint_steps`` steps, and once more when Ctrl-C stops the run; :func:`resume`
    continues from it with the same result, bit for bit, as a run never stopped.
    """
    if not isinstance(scenario, Scenario):
        scenario = Scenario.from_toml(scenario)
    if h is None and u is not None:
        raise ValueError("initial u needs an initial h")
    if h is not None:
        h = np.asarray(h, dtype=float)
        u = np.zeros_like(h) if u is None else np.asarray(u, dtype=float)
    # the scenario's own text and overrides, parsed by the same C++ path as chute_sim --set
    data = _core.run(scenario.text, scenario.source, list(scenario.overrides), h, u, _path(checkpoint))
    return Result(data, scenario)


def resume(path: str | os.PathLike, *, checkpoint: str | os.PathLike | None = None) -> Result:
    """Continue the run saved in ``path`` (a checkpoint, or the output of an interrupted
    ``chute_sim run``) to its output.t_end; the Result is the whole run. Raises OutputError if the
    file holds no state to continue from. ``checkpoint`` as for :func:`run`."""
    data = _core.resume(os.fspath(path), _path(checkpoint))
    return Result(data, Scenario.from_text(data["scenario"], os.fspath(path)))


def _path(p: str | os.PathLike | None) -> str:
    return "" if p is None else os.fspath(p)
