"""The Python API as a new user meets it (issue 11): snapshots that follow a shorter t_end
(output.times = "paper", output.every), messages that name who gave a value, to_dict round trips, one
error for an unknown series, the keys' and the outputs' documentation generated from the C++ tables
(and README.md's copies of them), progress reports, earlier files under today's names, deposit_length,
and the command lines' one convention."""

import os
import pty
import re
import signal
import subprocess
import sys
import threading
import time
import tomllib

import h5py
import numpy as np
import pytest

import chute
from chute import _core
from chute.cli import parser
from chute.results import EVENTS, MEANINGS, SERIES_COLUMNS, UnknownSeries, output_table
from conftest import REPO
from test_cli import call, command

SHIPPED = REPO / "scenarios" / "pudasaini2008.toml"
EARLIER = REPO / "tests" / "data"
SMALL = chute.Scenario.default().with_values({"numerics.cells": 100, "output.t_end": 0.5})
# about 2 s of run on this machine: long enough for progress reports and a signal
LONG = chute.Scenario.default().with_values({"numerics.cells": 2000, "output.t_end": 3.0})


# --- snapshots: output.times = "paper" follows t_end, output.every, listed times as given ---

def test_shortening_t_end_of_the_shipped_scenario_just_works():
    short = chute.Scenario.from_toml(SHIPPED).with_values({"output.t_end": 2.0, "numerics.cells": 100})
    r = chute.run(short)
    assert r.complete
    assert list(r.time) == pytest.approx([0.7345, 1.0, 1.2655, 1.531, 1.7965, 2.0], abs=1e-12)


def test_every_spaces_snapshots_evenly_alone_or_with_listed_and_paper_times(tmp_path):
    even = SMALL.with_values({"output.t_end": 1.0, "output.times": [], "output.every": 0.25})
    r = chute.run(even)
    assert list(r.time) == [0.0, 0.25, 0.5, 0.75, 1.0]
    r.save(tmp_path / "even.h5")  # the file's snapshots are checked against its scenario's on load
    assert list(chute.load(tmp_path / "even.h5").time) == list(r.time)
    listed = even.with_values({"output.times": [0.1, 0.5]})
    assert listed.snapshot_times == (0.0, 0.1, 0.25, 0.5, 0.75, 1.0)
    assert list(chute.run(listed).time) == list(listed.snapshot_times)
    paper = even.with_values({"output.times": "paper"})  # 0.7345 and 1.0 s are panel times
    assert paper.snapshot_times == pytest.approx((0.0, 0.25, 0.5, 0.7345, 0.75, 1.0), abs=1e-12)


def test_listed_times_past_t_end_are_refused_saying_what_to_do():
    listed = chute.Scenario.default().with_values({"output.times": [1.0, 2.5]})
    with pytest.raises(chute.ScenarioError) as info:
        listed.with_values({"output.t_end": 2.0})
    assert str(info.value) == (
        "with_values output.times: output.times[1] = 2.5 is out of range: allowed strictly increasing times with "
        '0 <= t <= output.t_end = 2 (for snapshots that follow t_end, give output.times = "paper" or [] with '
        "output.every)")
    assert listed.with_values({"output.t_end": 2.0, "output.times": "paper"}).snapshot_times[-1] == 2.0


# --- messages name who gave the value; to_dict goes back into with_values ---

def test_python_messages_name_with_values_and_the_command_line_names_set(tmp_path):
    with pytest.raises(chute.ScenarioError) as info:
        chute.Scenario.default().with_values({"numerics.cfl": 0.7})
    assert str(info.value) == "with_values numerics.cfl: numerics.cfl = 0.7 is out of range: allowed 0 < cfl <= 0.5"
    scenario = tmp_path / "s.toml"
    scenario.write_text("")
    done = call(command("chute -m") + ["run", str(scenario), "-o", str(tmp_path / "o.h5"), "--set", "numerics.cfl=0.7"])
    assert done.returncode == 2
    assert done.stderr == "chute: --set numerics.cfl: numerics.cfl = 0.7 is out of range: allowed 0 < cfl <= 0.5\n"


def test_to_dict_goes_back_into_with_values():
    changed = chute.Scenario.default().with_values({
        "channel.slope": 30.0, "output.times": [], "output.every": 0.5, "physics.earth_pressure": 1.5,
        "inflow.materials": [{"name": "grey", "volume": 5.0}, {"name": "white", "volume": 10.0}]})
    assert chute.Scenario.default().with_values(changed.to_dict()) == changed
    mixed = chute.Scenario.default().with_values({"channel": {"slope": 30.0}, "numerics.cells": 100})
    assert (mixed["channel.slope"], mixed["numerics.cells"]) == (30.0, 100)
    with pytest.raises(chute.ScenarioError, match=r"unknown key 'chanel\.slope' \(did you mean 'channel\.slope'\?\)"):
        chute.Scenario.default().with_values({"chanel": {"slope": 30.0}})


# --- one error for an unknown series, listing the names ---

def test_an_unknown_series_is_one_error_listing_the_names(coarse_result):
    series = coarse_result.series
    for lookup in (lambda: series["umax"], lambda: series.umax):
        with pytest.raises(UnknownSeries) as info:
            lookup()
        assert isinstance(info.value, KeyError) and isinstance(info.value, AttributeError)
        assert str(info.value) == "no series 'umax' (did you mean 'u_max'?); have " + ", ".join(SERIES_COLUMNS)
    assert series.get("umax") is None and not hasattr(series, "umax") and "umax" not in series
    with pytest.raises(UnknownSeries, match="no series 'shock_depth': it is called 'x_steepest_rise' now; have time"):
        series["shock_depth"]


# --- the keys, from the one C++ key table ---

def test_keys_and_describe_come_from_the_key_table():
    keys = chute.keys()
    assert [k.key for k in keys] == chute.scenario_keys()
    assert all(isinstance(k, chute.KeyInfo) and k.allowed and k.meaning for k in keys)
    volume = chute.Scenario.describe("inflow.volume")
    assert (volume.default, volume.unit, volume.allowed) == ("15.0", "litres", "volume >= 0; > 0 with an inflow")
    assert chute.Scenario.describe("output.times").default == '"paper"'
    assert chute.Scenario.describe("numerics.cfl").unit == "" and chute.Scenario.describe("channel.slope").unit == "deg"
    assert str(volume) == call(command("chute_sim") + ["keys", "inflow.volume"]).stdout
    # each default is what a scenario without the key has
    defaults = chute.Scenario.default()
    for k in keys:
        assert defaults.with_values({k.key: tomllib.loads(f"v = {k.default}")["v"]}) == defaults, k.key


def test_describing_an_unknown_key_names_the_closest():
    with pytest.raises(chute.ScenarioError, match=r"^unknown key 'inflow\.volum' \(did you mean 'inflow\.volume'\?\)$"):
        chute.Scenario.describe("inflow.volum")
    with pytest.raises(chute.ScenarioError, match=r"numerics\.dry_depth' \(removed: .* use numerics\.dry_ratio"):
        chute.Scenario.describe("numerics.dry_depth")


def readme_part(name):
    text = (REPO / "README.md").read_text()
    found = re.search(rf"<!-- {name}: generated by [^>]*-->\n(.*?)<!-- end of {name} -->", text, re.S)
    assert found, f"README.md has no generated part '{name}'"
    return found[1]


def test_readme_tables_are_the_generated_ones():
    assert readme_part("scenario keys") == _core.key_table(), "regenerate it: chute_sim keys"
    assert readme_part("output variables") == output_table(), "regenerate it: chute.results.output_table()"


def test_every_output_variable_is_described_where_python_users_look(stratified_result):
    text = stratified_result.describe()
    for name in [*SERIES_COLUMNS, *EVENTS, "x", "time", "h", "u", "strata", "isochrons", "isochron_time"]:
        assert re.search(rf"^    {name} +\S+ +\S", text, re.M), name
    for name, (units, _) in SERIES_COLUMNS.items():
        assert units and MEANINGS[name] and name in chute.Series.__doc__
    assert all(name in chute.Result.__doc__ for name in EVENTS)
    assert SERIES_COLUMNS["wall_force"][0] == "N m-1" and "per metre of channel width" in MEANINGS["wall_force"]


# --- progress ---

def test_progress_reports_at_most_every_tenth_of_a_second_and_at_the_end():
    calls = []
    r = chute.run(LONG, progress=lambda t, t_end, steps: calls.append((time.perf_counter(), t, t_end, steps)))
    assert r.complete and len(calls) >= 4
    gaps = np.diff([c[0] for c in calls[:-1]])  # the time loop's reports; the last is the one at the end
    assert np.all(gaps >= 0.095), gaps.min()
    times = [c[1] for c in calls]
    assert times == sorted(times) and times[-1] == 3.0 and calls[-1][3] == r.steps
    assert {c[2] for c in calls} == {3.0}


def test_progress_true_draws_a_bar(capsys):
    chute.run(SMALL, progress=True)
    bar = capsys.readouterr().err
    assert "chute: 100%|" in bar and "t = 0.500 / 0.5 s" in bar and "steps" in bar


def test_progress_true_without_tqdm_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)  # makes the import fail
    with pytest.raises(ImportError, match=r"needs tqdm: pip install chute\[progress\]"):
        chute.run(SMALL, progress=True)
    with pytest.raises(chute.ScenarioError, match="progress must be True, False or a function"):
        chute.run(SMALL, progress="yes")


def test_an_error_in_the_report_stops_the_run_and_keeps_the_output(tmp_path):
    class Enough(Exception):
        pass

    def report(t, t_end, steps):
        raise Enough(f"at t = {t}")

    with pytest.raises(Enough):
        chute.run(LONG, output=tmp_path / "out.h5", progress=report)
    so_far = chute.load(tmp_path / "out.h5")
    assert not so_far.complete and 0.0 < so_far.series.time[-1] < 3.0
    assert chute.resume(tmp_path / "out.h5").complete  # with the state to continue from


def test_ctrl_c_stops_a_run_with_a_progress_bar(capsys, sigint_raises):
    threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
    with pytest.raises(KeyboardInterrupt, match=r"^interrupted by SIGINT at t = "):
        chute.run(LONG, progress=True)
    assert "chute:" in capsys.readouterr().err  # the bar was drawn, and closed


def on_a_terminal(argv):
    """stderr of argv run with stderr on a pseudo-terminal, as text."""
    main, side = pty.openpty()
    process = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=side)
    os.close(side)
    chunks = []
    while True:
        try:
            chunk = os.read(main, 4096)
        except OSError:  # EIO: the program has closed the terminal
            break
        if not chunk:
            break
        chunks.append(chunk)
    os.close(main)
    assert process.wait(timeout=120) == 0
    return b"".join(chunks).decode()


@pytest.mark.parametrize("program", ["chute_sim", "chute"])
def test_both_run_commands_show_the_progress_line_with_the_time_left(program, tmp_path):
    scenario = tmp_path / "long.toml"
    scenario.write_text("[numerics]\ncells = 2000\n[output]\nt_end = 3.0\n")
    out = tmp_path / "out.h5"
    text = on_a_terminal(command(program) + ["run", str(scenario), "-o", str(out)])
    lines = [line for line in re.split(r"[\r\n]", re.sub(r"\x1b\[K", "", text)) if line]
    progress = [line for line in lines if line.startswith("t = ")]
    assert progress and all(re.fullmatch(r"t = \d+\.\d{4} / 3 s +\d+% +\d+ steps +\d+\.\d s elapsed(, about "
                                         r"\d+\.\d s left)?", line) for line in progress), progress
    assert any(line.endswith(" left") for line in progress), progress
    assert re.fullmatch(rf"{re.escape(str(scenario))}: \d+ steps x 2000 cells in \d+\.\d\d s \(\d+\.\d M cell-steps/s\) "
                        rf"-> {re.escape(str(out))}", lines[-1]), lines[-1]
    quiet = on_a_terminal(command(program) + ["run", str(scenario), "-o", str(out), "-q"])
    assert quiet == ""


# --- earlier files under today's names ---

@pytest.mark.parametrize("name", ["earlier_result.h5", "earlier_checksummed_result.h5"])
def test_earlier_files_load_with_todays_series_names(name):
    r = chute.load(EARLIER / name)
    with h5py.File(EARLIER / name) as f:
        assert "x_steepest_rise" not in f["series"]
        np.testing.assert_array_equal(r.series.x_steepest_rise, f["series/shock_depth"][()])
    assert r.series.deposit_length.shape == r.series.time.shape and np.all(np.isnan(r.series.deposit_length))


def test_an_earlier_checkpoint_continues_with_deposit_lengths(tmp_path):
    with pytest.warns(RuntimeWarning, match="was computed by build"):  # an earlier build's
        again = chute.resume(EARLIER / "earlier_checksummed_checkpoint.h5", output=tmp_path / "out.h5")
    assert again.complete and again.steps == 46 and again.provenance["restarts"] == 1
    lengths = again.series.deposit_length
    assert np.isnan(lengths[0]) and not np.isnan(lengths[-1])  # the rows before the checkpoint were not recorded
    assert list(chute.load(tmp_path / "out.h5").series) == list(SERIES_COLUMNS)


def test_load_and_save_let_other_threads_run(tmp_path):
    """The file is read and written (in a child process) with the GIL released: a thread waiting for it
    runs during the call. With a switch interval of 10 s it could not otherwise run before the call ends."""
    r = chute.run(chute.Scenario.default().with_values({"numerics.cells": 200, "output.t_end": 0.5}))
    r.save(tmp_path / "out.h5")
    ran = []
    interval = sys.getswitchinterval()
    try:
        sys.setswitchinterval(10.0)
        for call_it in (lambda: chute.load(tmp_path / "out.h5"), lambda: r.save(tmp_path / "again.h5")):
            ran.clear()
            go = threading.Event()
            waiting = threading.Thread(target=lambda go=go: (go.wait(), ran.append(time.monotonic())))
            waiting.start()
            time.sleep(0.1)  # the thread waits for go
            go.set()  # now it wants the GIL, which this thread keeps for 10 s unless the call releases it
            before = time.monotonic()
            call_it()
            after = time.monotonic()
            waiting.join()
            assert ran and before <= ran[0] <= after  # it ran during the call
    finally:
        sys.setswitchinterval(interval)
    assert chute.load(tmp_path / "again.h5").steps == r.steps


# --- deposit_length: a deposit's length without a jump or a wall ---

def gentle(scale=1.0):
    """The benchmark at 15 deg on a 4 m chute, where the front stalls before the wall, scaled by Froude
    similarity: lengths x scale, times and velocities x sqrt(scale), volumes per width x scale^2."""
    root = scale ** 0.5
    return chute.Scenario.default().with_values({
        "channel.slope": 15.0, "channel.length": 4.0 * scale, "inflow.depth": 0.06 * scale,
        "inflow.velocity": 0.37 * root, "inflow.volume": 15.0 * scale ** 2, "numerics.cells": 200,
        "output.t_end": 30.0 * root, "output.times": [], "output.series_interval": 0.005 * root})


def test_deposit_length_needs_no_jump_and_scales_with_the_scenario():
    s = chute.run(gentle()).series
    assert np.isnan(s.support[-1]) and np.isnan(s.shock[-1])  # no jump, no heap at the wall
    assert 0.9 * s.front[-1] < s.deposit_length[-1] <= s.front[-1]
    scaled = chute.run(gentle(4.0))
    assert scaled.summary()["deposit_length"] == pytest.approx(4.0 * s.deposit_length[-1], rel=1e-12)


# --- the command lines: one convention ---

def test_study_and_paper_name_and_default_their_folder_alike():
    for name in ("study", "paper"):
        assert parser().parse_args([name]).output == name
        assert parser().parse_args([name, "-o", "out"]).output == parser().parse_args([name, "--output", "out"]).output
        assert "-o DIR, --output DIR" in parser()._subparsers._group_actions[0].choices[name].format_help()
    assert parser().parse_args(["paper", "--out", "earlier"]).output == "earlier"  # the earlier spelling still works


def test_chute_keys_prints_what_chute_sim_keys_prints():
    table = call(command("chute -m") + ["keys"])
    assert table.returncode == 0 and table.stdout == call(command("chute_sim") + ["keys"]).stdout == _core.key_table()
    some = ["output.every", "inflow.volume"]
    assert call(command("chute -m") + ["keys", *some]).stdout == call(command("chute_sim") + ["keys", *some]).stdout
    for program, prefix in (("chute -m", "chute"), ("chute_sim", "chute_sim")):
        done = call(command(program) + ["keys", "output.tims"])
        assert done.returncode == 2
        assert done.stderr == f"{prefix}: unknown key 'output.tims' (did you mean 'output.times'?)\n"
