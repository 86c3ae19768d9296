"""The benchmark report of docs/benchmarks.md: speed, memory and accuracy of chute, measured in one run.

A developer tool of the checkout (not part of the installed package), run as
``python benchmarks/bench.py [options]`` or, from the checkout, ``chute bench [options]``; it needs
chute installed (``bash scripts/setup.sh``) and takes the numpy reference from tests/python/reference.py.

Four tables (docs/benchmarks.md shows them with the numbers of a full run):

1. Throughput against N: ``chute_sim bench`` in one subprocess per N (the median wall time of its
   repeats), cell-steps per second, CPU time per run and the subprocess's peak resident memory
   (``os.wait4``), for the paper's benchmark and for a channel wet from end to end.
2. Python overhead: ``chute.run`` against ``chute_sim run`` on the paper case (2000 cells, 10 s).
3. The plain-numpy reference (``tests/python/reference.py``) against the C++: largest difference and CPU time.
4. PyClaw (Clawpack's classic solver: Roe with entropy fix, second order, minmod and MC limiters)
   against chute on the same shallow-water dam break: L1 error against the exact cell averages, CPU
   time (``time.process_time``, set-up excluded, median of repeats) and cell-steps per second. Needs
   ``pip install .[bench]``; without clawpack the table says so.

The shallow-water dam break: x in [0, 1] m, h = 1 m | 0.1 m at rest, dam at x0 = 0.5 m, flat and
frictionless, K = 1 (beta = g = 9.81 m/s^2), zero-gradient ends (no wave reaches them), to t = 0.1 s
(Stoker's solution; its 1-rarefaction is transonic, so the entropy fix matters).
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import sysconfig
import tempfile
import time
from dataclasses import dataclass, field

import numpy as np

from chute import Scenario, _core, run

CHECKOUT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

__all__ = ["DamBreak", "throughput", "python_overhead", "reference_check", "peer_comparison", "main"]

G = 9.81  # m/s^2, both codes


# ----------------------------------------------------------------------------------------------
# The shallow-water dam break shared by chute, the numpy reference and PyClaw
# ----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class DamBreak:
    h_left: float = 1.0    # m
    h_right: float = 0.1   # m
    x0: float = 0.5        # m
    length: float = 1.0    # m, domain [0, length]
    t_end: float = 0.1     # s

    def scenario(self, cells: int, limiter: str = "minmod", cfl: float = 0.45) -> Scenario:
        """chute's shallow-water limit: K = 1, no friction, flat bed, outflow ends."""
        return Scenario.default().with_values({
            "channel.length": self.length, "channel.slope": 0.0, "physics.earth_pressure": 1.0,
            "physics.friction": "none", "physics.gravity": G, "initial.kind": "dam-break",
            "initial.position": self.x0, "initial.depth_left": self.h_left, "initial.depth_right": self.h_right,
            "initial.velocity": 0.0, "boundary.upstream": "outflow", "boundary.downstream": "outflow",
            "numerics.cells": cells, "numerics.limiter": limiter, "numerics.cfl": cfl,
            "output.t_end": self.t_end, "output.times": [self.t_end], "output.series_interval": self.t_end,
        })

    def exact(self, cells: int):
        """Exact cell averages (h, hu) at t_end on the uniform grid of `cells` cells."""
        edges = np.linspace(0.0, self.length, cells + 1)
        return _core.dam_break_cell_averages(self.h_left, self.h_right, G, self.x0, edges, self.t_end)

    def l1(self, h, m):
        """L1 errors of h and hu against the exact cell averages: sum |error| dx."""
        h_ex, m_ex = self.exact(len(h))
        dx = self.length / len(h)
        return float(np.sum(np.abs(h - h_ex)) * dx), float(np.sum(np.abs(m - m_ex)) * dx)


@dataclass
class Measurement:
    code: str
    limiter: str
    cfl: float
    cells: int
    steps: int
    l1_h: float
    l1_m: float
    cpu: list = field(default_factory=list)  # s, one entry per repeat

    @property
    def cpu_median(self) -> float:
        return statistics.median(self.cpu)

    @property
    def rate(self) -> float:  # cell-steps per CPU second
        return self.cells * self.steps / self.cpu_median


def run_chute(problem: DamBreak, cells: int, limiter: str, cfl: float, repeat: int) -> Measurement:
    """chute.run on the dam break; CPU time of the whole call (scenario parsing and the copy of the
    result to numpy included: they are small next to the run except on the coarsest grids)."""
    sc = problem.scenario(cells, limiter, cfl)
    cpu = []
    for _ in range(repeat):
        start = time.process_time()
        res = run(sc)
        cpu.append(time.process_time() - start)
    h, u = res.h[-1], res.u[-1]
    return Measurement("chute", limiter, cfl, cells, res.steps, *problem.l1(h, h * u), cpu)


PYCLAW_LIMITERS = {"minmod": "minmod", "MC": "MC"}


def import_pyclaw():
    """(pyclaw, riemann), or None without clawpack. PyClaw's import configures logging: a file
    pyclaw.log in the working directory, INFO lines on stdout and a syslog socket it never uses.
    Here the file goes to a temporary folder and is closed, and PyClaw's loggers only warn."""
    import logging
    import warnings

    here = os.getcwd()
    with tempfile.TemporaryDirectory() as scratch, warnings.catch_warnings():
        warnings.simplefilter("ignore", ResourceWarning)
        os.chdir(scratch)
        try:
            from clawpack import pyclaw, riemann
        except ImportError:
            return None
        finally:
            os.chdir(here)
            for name in ("", "pyclaw", "pyclaw.controller", "pyclaw.fileio", "pyclaw.solver", "f2py", "data"):
                log = logging.getLogger(name)
                for handler in list(log.handlers):
                    if isinstance(handler, logging.FileHandler) or getattr(handler, "stream", None) is sys.stdout:
                        handler.close()
                        log.removeHandler(handler)
                if name:
                    log.setLevel(logging.WARNING)
    return pyclaw, riemann


def pyclaw_available() -> bool:
    return import_pyclaw() is not None


def run_pyclaw(problem: DamBreak, cells: int, limiter: str, cfl: float, repeat: int) -> Measurement:
    """PyClaw's classic solver (Fortran kernels): shallow_roe_with_efix_1D, order 2, `limiter`,
    variable dt with cfl_desired = cfl (cfl_max = 1). Timed: solver.evolve_to_time only."""
    pyclaw, riemann = import_pyclaw()
    cpu, steps, q = [], 0, None
    for _ in range(repeat):
        solver = pyclaw.ClawSolver1D(riemann.shallow_roe_with_efix_1D)
        solver.kernel_language = "Fortran"
        solver.order = 2
        solver.limiters = getattr(pyclaw.limiters.tvd, PYCLAW_LIMITERS[limiter])
        solver.bc_lower[0] = solver.bc_upper[0] = pyclaw.BC.extrap
        solver.cfl_desired, solver.cfl_max = cfl, 1.0
        solver.max_steps = 10 ** 9
        # first step: the initial wave speed sqrt(g h_left), with a margin so it is not rejected
        solver.dt_initial = 0.5 * cfl * (problem.length / cells) / math.sqrt(G * problem.h_left)
        x = pyclaw.Dimension(0.0, problem.length, cells, name="x")
        domain = pyclaw.Domain(x)
        state = pyclaw.State(domain, num_eqn=2)
        state.problem_data["grav"] = G  # h_t + (hu)_x = 0, (hu)_t + (hu^2 + grav h^2/2)_x = 0
        state.problem_data["dry_tolerance"] = 1e-3
        state.problem_data["sea_level"] = 0.0
        xc = state.grid.x.centers
        state.q[0, :] = np.where(xc < problem.x0, problem.h_left, problem.h_right)
        state.q[1, :] = 0.0
        solution = pyclaw.Solution(state, domain)
        solver.setup(solution)
        start = time.process_time()
        solver.evolve_to_time(solution, problem.t_end)
        cpu.append(time.process_time() - start)
        if abs(solution.t - problem.t_end) > 1e-12:
            raise RuntimeError(f"PyClaw stopped at t = {solution.t}, not {problem.t_end}")
        steps, q = solver.status["numsteps"], state.q.copy()
    return Measurement("PyClaw", limiter, cfl, cells, steps, *problem.l1(q[0], q[1]), cpu)


@dataclass(frozen=True)
class Pairing:
    code: str
    limiter: str
    cfl: float


# chute's woodward limiter is the monotonized central (MC) limiter: minmod(2a, (a + b)/2, 2b)
PAIRINGS = [Pairing("PyClaw", "minmod", 0.9), Pairing("PyClaw", "MC", 0.9),
            Pairing("PyClaw", "minmod", 0.45), Pairing("PyClaw", "MC", 0.45),
            Pairing("chute", "minmod", 0.45), Pairing("chute", "woodward", 0.45)]


def peer_comparison(cells_list, repeat: int, problem: DamBreak = DamBreak(), progress=None):
    """Every pairing at every resolution; PyClaw rows only when clawpack is importable."""
    out = []
    have_pyclaw = pyclaw_available()
    for p in PAIRINGS:
        if p.code == "PyClaw" and not have_pyclaw:
            continue
        for n in cells_list:
            fn = run_pyclaw if p.code == "PyClaw" else run_chute
            out.append(fn(problem, n, p.limiter, p.cfl, repeat))
            if progress:
                m = out[-1]
                progress(f"  {m.code} {m.limiter} CFL {m.cfl} N = {n}: L1(h) {m.l1_h:.3e}, {m.cpu_median:.4f} s")
    return out


# ----------------------------------------------------------------------------------------------
# Throughput and memory against N (chute_sim in subprocesses)
# ----------------------------------------------------------------------------------------------

def chute_sim_program() -> str:
    """chute_sim from this environment's scripts folder (where the wheel puts it), else from PATH."""
    found = shutil.which("chute_sim", path=os.pathsep.join([sysconfig.get_path("scripts"), os.environ.get("PATH", "")]))
    if found is None:
        raise FileNotFoundError("chute_sim not found (pip install . puts it beside python)")
    return found


def run_child(cmd) -> tuple[str, str, float, float, int]:
    """Runs cmd; returns stdout, stderr, wall time (s), CPU time (user + system, s) and peak RSS (bytes)."""
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=out, stderr=err)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0), err.seek(0)
        stdout, stderr = out.read(), err.read()
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}): {stderr.strip()}")
    return stdout, stderr, wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss * 1024  # Linux: KiB


@dataclass(frozen=True)
class Case:
    name: str
    overrides: tuple  # chute_sim --set values
    speed: float      # m/s, rough largest wave speed at the start, to choose t_end for a step budget


THROUGHPUT_CASES = [
    Case("paper", (), 1.42),  # the benchmark: silo inflow onto a dry bed, wall at the end
    Case("wet", ("boundary.upstream=\"wall\"", "initial.kind=\"dam-break\"", "initial.position=1.0",
                 "initial.depth_left=0.1", "initial.depth_right=0.05"), 1.25),
]


def bench_output(stdout: str) -> dict:
    """steps, median wall and CPU time (s) from the report of ``chute_sim bench``."""
    steps = int(re.search(r"^steps\s+(\d+)", stdout, re.M).group(1))
    cell_steps = float(re.search(r"^cell-steps\s+(\S+)", stdout, re.M).group(1))
    wall = float(re.search(r"^wall time\s+median ([\d.]+)", stdout, re.M).group(1))
    rate = float(re.search(r"^cpu rate\s+([\d.]+) M", stdout, re.M).group(1))  # more digits than the time
    cpu = cell_steps / (rate * 1e6) if rate > 0 else float(re.search(r"^cpu time\s+median ([\d.]+)", stdout, re.M).group(1))
    return {"steps": steps, "wall": wall, "cpu": cpu}


@dataclass
class Throughput:
    case: str
    cells: int
    t_end: float
    steps: int
    cpu_median: float    # s, chute_sim bench's median CPU time of a run (the simulation only)
    wall_median: float   # s, its median wall time (inflated when the machine is shared)
    cpu_per_run: float   # s, the subprocess's whole CPU time / repeats (start-up and set-up included)
    peak_rss: int        # bytes
    baseline_rss: int    # bytes, the same program with 10 cells
    repeat: int

    @property
    def per_cell(self) -> float | None:
        """Bytes per cell above the baseline, where the arrays dominate (else None)."""
        extra = self.peak_rss - self.baseline_rss
        return extra / self.cells if extra > 0.5 * self.peak_rss else None

    @property
    def rate(self) -> float:  # cell-steps per CPU second
        return self.cells * self.steps / self.cpu_median


def throughput(sizes, repeat: int, budget: float, min_steps: int, cases=THROUGHPUT_CASES, progress=None):
    """One ``chute_sim bench --repeat R`` subprocess per case and N, t_end chosen for about
    max(budget / N, min_steps) steps (at most the paper's 10 s)."""
    program, out = chute_sim_program(), []
    # the resident memory of a 10-cell process: libraries, the scenario, no arrays to speak of
    baseline = run_child([program, "bench", "--repeat", "1", "--set", "numerics.cells=10", "--set", "output.t_end=0.01",
                          "--set", "output.times=[0.01]"])[4]
    for case in cases:
        for n in sizes:
            steps = max(budget / n, min_steps)
            t_end = min(10.0, steps * 0.45 * (2.0 / n) / case.speed)
            cmd = [program, "bench", "--repeat", str(repeat), "--set", f"numerics.cells={n}",
                   "--set", f"output.t_end={t_end!r}", "--set", f"output.times=[{t_end!r}]"]
            for o in case.overrides:
                cmd += ["--set", o]
            stdout, _, _, cpu, rss = run_child(cmd)
            r = bench_output(stdout)
            out.append(Throughput(case.name, n, t_end, r["steps"], r["cpu"], r["wall"], cpu / repeat, rss, baseline,
                                  repeat))
            if progress:
                r = out[-1]
                progress(f"  {case.name} N = {n}: {r.steps} steps, {r.rate / 1e6:.1f} M cell-steps/s, "
                         f"{r.peak_rss / 2**20:.0f} MiB")
    return out


# ----------------------------------------------------------------------------------------------
# Python overhead and the numpy reference
# ----------------------------------------------------------------------------------------------

@dataclass
class Overhead:
    cells: int
    steps: int
    python_cpu: float    # s, chute.run, median CPU time (parsing, the run, the copy to numpy)
    python_wall: float   # s, chute.run, median wall time
    sim_cpu: float       # s, chute_sim bench on the same scenario: median CPU time of the simulation
    run_cpu: float       # s, a whole chute_sim run process (start, parse, run, HDF5 write), median CPU
    repeat: int


def python_overhead(repeat: int, overrides: dict | None = None) -> Overhead:
    """CPU times, so that the load of a shared machine cancels."""
    sc = Scenario.default().with_values(overrides or {})
    walls, cpus = [], []
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        res = run(sc)
        walls.append(time.perf_counter() - w0), cpus.append(time.process_time() - c0)
    processes = []
    with tempfile.TemporaryDirectory() as d:
        path, out = os.path.join(d, "case.toml"), os.path.join(d, "out.h5")
        with open(path, "w") as f:
            f.write(sc.toml)
        stdout = run_child([chute_sim_program(), "bench", path, "--repeat", str(repeat)])[0]
        for _ in range(repeat):
            processes.append(run_child([chute_sim_program(), "run", path, "-o", out, "-q"])[3])
    med = statistics.median
    return Overhead(sc.get("numerics.cells"), res.steps, med(cpus), med(walls), bench_output(stdout)["cpu"],
                    med(processes), repeat)


@dataclass
class ReferenceCheck:
    case: str
    cells: int
    steps_cpp: int
    steps_numpy: int
    max_dh: float  # max |h_numpy - h_C++| / max h
    max_du: float  # max |u_numpy - u_C++| / max |u|
    cpu_cpp: float
    cpu_numpy: float


def reference_scenarios(tiny: bool) -> dict:
    """(a) the shallow-water dam break; (b) full Savage-Hutter: a block sliding down 35 deg into a
    wall, Coulomb friction, K_act/K_pass, walls at both ends, to rest (friction stop and static hold)."""
    n_a, n_b, t_b = (50, 40, 1.0) if tiny else (400, 200, 3.0)
    block = Scenario.default().with_values({
        "channel.slope": 35.0, "boundary.upstream": "wall", "initial.kind": "block", "initial.from": 0.2,
        "initial.to": 0.6, "initial.depth": 0.1, "numerics.cells": n_b, "output.t_end": t_b, "output.times": [t_b]})
    return {"shallow-water dam break (minmod)": DamBreak().scenario(n_a),
            "Savage-Hutter block into a wall (minmod)": block}


def reference_check(tiny: bool = False, repeat: int = 1) -> list:
    sys.path.insert(0, os.path.join(CHECKOUT, "tests", "python"))
    import reference

    out = []
    for name, sc in reference_scenarios(tiny).items():
        cpp, ref = [], []
        for _ in range(repeat):
            c0 = time.process_time()
            res = run(sc)
            cpp.append(time.process_time() - c0)
            c0 = time.process_time()
            _, h, u, steps = reference.run(sc)
            ref.append(time.process_time() - c0)
        hc, uc = res.h[-1], res.u[-1]
        out.append(ReferenceCheck(name, len(h), res.steps, steps,
                                  float(np.max(np.abs(h - hc)) / np.max(np.abs(hc))),
                                  float(np.max(np.abs(u - uc)) / max(np.max(np.abs(uc)), 1e-300)),
                                  statistics.median(cpp), statistics.median(ref)))
    return out


# ----------------------------------------------------------------------------------------------
# Report: text tables, docs/benchmarks.md block, the work-precision figure
# ----------------------------------------------------------------------------------------------

def _table(header, rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = re.search(r"model name\s*:\s*(.*)", f.read()).group(1)
    except (OSError, AttributeError):
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, numpy {np.__version__}"


def report(tp, overhead, refs, peers, have_pyclaw: bool, repeat: int) -> str:
    parts = [f"Measured {time.strftime('%Y-%m-%d %H:%M')} on {machine()}; chute {_core.version}; "
             f"medians of {repeat} repeats unless stated."]
    if tp:
        parts.append("### Throughput and memory against N (`chute_sim bench`, one process per N)\n\n" + _table(
            ["case", "N cells", "t_end (s)", "steps", "CPU median (s)", "M cell-steps/s (CPU)", "ns / cell-step",
             "wall median (s)", "peak RSS (MiB)", "bytes / cell above 10 cells"],
            [(r.case, f"{r.cells:.0e}".replace("+0", ""), f"{r.t_end:.3g}", r.steps, f"{r.cpu_median:.3g}",
              f"{r.rate / 1e6:.1f}", f"{1e9 / r.rate:.2f}", f"{r.wall_median:.3g}", f"{r.peak_rss / 2**20:.1f}",
              f"{r.per_cell:.0f}" if r.per_cell else "–") for r in tp]))
    if overhead:
        o = overhead
        parts.append("### Python overhead: `chute.run` against `chute_sim` (paper case)\n\n" + _table(
            ["", "CPU seconds (median)"],
            [(f"`chute.run` ({o.cells} cells, {o.steps} steps; wall {o.python_wall:.3g} s)", f"{o.python_cpu:.3g}"),
             ("`chute_sim bench`: the simulation alone", f"{o.sim_cpu:.3g}"),
             ("`chute_sim run`: the whole process (start, parse, run, HDF5 write)", f"{o.run_cpu:.3g}"),
             ("`chute.run` / `chute_sim` simulation", f"{o.python_cpu / o.sim_cpu:.3f}" if o.sim_cpu > 0 else "–")]))
    if refs:
        parts.append("### numpy reference (`tests/python/reference.py`) against the C++\n\n" + _table(
            ["case", "N", "steps C++ / numpy", "max abs(Δh) / max h", "max abs(Δu) / max abs(u)", "CPU C++ (s)",
             "CPU numpy (s)", "numpy / C++"],
            [(r.case, r.cells, f"{r.steps_cpp} / {r.steps_numpy}", f"{r.max_dh:.1e}", f"{r.max_du:.1e}",
              f"{r.cpu_cpp:.3g}", f"{r.cpu_numpy:.3g}", f"{r.cpu_numpy / r.cpu_cpp:.0f}×") for r in refs]))
    if peers:
        pb = DamBreak()
        title = (f"### PyClaw against chute: dam break h = {pb.h_left} | {pb.h_right} m, [0, {pb.length}] m, "
                 f"t = {pb.t_end} s, g = {G}")
        note = "" if have_pyclaw else "\n\nPyClaw (clawpack) is not installed: `pip install .[bench]`; chute rows only."
        parts.append(title + note + "\n\n" + _table(
            ["code", "limiter", "CFL", "N", "steps", "L1(h)", "L1(hu)", "CPU (s)", "M cell-steps/s"],
            [(m.code, m.limiter, m.cfl, m.cells, m.steps, f"{m.l1_h:.3e}", f"{m.l1_m:.3e}", f"{m.cpu_median:.3g}",
              f"{m.rate / 1e6:.3g}") for m in peers]))
        ratio = speed_ratios(peers)
        if ratio:
            parts.append("Cell-steps per second, chute over PyClaw at the same N (chute minmod against PyClaw "
                         "minmod, woodward against MC; PyClaw at CFL 0.9):\n\n" + _table(
                             ["N", "minmod", "woodward / MC"], ratio))
        same = equal_error(peers)
        if same:
            parts.append("CPU time at equal L1(h) error: PyClaw (CFL 0.9) interpolated to each chute error "
                         "(log-log, between the bracketing resolutions):\n\n" + _table(
                             ["chute / PyClaw limiter", "chute N", "L1(h)", "chute CPU (s)", "PyClaw CPU (s)",
                              "PyClaw / chute"], same))
    elif not have_pyclaw:
        parts.append("PyClaw (clawpack) is not installed: `pip install .[bench]` for the peer comparison.")
    return "\n\n".join(parts) + "\n"


def speed_ratios(peers):
    key = {(m.code, m.limiter, m.cfl, m.cells): m for m in peers}
    rows = []
    for n in sorted({m.cells for m in peers}):
        r = []
        for ours, theirs in (("minmod", "minmod"), ("woodward", "MC")):
            a, b = key.get(("chute", ours, 0.45, n)), key.get(("PyClaw", theirs, 0.9, n))
            r.append(f"{a.rate / b.rate:.1f}×" if a and b else "–")
        if any(x != "–" for x in r):
            rows.append((n, *r))
    return rows


def equal_error(peers):
    """For each chute point: PyClaw's CPU time at the same L1(h) error, interpolated linearly in
    log(error)-log(time) between the two PyClaw resolutions that bracket it (PyClaw at CFL 0.9)."""
    rows = []
    for ours, theirs in (("minmod", "minmod"), ("woodward", "MC")):
        ref = sorted(((m.l1_h, m.cpu_median) for m in peers if (m.code, m.limiter, m.cfl) == ("PyClaw", theirs, 0.9)),
                     reverse=True)
        for m in sorted((m for m in peers if (m.code, m.limiter) == ("chute", ours)), key=lambda m: m.cells):
            for (e0, t0), (e1, t1) in zip(ref, ref[1:]):
                if e0 >= m.l1_h >= e1 and e0 > e1:
                    a = math.log(e0 / m.l1_h) / math.log(e0 / e1)
                    t = math.exp(math.log(t0) + a * math.log(t1 / t0))
                    rows.append((f"{ours} / {theirs}", m.cells, f"{m.l1_h:.3e}", f"{m.cpu_median:.3g}", f"{t:.3g}",
                                 f"{t / m.cpu_median:.1f}×"))
                    break
    return rows


def work_precision_plot(peers):
    """The work-precision diagram of peer_comparison's measurements: L1 error of h against CPU time,
    one line per code, limiter and Courant number, with a caption naming the problem and the grids.
    Returns the Figure."""
    from matplotlib.figure import Figure
    from matplotlib.ticker import FuncFormatter, LogLocator

    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.subplots()
    styles = {("PyClaw", "minmod", 0.9): ("tab:blue", "o", "-"), ("PyClaw", "MC", 0.9): ("tab:orange", "s", "-"),
              ("PyClaw", "minmod", 0.45): ("tab:blue", "o", ":"), ("PyClaw", "MC", 0.45): ("tab:orange", "s", ":"),
              ("chute", "minmod", 0.45): ("tab:green", "^", "-"), ("chute", "woodward", 0.45): ("tab:red", "v", "-")}
    for p in PAIRINGS:
        rows = sorted((m for m in peers if (m.code, m.limiter, m.cfl) == (p.code, p.limiter, p.cfl)),
                      key=lambda m: m.cells)
        if not rows:
            continue
        colour, marker, line = styles[(p.code, p.limiter, p.cfl)]
        name = "chute woodward (= MC)" if p.limiter == "woodward" else f"{p.code} {p.limiter}"
        ax.loglog([m.cpu_median for m in rows], [m.l1_h for m in rows], color=colour, marker=marker, ls=line,
                  mfc="none" if p.code == "PyClaw" else colour, label=f"{name}, CFL {p.cfl}")
        for m in (rows[0], rows[-1]):
            ax.annotate(f"N = {m.cells}", (m.cpu_median, m.l1_h), textcoords="offset points", xytext=(4, 4),
                        fontsize=7, color=colour)
    for axis, limits, set_limits in ((ax.xaxis, ax.get_xlim(), ax.set_xlim), (ax.yaxis, ax.get_ylim(), ax.set_ylim)):
        # 1, 2, 5 per decade (every integer multiple on a range narrower than 5x), and the range widened
        # to the ticks around it if fewer than two fall inside: labelled ticks however narrow the data
        lo, hi = sorted(limits)
        subs = tuple(float(k) for k in range(1, 10)) if hi < 5.0 * lo else (1.0, 2.0, 5.0)
        decades = range(math.floor(math.log10(lo)) - 1, math.ceil(math.log10(hi)) + 2)
        ticks = sorted(m * 10.0**e for e in decades for m in subs)
        if sum(lo <= t <= hi for t in ticks) < 2:
            set_limits(max(t for t in ticks if t <= lo), min(t for t in ticks if t >= hi))
        axis.set_major_locator(LogLocator(base=10, subs=subs, numticks=30))
        axis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:.3g}"))
    pb = DamBreak()
    ax.set_xlabel("CPU time, median of repeats (s)")
    ax.set_ylabel("L1 error of h against the exact cell averages (m²)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    cells = sorted({m.cells for m in peers})
    grids = f"{cells[0]}–{cells[-1]} cells" if len(cells) > 1 else f"{cells[0]} cells"
    fig.text(0.01, 0.0, f"Work–precision on the dam break {pb.h_left} | {pb.h_right} m (K = 1, no friction) at "
             f"t = {pb.t_end} s on {grids} per line; limiter and Courant number in the legend", fontsize=7, gid="caption",
             va="bottom")
    fig.get_layout_engine().set(rect=(0, 0.04, 1, 0.96))
    return fig


def work_precision_figure(peers, path: str) -> None:
    """work_precision_plot, saved to path."""
    from chute.plot import save

    save(work_precision_plot(peers), path, dpi=130)


BEGIN, END = "<!-- chute bench: begin (generated, do not edit) -->", "<!-- chute bench: end -->"


def write_markdown(path: str, block: str) -> None:
    """Replaces the generated block of `path` (between BEGIN and END), or appends it."""
    text = "# Benchmarks\n\n"
    if os.path.exists(path):
        with open(path) as f:
            text = f.read()
    new = f"{BEGIN}\n\n{block}\n{END}"
    if BEGIN in text and END in text:
        text = text[:text.index(BEGIN)] + new + text[text.index(END) + len(END):]
    else:
        text = text.rstrip("\n") + "\n\n" + new + "\n"
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


# ----------------------------------------------------------------------------------------------
# The command
# ----------------------------------------------------------------------------------------------

def add_arguments(p) -> None:
    p.add_argument("--tiny", action="store_true", help="smoke-test sizes (seconds): what CI runs")
    p.add_argument("--repeat", type=int, help="repeats per measurement, medians reported (default 5; tiny 1)")
    p.add_argument("--sizes", type=float, nargs="+", metavar="N",
                   help="cells for the throughput table (default 1e3 1e4 1e5 1e6 1e7)")
    p.add_argument("--budget", type=float, help="cell-steps per throughput run (default 2e8), at least --min-steps steps")
    p.add_argument("--min-steps", type=int, default=100, help="fewest steps per throughput run (default 100)")
    p.add_argument("--peer-cells", type=int, nargs="+", metavar="N",
                   help="resolutions of the PyClaw comparison (default 100 200 ... 12800)")
    p.add_argument("--only", choices=("throughput", "overhead", "reference", "peer"), nargs="+",
                   help="run only these tables")
    p.add_argument("--markdown", metavar="FILE", help="write the tables into FILE's generated block (docs/benchmarks.md)")
    p.add_argument("--figure", metavar="PNG", help="write the work-precision plot (docs/figures/work_precision.png)")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="chute bench", description="throughput and memory against N, Python "
                                "overhead, the numpy reference and PyClaw (docs/benchmarks.md)")
    add_arguments(p)
    args = p.parse_args(argv)
    tiny = args.tiny
    repeat = args.repeat or (1 if tiny else 5)
    if repeat < 1:
        print("chute: bench: --repeat must be >= 1", file=sys.stderr)
        return 2
    sizes = [int(n) for n in (args.sizes or ([1000, 4000] if tiny else [1e3, 1e4, 1e5, 1e6, 1e7]))]
    if any(n < 10 for n in sizes):
        print("chute: bench: --sizes must be >= 10", file=sys.stderr)
        return 2
    budget = args.budget or (2e5 if tiny else 2e8)
    min_steps = 10 if tiny and args.min_steps == 100 else args.min_steps
    peer_cells = args.peer_cells or ([50, 100] if tiny else [100, 200, 400, 800, 1600, 3200, 6400, 12800])
    only = set(args.only or ("throughput", "overhead", "reference", "peer"))

    def progress(message):
        print(message, file=sys.stderr, flush=True)

    have_pyclaw = pyclaw_available()
    tp = overhead = refs = peers = None
    if "throughput" in only:
        progress("throughput against N (chute_sim bench) ...")
        tp = throughput(sizes, repeat, budget, min_steps, progress=progress)
    if "overhead" in only:
        progress("chute.run against chute_sim run on the paper case ...")
        overhead = python_overhead(repeat, {"numerics.cells": 100, "output.t_end": 0.5} if tiny else None)
    if "reference" in only:
        progress("numpy reference against the C++ ...")
        refs = reference_check(tiny, repeat)
    if "peer" in only:
        progress("PyClaw against chute ..." if have_pyclaw else
                 "PyClaw against chute: clawpack is not installed (pip install .[bench]); chute rows only ...")
        peers = peer_comparison(peer_cells, repeat, progress=progress)
    text = report(tp, overhead, refs, peers, have_pyclaw, repeat)
    print(text)
    if args.markdown:
        write_markdown(args.markdown, text)
        progress(f"tables -> {args.markdown}")
    if args.figure and peers:
        work_precision_figure(peers, args.figure)
        progress(f"work-precision plot -> {args.figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
