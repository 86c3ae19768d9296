"""Running a scenario through the C++ solver (the GIL is released; Ctrl-C stops the run), and
continuing a run from a checkpoint; optionally with a progress bar."""

from __future__ import annotations

import contextlib
import os
from typing import Callable, Union

import numpy as np

from . import _core
from ._core import OutputError, ScenarioError
from .results import Result
from .scenario import Scenario, checked_text

__all__ = ["run", "resume"]

# progress=: False, True (a tqdm bar) or a function report(t, t_end, steps)
Progress = Union[bool, Callable[[float, float, int], object], None]


def run(scenario: Scenario | str | os.PathLike, h=None, u=None, *,
        checkpoint: str | os.PathLike | None = None, output: str | os.PathLike | None = None,
        progress: Progress = False) -> Result:
    """Run ``scenario`` (a Scenario or a TOML file) from t = 0 to output.t_end.

    ``h`` (m) and ``u`` (m/s), arrays of numerics.cells values, replace the scenario's initial
    state (u defaults to 0; dry cells get u = 0). A numerical fault returns an incomplete Result
    (``complete`` False, ``message`` says why); Ctrl-C raises KeyboardInterrupt("interrupted by SIGINT
    at t = ... s").

    ``checkpoint``: a file that receives checkpoints every ``output.checkpoint_interval`` seconds or
    ``output.checkpoint_steps`` steps, and once more when Ctrl-C stops the run; :func:`resume`
    continues from it with the same result, bit for bit, as a run never stopped. It may replace only
    a checkpoint (or nothing).

    ``output``: a file the result is written to, as by ``chute_sim run -o``: when Ctrl-C stops the run,
    the run so far with the state to continue from (instead of the extra checkpoint); when the run
    completes, the checkpoint is removed if this run wrote it.

    Both files are checked before the run (OutputError): not the scenario file, not each other, a new
    file or a regular file the user may write.

    ``progress``: True shows a progress bar of the simulated time with the time left (tqdm, in a terminal
    or a notebook: ``pip install chute[progress]``); a function ``report(t, t_end, steps)`` (s, s, time
    steps so far) is called instead. Either is called at most every 0.1 s of wall time, so it does not
    slow the run, and once when it ends; an exception it raises stops the run as Ctrl-C does.
    """
    if not isinstance(scenario, (Scenario, str, os.PathLike)):
        raise ScenarioError(f"scenario must be a chute.Scenario or a TOML file, got {type(scenario).__name__}")
    if not isinstance(scenario, Scenario):
        scenario = Scenario.from_toml(scenario)
    if h is None and u is not None:
        raise ScenarioError("initial u needs an initial h")
    if h is not None:
        h = _cells(h, "h")
        u = np.zeros_like(h) if u is None else _cells(u, "u")
    checkpoint, output = _path(checkpoint, "checkpoint"), _path(output, "output")
    with _reporter(progress) as report:
        # the scenario's own text and overrides, parsed by the same C++ path as chute_sim --set
        data = _core.run(scenario.text, scenario.source, list(scenario._overrides), h, u, checkpoint, output, report)
        _last_report(report, data, scenario.get("output.t_end"))
    return Result(data, scenario)


def resume(path: str | os.PathLike, *, checkpoint: str | os.PathLike | None = None,
           output: str | os.PathLike | None = None, progress: Progress = False) -> Result:
    """Continue the run saved in ``path`` (a checkpoint, or the output of an interrupted
    ``chute_sim run``) to its output.t_end; the Result is the whole run. Raises OutputError if the
    file holds no state to continue from; warns (RuntimeWarning) when another build computed it, as the
    continued run is then bitwise the uninterrupted one only for the same source and flags.
    ``checkpoint``, ``output`` and ``progress`` as for :func:`run`; both files may be ``path`` itself
    (continuing in place)."""
    path = checked_text(path, "checkpoint to resume", OutputError, path=True)
    checkpoint, output = _path(checkpoint, "checkpoint"), _path(output, "output")
    with _reporter(progress) as report:
        data = _core.resume(path, checkpoint, output, report)
        scenario = Scenario.from_text(data["scenario"], path)
        _last_report(report, data, scenario.get("output.t_end"))
    return Result(data, scenario)


@contextlib.contextmanager
def _reporter(progress: Progress):
    """The report(t, t_end, steps) function for the C++ time loop: None, the user's, or one that moves a
    tqdm bar over the simulated time (closed when the run ends)."""
    if progress is None or progress is False:
        yield None
        return
    if callable(progress):
        yield progress
        return
    if progress is not True:
        raise ScenarioError(f"progress must be True, False or a function report(t, t_end, steps), got "
                            f"{type(progress).__name__}")
    try:
        from tqdm.auto import tqdm
    except ImportError:
        raise ImportError("chute.run(progress=True) needs tqdm: pip install chute[progress] (or pass a function "
                          "report(t, t_end, steps))") from None
    with tqdm(total=1.0, unit="s", desc="chute", bar_format="{desc}: {percentage:3.0f}%|{bar}| t = {n:.3f} / "
              "{total:g} s [{elapsed} elapsed, {remaining} left{postfix}]") as bar:
        def report(t: float, t_end: float, steps: int) -> None:
            bar.total = t_end
            bar.set_postfix_str(f"{steps} steps", refresh=False)
            bar.update(t - bar.n)
        yield report


def _last_report(report, data: dict, t_end: float) -> None:
    """The report at the time the run reached (the time loop's come at most every 0.1 s)."""
    if report is not None and len(data["series"]["time"]):
        report(float(data["series"]["time"][-1]), t_end, int(data["steps"]))


def _path(p: str | os.PathLike | None, what: str) -> str:
    """The file name for the C++ side, "" for none; a name given empty, or one that cannot reach the
    C++ side whole, is refused."""
    if p is None:
        return ""
    p = checked_text(p, what, OutputError, path=True)
    if not p:
        raise OutputError("cannot write '': the file name is empty")
    return p


def _cells(values, name: str) -> np.ndarray:
    """Initial cell values as float: a plain 1-D array (or sequence) of real numbers, else ScenarioError.
    bool, datetime64 and object arrays are refused, and so are masked arrays (the mask would be lost)."""
    if isinstance(values, np.ma.MaskedArray):
        raise ScenarioError(f"initial {name} must be a plain array of real numbers, got a masked array")
    try:
        a = np.asarray(values)
    except ValueError as e:  # ragged nested sequences
        raise ScenarioError(f"initial {name} must be a 1-D array of real numbers: {e}") from None
    if a.dtype.kind not in "fiu":
        raise ScenarioError(f"initial {name} must be real numbers (float or int), got dtype {a.dtype}")
    if a.ndim != 1:
        raise ScenarioError(f"initial {name} must be 1-D (one value a cell), got {a.ndim}-D")
    return a.astype(float)
