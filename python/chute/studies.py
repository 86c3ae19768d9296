"""The studies of Pudasaini & Kroener (2008), Figs. 3-11, as a registry of scenario variants.

A study is a base scenario (the paper's benchmark, chute's defaults; or a scenario file) plus ``base``
overrides shared by every variant, and named variants, each a dict of dotted-key overrides exactly as
for :meth:`Scenario.with_values`. It also says which snapshots the paper shows (``times``, s; the
paper's panel k is at 1.00 + (k - 2) * 0.2655 s) and how to draw it (``kind``, ``view``, ``window``,
``exaggeration``)::

    import chute.studies as st
    st.STUDIES["fig06_phi"].scenarios(fast=True)      # {"phi=30": Scenario, ...}
    results = st.run_study("fig06_phi", fast=True)    # variants run in parallel processes
    st.STUDIES["fig06_phi"].figure(results).savefig("fig06_phi.png")

The studies are defined in ``scenarios/studies/pudasaini2008.toml`` (installed as ``chute/studies.toml``);
the scenario files under ``scenarios/`` stay plain scenarios (the C++ reader accepts no extra tables).

Cost: one benchmark variant takes ~1.4 s at 2000 cells (10 s simulated; ~2 s for the 14 s of Fig. 7)
and ~0.05 s at 400 cells (``fast=True``). A whole study takes ~5-9 s full and under a second fast with
2 workers (then mostly process start-up). ``chute study --list`` prints the registry, ``chute study NAME
-o DIR [--fast]`` writes DIR/NAME.png.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
from dataclasses import dataclass, field
from importlib import resources
from typing import Any, Mapping

from . import _core, plot
from .results import Result
from .run import run
from .scenario import Scenario, tomllib

__all__ = ["Study", "STUDIES", "StudyUnavailable", "run_study", "panel_times", "FAST_CELLS", "PAPER_PANELS"]

FAST_CELLS = 400  # numerics.cells with fast=True (default 2000)
PAPER_PANELS = (2, 4, 6, 8, 11, 15, 20, 22)  # panels shown for the comparison studies (the text names 2, 4, 8, 15, 20, 22)


class StudyUnavailable(RuntimeError):
    """The study needs scenario keys this build of chute does not know yet."""


def panel_times(*panels: int) -> tuple[float, ...]:
    """s, the paper's times of panels k: 1.00 + (k - 2) * 0.2655."""
    return tuple(round(plot.paper_time(k), 4) for k in panels)


@dataclass(frozen=True)
class Study:
    """One figure of the paper: variants of a base scenario, and how to draw them.

    kind: "compare" (one column per variant), "overlay" (the variants' free surfaces together, a panel
    per time), "panels" (one result, a panel per time) or "shock" (Fig. 11: shock position and u_max).
    window: m before the wall shown, None the whole channel, "auto" fit to the flow (see
    :func:`chute.plot.panels`). requires: scenario keys the study needs (it is unavailable until the
    validator knows them).
    """

    name: str
    figure_name: str  # "Fig. 4"
    description: str
    variants: Mapping[str, Mapping[str, Any]]
    base: Mapping[str, Any] = field(default_factory=dict)
    source: str | None = None  # a scenario file; None: the built-in benchmark (scenarios/pudasaini2008.toml)
    times: tuple[float, ...] = panel_times(*PAPER_PANELS)
    kind: str = "compare"
    view: str = "bed"
    window: float | str | None = "auto"  # m before the wall; None: whole channel; "auto": fit to the flow
    exaggeration: float = 1.0
    requires: tuple[str, ...] = ()

    @property
    def available(self) -> bool:
        """True when every key in ``requires`` is known to the scenario validator."""
        return set(self.requires) <= set(_core.scenario_keys())

    def _check(self):
        if not self.available:
            missing = sorted(set(self.requires) - set(_core.scenario_keys()))
            raise StudyUnavailable(f"study {self.name} ({self.figure_name}) needs the scenario key(s) "
                                   f"{', '.join(missing)}, which this build of chute does not know yet")

    def scenarios(self, fast: bool = False) -> dict[str, Scenario]:
        """variant -> validated Scenario; fast: numerics.cells = FAST_CELLS. StudyUnavailable if needed."""
        self._check()
        start = Scenario.default() if self.source is None else Scenario.from_toml(self.source)
        common = {**self.base, **({"numerics.cells": FAST_CELLS} if fast else {})}
        return {name: start.with_values({**common, **values}) for name, values in self.variants.items()}

    def labels(self, results: Mapping[str, Result]) -> dict[str, str]:
        """variant -> its label in words: the values of the keys the variants set, with symbols and
        units ("zeta=15" -> "ζ = 15°", "zeta=15 s!=0" -> "ζ = 15°, s ≠ 0"); the name if none is set."""
        keys = list(dict.fromkeys(key for values in self.variants.values() for key in values))
        return {name: ", ".join(plot.parameter_label(key, r.scenario.get(key)) for key in keys) or name
                for name, r in results.items()}

    def figure(self, results: Mapping[str, Result]):
        """The study's figure from ``run_study``'s results, captioned with the figure of the paper and
        the parameters its variants share; returns a matplotlib Figure."""
        look = dict(window=self.window, exaggeration=self.exaggeration, view=self.view)
        caption = plot.describe(list(results.values()), f"{self.figure_name} (study {self.name})")
        if self.kind in ("compare", "overlay"):
            labels = self.labels(results)
            named = {labels[name]: r for name, r in results.items()}
            return plot.compare(named, self.times, overlay=self.kind == "overlay", caption=caption, **look)
        result = next(iter(results.values()))
        if self.kind == "panels":
            return plot.panels(result, self.times, caption=caption, **look)
        if self.kind == "shock":
            return plot.shock_figure(result, caption=caption)
        raise ValueError(f"unknown study kind {self.kind!r}")


def _load(text: str) -> dict[str, Study]:
    """The registry from the TOML text of ``scenarios/studies/pudasaini2008.toml``."""
    studies = {}
    for name, t in tomllib.loads(text).items():
        window = t.get("window", "auto")
        times = panel_times(*t.get("panels", PAPER_PANELS)) + tuple(t.get("extra_times", ()))
        studies[name] = Study(name, t["figure"], t["description"], t["variants"], base=t.get("base", {}),
                              times=times, kind=t.get("kind", "compare"), window=window or None,
                              exaggeration=t.get("exaggeration", 1.0), requires=tuple(t.get("requires", ())),
                              view=t.get("view", "bed"), source=t.get("source"))
    return studies


STUDIES: dict[str, Study] = _load((resources.files(__package__) / "studies.toml").read_text())


def _context():
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")


def run_study(name: str, fast: bool = False, workers: int | None = None) -> dict[str, Result]:
    """Run every variant of STUDIES[name]; returns {variant: Result} in the registry's order.

    Variants run in parallel processes (forkserver, else spawn), ``workers`` of them (default: the
    CPU count, at most one per variant); workers = 1 runs them here. StudyUnavailable if the study
    needs keys this build lacks; KeyError for an unknown study.
    """
    try:
        study = STUDIES[name]
    except KeyError:
        raise KeyError(f"no study {name!r}; have {', '.join(STUDIES)}") from None
    scenarios = study.scenarios(fast)
    workers = max(1, min(workers or os.cpu_count() or 1, len(scenarios)))
    if workers == 1:
        return {variant: run(sc) for variant, sc in scenarios.items()}
    with cf.ProcessPoolExecutor(max_workers=workers, mp_context=_context()) as pool:
        futures = {variant: pool.submit(run, sc) for variant, sc in scenarios.items()}
        return {variant: f.result() for variant, f in futures.items()}
