"""benchmarks/bench.py through ``chute bench --tiny``: the smoke size CI runs (seconds). Numbers are checked,
speed never."""

import subprocess

import numpy as np
import pytest

import bench
from conftest import REPO, installed_program


def test_tiny_bench_prints_every_table(tmp_path):
    md, png = tmp_path / "benchmarks.md", tmp_path / "wp.png"
    chute = installed_program("chute")
    assert chute, "the chute command is not installed"
    out = subprocess.run([chute, "bench", "--tiny", "--markdown", str(md), "--figure", str(png)],
                         capture_output=True, text=True, timeout=300, cwd=REPO)
    assert out.returncode == 0, out.stderr
    for title in ("Throughput and memory against N", "Python overhead", "numpy reference", "PyClaw"):
        assert title in out.stdout
    assert bench.BEGIN in md.read_text() and "M cell-steps/s" in md.read_text()
    assert png.stat().st_size > 10_000
    # a second run replaces the generated block instead of appending another
    md.write_text("# Benchmarks\n\nprose\n\n" + md.read_text().split("\n\n", 1)[1] + "\nafter\n")
    bench.write_markdown(str(md), "new tables\n")
    text = md.read_text()
    assert text.count(bench.BEGIN) == 1 and "new tables" in text and "prose" in text and "after" in text


def test_bad_sizes_exit_2():
    out = subprocess.run([installed_program("chute"), "bench", "--sizes", "5"], capture_output=True, text=True,
                         cwd=REPO / "docs")  # found from a folder inside the checkout
    assert out.returncode == 2 and "--sizes" in out.stderr


def test_outside_a_checkout_chute_bench_says_where_it_runs(tmp_path):
    out = subprocess.run([installed_program("chute"), "bench", "--tiny"], capture_output=True, text=True, cwd=tmp_path)
    assert out.returncode == 2 and "benchmarks/bench.py of a chute checkout" in out.stderr and out.stdout == ""


def test_throughput_rows_and_memory():
    rows = bench.throughput([500, 2000], repeat=1, budget=1e5, min_steps=5, cases=bench.THROUGHPUT_CASES[:1])
    assert [r.cells for r in rows] == [500, 2000]
    for r in rows:
        assert r.steps >= 5 and r.wall_median > 0 and r.peak_rss > 1e6
        assert 0 < r.t_end <= 10.0


def test_chute_converges_on_the_dam_break():
    # L1 errors against the exact cell averages fall with N (first order at the shock)
    rows = [bench.run_chute(bench.DamBreak(), n, "minmod", 0.45, 1) for n in (100, 200, 400)]
    errors = [r.l1_h for r in rows]
    assert errors[0] > errors[1] > errors[2]
    assert np.log2(errors[0] / errors[2]) / 2 > 0.6


def test_reference_check_agrees():
    for r in bench.reference_check(tiny=True):
        assert r.steps_cpp == r.steps_numpy and r.max_dh <= 1e-12 and r.max_du <= 1e-12


@pytest.mark.skipif(not bench.pyclaw_available(), reason="clawpack not installed (pip install .[bench])")
def test_pyclaw_solves_the_same_problem():
    # PyClaw and chute on the same grid converge to the same exact solution: their errors are of the
    # same size and both fall with N
    d = bench.DamBreak()
    for n in (100, 400):
        ours = bench.run_chute(d, n, "woodward", 0.45, 1)
        theirs = bench.run_pyclaw(d, n, "MC", 0.9, 1)
        assert theirs.steps > 0 and 0.2 < ours.l1_h / theirs.l1_h < 5.0
    assert bench.run_pyclaw(d, 400, "minmod", 0.9, 1).l1_h < bench.run_pyclaw(d, 100, "minmod", 0.9, 1).l1_h
