"""Damaged result files and checkpoints are detected: every numeric dataset carries HDF5's Fletcher-32
filter, the root and the resume group a digest of every item chute reads back (attribute 'checksums'),
and what is read must fit its own scenario (io/hdf5.hpp check_contents, check_resume).

Files are damaged at random with a fixed seed. A load either raises OutputError naming the file, or
returns exactly the original data (the damage hit bytes chute does not read: free space, the units and
long_name texts, dimension-scale references); a restart either refuses the checkpoint or continues to
the uninterrupted run's result, bit for bit. Then the damages found by hand, on a current checkpoint
and on one written by chute 0.1.0 before files had checksums (tests/data/earlier_*.h5)."""

import random
import shutil
import subprocess

import h5py
import numpy as np
import pytest

import chute
from conftest import REPO
from test_cli import command

SEED = 20261218
RESULTS, CHECKPOINTS, RESTARTS_BY_CHUTE_SIM = 400, 200, 30
# the scenario of tests/data/earlier_*.h5: 46 steps, two materials; a checkpoint every 20 steps
SMALL = {"numerics.cells": 40, "output.t_end": 0.4, "output.times": [0.2, 0.4], "output.checkpoint_steps": 20,
         "inflow.materials": [{"name": "grey", "volume": 5.0}, {"name": "white", "volume": 10.0}]}
EARLIER = REPO / "tests" / "data"


@pytest.fixture(scope="module")
def scenario():
    return chute.Scenario.default().with_values(SMALL)


@pytest.fixture(scope="module")
def files(scenario, tmp_path_factory):
    """A result file, the last checkpoint of the same run (after step 40), and the result itself."""
    folder = tmp_path_factory.mktemp("good")
    whole = chute.run(scenario, checkpoint=folder / "checkpoint.h5")
    whole.save(folder / "result.h5")
    return folder / "result.h5", folder / "checkpoint.h5", whole


def contents(r):
    """Everything a Result holds, as bytes and values: equal means bitwise the same data."""
    arrays = {name: getattr(r, name) for name in ("x", "time", "h", "u", "strata", "isochrons", "isochron_time")}
    out = {name: None if a is None else (a.shape, a.dtype.str, a.tobytes()) for name, a in arrays.items()}
    out.update({f"series/{name}": (a.dtype.str, a.tobytes()) for name, a in r.series.items()})
    out.update({name: np.float64(getattr(r, name)).tobytes() for name in chute.results.EVENTS})
    out.update(materials=r.materials, steps=r.steps, complete=r.complete, message=r.message, scenario=r.scenario.toml,
               provenance=r.provenance)
    return out


def run_contents(r):
    """What a continued run must reproduce bitwise: contents() less the provenance and the scenario (the
    checkpoint's carries output.checkpoint_steps)."""
    out = contents(r)
    del out["provenance"], out["scenario"]
    return out


def damage(data, rng):
    """A copy of data with one of: 1-8 bytes set to random values, one bit flipped, or a run of 2-64
    bytes overwritten with random bytes. Never the same bytes."""
    while True:
        d = bytearray(data)
        kind = rng.randrange(3)
        if kind == 0:
            for _ in range(rng.randint(1, 8)):
                d[rng.randrange(len(d))] = rng.randrange(256)
        elif kind == 1:
            d[rng.randrange(len(d))] ^= 1 << rng.randrange(8)
        else:
            n = rng.randint(2, 64)
            at = rng.randrange(len(d) - n)
            d[at:at + n] = bytes(rng.randrange(256) for _ in range(n))
        if d != data:
            return bytes(d)


def one_line(message, start):
    assert message.startswith(start) and "\n" not in message, message


def test_randomly_damaged_results_never_load_changed_data(files, tmp_path):
    result, _, _ = files
    original, data = contents(chute.load(result)), result.read_bytes()
    rng = random.Random(SEED)
    path = tmp_path / "damaged.h5"
    detected = unchanged = 0
    silent = []
    for i in range(RESULTS):
        path.write_bytes(damage(data, rng))
        try:
            loaded = chute.load(path)
        except chute.OutputError as e:
            one_line(str(e), f"cannot read '{path}': ")
            detected += 1
            continue
        if contents(loaded) == original:
            unchanged += 1
        else:
            silent.append(i)
    print(f"\n{RESULTS} damaged result files: {detected} refused, {unchanged} loaded unchanged, {len(silent)} silent")
    assert silent == [], f"damaged files {silent} loaded with changed data"
    assert detected + unchanged == RESULTS and detected > 0


def test_randomly_damaged_checkpoints_never_restart_to_wrong_results(files, tmp_path):
    _, checkpoint, whole = files
    expected, data = run_contents(whole), checkpoint.read_bytes()
    rng = random.Random(SEED + 1)
    refused = continued = 0
    wrong = []
    for i in range(CHECKPOINTS):
        path = tmp_path / f"damaged-{i}.h5"
        path.write_bytes(damage(data, rng))
        if i < RESTARTS_BY_CHUTE_SIM:  # the program, as a batch job would run it
            out = tmp_path / f"out-{i}.h5"
            r = subprocess.run(command("chute_sim") + ["run", "--restart", str(path), "-o", str(out), "-q"],
                               capture_output=True, text=True)
            if r.returncode == 0:
                ok = run_contents(chute.load(out)) == expected
            else:
                assert r.returncode == 1 and not out.exists(), r.stderr
                one_line(r.stderr.rstrip("\n"), "chute_sim: cannot ")
                assert str(path) in r.stderr
                ok = None
        else:
            try:
                ok = run_contents(chute.resume(path)) == expected
            except chute.OutputError as e:
                assert str(path) in str(e)
                one_line(str(e), "cannot ")
                ok = None
        if ok is None:
            refused += 1
        elif ok:
            continued += 1
        else:
            wrong.append(i)
        path.unlink()
    print(f"\n{CHECKPOINTS} damaged checkpoints ({RESTARTS_BY_CHUTE_SIM} by chute_sim --restart): {refused} refused, "
          f"{continued} continued to the uninterrupted result, {len(wrong)} wrong")
    assert wrong == [], f"damaged checkpoints {wrong} restarted to other results"
    assert refused > 0


# --- the damages found by hand, through h5py (each chunk's Fletcher-32 is then right) ---

def edited(original, tmp_path, change):
    path = tmp_path / "edited.h5"
    shutil.copyfile(original, path)
    with h5py.File(path, "r+") as f:
        change(f)
    return path


def set_resume(name, value):
    return lambda f: f["resume"].attrs.__setitem__(name, value)


def change_scenario(change):
    return lambda f: f.attrs.__setitem__("scenario", change(f.attrs["scenario"]))


def slope(text):
    assert "slope = 50.0" in text
    return text.replace("slope = 50.0", "slope = 35.0")


def cut(text):
    """The first half, at a line's end: valid TOML, every later key at its default."""
    return text[:text.rindex("\n", 0, len(text) // 2) + 1]


def refuses_restart(path, match):
    """chute.resume and chute_sim --restart refuse path with one line that contains match."""
    with pytest.raises(chute.OutputError) as info:
        chute.resume(path)
    one_line(str(info.value), "cannot ")
    assert str(path) in str(info.value) and match in str(info.value), str(info.value)
    r = subprocess.run(command("chute_sim") + ["run", "--restart", str(path), "-o", str(path.with_name("out.h5")), "-q"],
                       capture_output=True, text=True)
    assert r.returncode == 1 and match in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert not path.with_name("out.h5").exists()


CURRENT = {
    "steps 2^63-1": (set_resume("steps", np.int64(2**63 - 1)), "group 'resume': attribute 'steps' does not match its checksum"),
    "next_sample NaN": (set_resume("next_sample", np.nan), "group 'resume': attribute 'next_sample' does not match its checksum"),
    "slope changed": (change_scenario(slope), "attribute 'scenario' does not match its checksum"),
    "scenario cut in half": (change_scenario(cut), "attribute 'scenario' does not match its checksum"),
}


@pytest.mark.parametrize("name", CURRENT.keys())
def test_hand_made_damage_to_a_checkpoint_is_refused(files, tmp_path, name):
    change, match = CURRENT[name]
    refuses_restart(edited(files[1], tmp_path, change), match)


# A file of chute 0.1.0 has no checksums: it loads and restarts as before, and what does not fit its
# scenario or is out of range is refused. A changed slope fits: only a checksum could tell.
EARLIER_DAMAGE = {
    "steps 2^63-1": (set_resume("steps", np.int64(2**63 - 1)),
                     "group 'resume': attribute 'steps' = 9223372036854775807 differs from the result's steps = 40"),
    "next_sample NaN": (set_resume("next_sample", np.nan),
                        "group 'resume': attribute 'next_sample' = nan s: allowed time < next_sample <= time + "
                        "output.series_interval"),
    "scenario cut in half": (change_scenario(cut), "dataset 'x' has 40 cells, its scenario 2000 (numerics.cells)"),
}


@pytest.mark.parametrize("name", EARLIER_DAMAGE.keys())
def test_hand_made_damage_to_an_earlier_checkpoint_is_refused(tmp_path, name):
    change, match = EARLIER_DAMAGE[name]
    refuses_restart(edited(EARLIER / "earlier_checkpoint.h5", tmp_path, change), match)


def test_earlier_files_load_and_restart(scenario, tmp_path):
    r = chute.load(EARLIER / "earlier_result.h5")
    assert r.complete and r.materials == ("grey", "white") and r.steps == 46
    with h5py.File(EARLIER / "earlier_result.h5") as f:
        assert "checksums" not in f.attrs and not f["h"].fletcher32
    with pytest.warns(RuntimeWarning, match="was computed by build"):  # an earlier build's
        again = chute.resume(EARLIER / "earlier_checkpoint.h5")
    assert again.complete and again.steps == 46 and again.provenance["restarts"] == 1
    assert list(again.time) == [0.2, 0.4]


def test_an_earlier_checkpoint_at_the_largest_step_count_stops_with_a_fault(tmp_path):
    """Both step counts set alike pass the checks; the time loop then stops instead of overflowing."""
    def largest(f):
        f.attrs["steps"] = f["resume"].attrs["steps"] = np.int64(2**63 - 1)
    with pytest.warns(RuntimeWarning, match="was computed by build"):
        r = chute.resume(edited(EARLIER / "earlier_checkpoint.h5", tmp_path, largest))
    assert not r.complete and "the step count cannot grow further" in r.message and r.steps == 2**63 - 1


def test_a_damaged_chunk_is_refused_by_chute_and_by_h5py(files, tmp_path):
    result = files[0]
    with h5py.File(result) as f:
        assert all(f[name].fletcher32 for name in ("x", "time", "h", "u", "strata", "series/volume"))
        chunk = f["h"].id.get_chunk_info(0)
    data = bytearray(result.read_bytes())
    data[chunk.byte_offset + 100] ^= 0x04  # one bit of a stored depth
    path = tmp_path / "flipped.h5"
    path.write_bytes(bytes(data))
    with pytest.raises(chute.OutputError, match=r"dataset 'h' does not match its checksum \(HDF5's Fletcher-32"):
        chute.load(path)
    with h5py.File(path) as f, pytest.raises(OSError):
        f["h"][()]
