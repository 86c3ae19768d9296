"""Parallel efficiency of chute.run_batch (the sweep's embedded executor) on this machine's cores.

A sweep of the paper case (64 members, delta from 18 to 26 degrees, 500 cells, to t_end = 10 s) is run on
1 thread and on every core, interleaved, --repeat times; the efficiency is T(1) / (p T(p)) from the
medians. Also checks that the results are the same bits for both thread counts.

    .venv/bin/python benchmarks/batch.py [--members 64] [--cells 500] [--repeat 3]
"""

import argparse
import os
import statistics
import time

import numpy as np

import chute


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--members", type=int, default=64)
    p.add_argument("--cells", type=int, default=500)
    p.add_argument("--repeat", type=int, default=3)
    args = p.parse_args()
    base = chute.Scenario.default().with_values({"numerics.cells": args.cells})
    scenarios = [base.with_values({"material.bed_friction": float(d)}) for d in np.linspace(18.0, 26.0, args.members)]
    cores = os.cpu_count() or 1
    times = {1: [], cores: []}
    results = {}
    for _ in range(args.repeat):
        for threads in (1, cores):
            start = time.perf_counter()
            results[threads] = chute.run_batch(scenarios, threads=threads, snapshots=False)
            times[threads].append(time.perf_counter() - start)
    same = all(np.array_equal(a.h, b.h) and a.steps == b.steps for a, b in zip(results[1], results[cores]))
    t1, tp = statistics.median(times[1]), statistics.median(times[cores])
    cell_steps = sum(r.steps for r in results[1]) * args.cells
    print(f"{args.members} members x {args.cells} cells, {cell_steps / 1e6:.0f} M cell-steps; medians of {args.repeat}:")
    print(f"  1 thread:  {t1:.2f} s ({cell_steps / t1 / 1e6:.1f} M cell-steps/s)   runs {', '.join(f'{t:.2f}' for t in times[1])}")
    print(f"  {cores} threads: {tp:.2f} s ({cell_steps / tp / 1e6:.1f} M cell-steps/s)   runs "
          f"{', '.join(f'{t:.2f}' for t in times[cores])}")
    print(f"  speed-up {t1 / tp:.2f}, parallel efficiency {t1 / (cores * tp):.0%}; results the same bits: {same}")


if __name__ == "__main__":
    main()
