"""``chute paper``: every study of Pudasaini & Kroener (2008), its figures, and its claims checked.

Runs every available study of :mod:`chute.studies` (variants in parallel processes), writes one PNG per
study and ``summary.md`` / ``summary.json``: the diagnostics of every variant, and for every claim the
paper makes about a study a line with the claim, the numbers measured here, and PASS or FAIL.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable, Mapping

import numpy as np

from . import plot
from .results import Result
from .studies import STUDIES, run_study

__all__ = ["Check", "CLAIMS", "check_claims", "run_paper", "surface_angle", "deposit_slope", "front_steepness"]

Results = Mapping[str, Mapping[str, Result]]  # study -> variant -> Result


@dataclass
class Check:
    claim: str     # the paper's statement
    where: str     # its section or figure
    measured: str  # the numbers measured here
    passed: bool

    def __post_init__(self):
        self.passed = bool(self.passed)  # numpy booleans -> bool, for JSON


# --- measurements on one result --------------------------------------------------------------------

def _final(res: Result, column: str) -> float:
    return float(res.series[column][-1])


def deposit_slope(res: Result, snapshot: int = -1) -> float:
    """Mean bed-normal depth gradient dh/dx over the middle half of the deposit: the run of cells
    deeper than 1 mm that ends at the downstream end (NaN if the flow has not reached it)."""
    h, x = res.h[snapshot], res.x
    shallow = np.nonzero(h <= 1e-3)[0]
    toe = shallow[-1] + 1 if shallow.size else 0
    if toe >= len(x) - 2:
        return math.nan
    a, b = x[toe] + 0.25 * (x[-1] - x[toe]), x[toe] + 0.75 * (x[-1] - x[toe])
    inside = (x >= a) & (x <= b)
    return float(np.polyfit(x[inside], h[inside], 1)[0]) if inside.sum() >= 3 else math.nan


def surface_angle(res: Result, snapshot: int = -1) -> float:
    """deg, the deposit's free surface against the horizontal: zeta - atan(dh/dx)."""
    return res.scenario["channel.slope"] - math.degrees(math.atan(deposit_slope(res, snapshot)))


def front_steepness(res: Result, t: float) -> float:
    """The steepest depth gradient dh/dx of the granular jump at time t (the shock front's slope
    against the bed; the paper's Fig. 3 compares how upright the front stands)."""
    h = res.h[res.snapshot(t)]
    return float(np.max(np.diff(h)) / (res.x[1] - res.x[0]))


def _reaches_wall(res: Result) -> bool:
    return math.isfinite(res.summary()["impact_time"])


# --- the claims ------------------------------------------------------------------------------------

def _limiters(r: Results) -> Check:
    t = 2.593
    g = {name: front_steepness(res, t) for name, res in r["fig03"].items()}
    return Check("The shock front is sharpest with superbee and most diffuse with minmod, woodward in between",
                 "sec. IV A, Fig. 3", ", ".join(f"{k} {v:.1f}" for k, v in g.items()) + f" (steepest dh/dx at {t} s)",
                 g["minmod"] < g["woodward"] < g["superbee"])


def _slope_15(r: Results) -> Check:
    res = r["fig04"]["zeta=15"]
    front = _final(res, "front")
    return Check("At zeta = 15 deg the mass never reaches the wall", "sec. IV B, Fig. 4",
                 f"front at {front:.3f} m of {res.scenario['channel.length']} m at t = {res.time[-1]:g} s",
                 not _reaches_wall(res))


def _slope_25(r: Results) -> Check:
    res = r["fig04"]["zeta=25"]
    slope = deposit_slope(res)
    return Check("At zeta = 25 deg the mass reaches the wall and the deposit's free surface is almost parallel "
                 "to the bed", "sec. IV B, Fig. 4",
                 f"impact at {res.summary()['impact_time']:.2f} s, final dh/dx = {slope:.3f} "
                 f"(surface {surface_angle(res):.1f} deg from horizontal against the bed's 25)",
                 _reaches_wall(res) and abs(slope) < 0.1)


def _slope_steep(r: Results) -> Check:
    names = ["zeta=30", "zeta=35", "zeta=50"]
    t = 4.45
    wall = [float(np.interp(t, r["fig04"][n].series["time"], r["fig04"][n].series["h_wall"])) for n in names]
    support = [float(np.interp(t, r["fig04"][n].series["time"], r["fig04"][n].series["support"])) for n in names]
    return Check("For zeta >= 30 deg the deposit at the wall gets higher and the support shorter as zeta grows",
                 "sec. IV B, Fig. 4",
                 ", ".join(f"{n}: h_wall {hw:.3f} m, support {s:.3f} m" for n, hw, s in zip(names, wall, support))
                 + f" at {t} s",
                 all(a < b for a, b in zip(wall, wall[1:])) and all(a > b for a, b in zip(support, support[1:])))


def _net_driving(r: Results) -> Check:
    times = {v: r["fig05"][v].summary()["impact_time"] for v in r["fig05"]}
    ok = all(times[f"zeta={z} s=0"] < times[f"zeta={z} s!=0"] or
             (math.isfinite(times[f"zeta={z} s=0"]) and not math.isfinite(times[f"zeta={z} s!=0"])) for z in (15, 20))
    return Check("With s = 0 the flow reaches the wall earlier than with s != 0, at zeta = 15 and 20 deg",
                 "sec. IV B, Fig. 5", ", ".join(f"{v}: impact {t:.2f} s" for v, t in times.items()), ok)


def _internal_friction(r: Results) -> Check:
    names = list(r["fig06_phi"])  # phi ascending
    wall = [_final(r["fig06_phi"][n], "h_wall") for n in names]
    support = [_final(r["fig06_phi"][n], "support") for n in names]
    return Check("Smaller phi gives a higher deposit at the wall and a shorter support", "sec. IV C, Fig. 6",
                 ", ".join(f"{n}: h_wall {hw:.3f} m, support {s:.3f} m" for n, hw, s in zip(names, wall, support)),
                 all(a > b for a, b in zip(wall, wall[1:])) and all(a < b for a, b in zip(support, support[1:])))


def _bed_friction(r: Results) -> Check:
    wall = {n: _final(res, "h_wall") for n, res in r["fig06_delta"].items()}
    spread = (max(wall.values()) - min(wall.values())) / np.mean(list(wall.values()))
    phi = [_final(res, "h_wall") for res in r["fig06_phi"].values()]
    phi_spread = (max(phi) - min(phi)) / np.mean(phi)
    return Check("delta changes the final deposit little (phi changes it much more)", "sec. IV C, Fig. 6",
                 f"final h_wall varies by {100 * spread:.1f} % over delta = 10..25 deg, "
                 f"by {100 * phi_spread:.1f} % over phi = 30..45 deg", spread < 0.1 and spread < phi_spread)


def _inlet(study: str, what: str) -> Callable[[Results], Check]:
    def check(r: Results) -> Check:
        runs = r[study]  # in increasing inlet velocity or height
        first = next(iter(runs.values()))
        final = np.array([res.h[-1] for res in runs.values()])
        shape = float(np.max(np.abs(final - final[0])) / np.max(final[0]))
        impacts = [res.summary()["impact_time"] for res in runs.values()]
        delivered = [1e3 * res.summary()["released"] for res in runs.values()]
        return Check(f"A higher inlet {what} reaches the wall earlier; the final deposits have the same shape",
                     "sec. IV D, Fig. 7",
                     f"impact times {', '.join(f'{t:.2f}' for t in impacts)} s; final profiles differ by at most "
                     f"{100 * shape:.1f} % of the largest depth (t = {first.time[-1]:g} s); delivered "
                     f"{', '.join(f'{v:.2f}' for v in delivered)} l",
                     all(a > b for a, b in zip(impacts, impacts[1:])) and shape < 0.1)
    return check


def _earth_pressure(r: Results) -> Check:
    runs = r["fig10"]
    wall = {n: _final(res, "h_wall") for n, res in runs.items()}
    support = {n: _final(res, "support") for n, res in runs.items()}
    level = surface_angle(runs["ideal fluid"])  # deg from horizontal; frictionless, it still sloshes at t_end
    names = ["savage-hutter K", "K=1", "ideal fluid"]
    return Check("K = 1 gives a deeper heap with a shorter support than Savage-Hutter K; the ideal fluid the "
                 "deepest and shortest, with a nearly horizontal free surface (lake at rest)", "sec. V B, Fig. 10",
                 ", ".join(f"{n}: h_wall {wall[n]:.3f} m, support {support[n]:.3f} m" for n in names)
                 + f"; ideal-fluid surface {level:.1f} deg from horizontal",
                 wall["savage-hutter K"] < wall["K=1"] < wall["ideal fluid"]
                 and support["savage-hutter K"] > support["K=1"] > support["ideal fluid"] and abs(level) < 5.0)


def _repose(r: Results) -> Check:
    res = r["fig09"]["benchmark"]
    angle = surface_angle(res)
    return Check("The deposit's free surface ends close to the angle of repose, about 33 deg", "sec. V, Fig. 9",
                 f"{angle:.1f} deg from the horizontal at t = {res.time[-1]:g} s", abs(angle - 33.0) < 3.0)


def _supplied(s) -> np.ndarray:
    """Series rows while the silo still supplies the heap: from 1.5 s (the heap has formed) until the
    silo is empty or 6.5 s, whichever is first (the paper's Fig. 11 spans the supply)."""
    empty = s["time"][np.argmax(s["released"] >= s["released"][-1] * (1 - 1e-9))]
    return np.isfinite(s["shock"]) & (s["time"] >= 1.5) & (s["time"] <= min(6.5, empty))


def _shock_concave(r: Results) -> Check:
    s = r["fig11"]["benchmark"].series
    ok = _supplied(s)
    t, x = s["time"][ok], s["shock"][ok]
    curvature, speed, _ = np.polyfit(t, x, 2)
    return Check("The shock moves upslope as a concave (upward) function of time", "sec. V C, Fig. 11 top",
                 f"shock(t) = {_:.3f} {speed:+.3f} t {curvature:+.4f} t^2 m on [{t[0]:.1f}, {t[-1]:.2f}] s "
                 "(while the silo supplies the heap)",
                 bool(np.all(np.diff(x) <= 1e-9)) and x[-1] < x[0] and curvature > 0)


def _u_max(r: Results) -> Check:
    s = r["fig11"]["benchmark"].series
    ok = _supplied(s)
    shock, u = s["shock"][ok], s["u_max"][ok]
    fit = np.polyfit(shock, u, 1)[0]
    return Check("u_max decreases as the shock travels upslope", "sec. V C, Fig. 11 bottom",
                 f"u_max from {u[0]:.2f} to {u[-1]:.2f} m/s as the shock moves from {shock[0]:.2f} to "
                 f"{shock[-1]:.2f} m (paper: 4.1 to 3.28 m/s); slope d u_max / d x = {fit:.2f} 1/s",
                 u[-1] < u[0] and fit > 0)


CLAIMS: list[tuple[tuple[str, ...], Callable[[Results], Check]]] = [
    (("fig03",), _limiters), (("fig04",), _slope_15), (("fig04",), _slope_25), (("fig04",), _slope_steep),
    (("fig05",), _net_driving), (("fig06_phi",), _internal_friction), (("fig06_delta", "fig06_phi"), _bed_friction),
    (("fig07_velocity",), _inlet("fig07_velocity", "velocity")), (("fig07_height",), _inlet("fig07_height", "height")),
    (("fig10",), _earth_pressure), (("fig09",), _repose), (("fig11",), _shock_concave), (("fig11",), _u_max),
]


def check_claims(results: Results) -> list[Check]:
    """Every claim whose studies are in ``results``."""
    return [claim(results) for needs, claim in CLAIMS if all(s in results for s in needs)]


# --- the whole paper -------------------------------------------------------------------------------

def _table(results: Results) -> dict:
    """study -> variant -> summary() (the diagnostics table)."""
    return {study: {variant: res.summary() for variant, res in runs.items()} for study, runs in results.items()}


def _markdown(table: dict, checks: list[Check], fast: bool) -> str:
    lines = ["# Pudasaini & Kroener (2008), reproduced by chute", "",
             f"Grid: {'coarse (--fast)' if fast else 'the benchmark grid'}. "
             f"{sum(c.passed for c in checks)} of {len(checks)} claims pass.", "", "## Claims", "",
             "| | claim | where | measured |", "|---|---|---|---|"]
    lines += [f"| {'PASS' if c.passed else 'FAIL'} | {c.claim} | {c.where} | {c.measured} |" for c in checks]
    for study, runs in table.items():
        keys = list(next(iter(runs.values())))
        lines += ["", f"## {study}: {STUDIES[study].figure_name}, {STUDIES[study].description}", "",
                  "| variant | " + " | ".join(keys) + " |", "|---" * (len(keys) + 1) + "|"]
        lines += [f"| {v} | " + " | ".join(f"{row[k]:.4g}" for k in keys) + " |" for v, row in runs.items()]
    return "\n".join(lines) + "\n"


def run_paper(out: str | Path = "paper", fast: bool = False, workers: int | None = None,
              progress: Callable[[str], None] = lambda message: None) -> list[Check]:
    """Runs every available study, writes ``<study>.png``, ``summary.md`` and ``summary.json`` into
    ``out``, and returns the checks of the paper's claims."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results: dict[str, dict[str, Result]] = {}
    for name, study in STUDIES.items():
        if not study.available:
            progress(f"{name}: skipped, needs {', '.join(study.requires)}")
            continue
        results[name] = run_study(name, fast=fast, workers=workers)
        figure = study.figure(results[name])
        plot.save(figure, out / f"{name}.png", dpi=110)
        progress(f"{name}: {len(results[name])} runs, {out / (name + '.png')}")
    checks = check_claims(results)
    table = _table(results)
    (out / "summary.md").write_text(_markdown(table, checks, fast))
    finite = {study: {v: {k: (x if math.isfinite(x) else None) for k, x in row.items()} for v, row in runs.items()}
              for study, runs in table.items()}  # JSON has no NaN: undefined diagnostics are null
    (out / "summary.json").write_text(json.dumps(
        {"fast": fast, "claims": [asdict(c) for c in checks], "studies": finite}, indent=1))
    return checks
