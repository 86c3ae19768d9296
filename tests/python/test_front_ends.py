"""One run behaviour for both command lines: `chute_sim run` and `chute run` are the same run session
(io/run_command.hpp), so a signal mid-run, a checkpoint of another build and a restart come out the
same in both, but for the messages' prefix."""

import re
import signal
import subprocess

import h5py
import pytest

import chute
from chute import _core, cli
from test_cli import command
from test_restart import stopped_by_signal

# a few seconds of run on this machine: a signal sent after the first checkpoint comes well before the end
LONG = {"numerics.cells": 1000, "output.t_end": 40.0, "output.checkpoint_steps": 1000}
SHORT = {"numerics.cells": 200, "output.t_end": 2.0, "output.checkpoint_steps": 300}
PROGRAMS = ["chute_sim", "chute"]


def scenario_file(tmp_path, values):
    path = tmp_path / "s.toml"
    path.write_text(chute.Scenario.default().with_values(values).toml)
    return path


def same_but_prefix_and_numbers(text, program):
    """A message with the program's prefix and every number taken out."""
    return re.sub(r"(?<![\w.])\d+(\.\d+)?(e[-+]?\d+)?", "N", text.replace(f"{program}:", "PROGRAM:"))


def interrupted(program, sig, tmp_path):
    """Runs `program run`, stops it by sig after its first checkpoint; what it left and said."""
    folder = tmp_path / program
    folder.mkdir()
    scenario = scenario_file(folder, LONG)
    out, checkpoint = folder / "run.h5", folder / "run.checkpoint.h5"
    status, err = stopped_by_signal(program, scenario, out, sig)
    with h5py.File(out) as f:
        output = ("resume" in f, "checkpoint" in f.attrs, int(f.attrs["complete"]))
    with h5py.File(checkpoint) as f:
        saved = ("resume" in f, "checkpoint" in f.attrs, int(f.attrs["complete"]))
    stopped = chute.load(out)
    return {"status": status, "said": same_but_prefix_and_numbers(err.replace(str(folder), "DIR"), program),
            "files": sorted(q.name for q in folder.iterdir()), "output": output, "checkpoint": saved,
            "message": same_but_prefix_and_numbers(stopped.message, program),
            "resumed": chute.resume(out).complete}


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_mid_run_leaves_the_same_files_and_ends_the_same_way(sig, tmp_path):
    sim, py = (interrupted(program, sig, tmp_path) for program in PROGRAMS)
    assert sim == py
    assert sim["status"] == -sig  # ended by the signal, as the shell expects
    assert sim["said"] == f"PROGRAM: DIR/s.toml: interrupted by {sig.name} at t = N s (output so far in DIR/run.h5, " \
                          "complete = N; continue with --restart DIR/run.h5)\n"
    assert sim["files"] == ["run.checkpoint.h5", "run.h5", "s.toml"]
    assert sim["output"] == (True, False, 0)  # restartable, and not marked as a checkpoint a run may replace
    assert sim["checkpoint"] == (True, True, 0)
    assert sim["message"] == f"interrupted by {sig.name} at t = N s" and sim["resumed"]


def digest_text(text):
    """The digest io/hdf5.hpp stores for a string attribute (Digest::text): splitmix64 over its length
    and its bytes eight to a word."""
    mask = (1 << 64) - 1

    def word(h, w):
        z = (h ^ w) & mask
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & mask
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & mask
        return ((z ^ (z >> 31)) + 0x9E3779B97F4A7C15) & mask

    data = text.encode()
    h = word(0x6A09E667F3BCC908, len(data))
    for i in range(0, len(data), 8):
        h = word(h, int.from_bytes(data[i:i + 8], "little"))
    return h


def as_if_from_another_build(path, revision="0123abc"):
    """Gives the checkpoint at path another git revision, with its checksum, as another build writes it."""
    with h5py.File(path, "a") as f:
        f.attrs["git_revision"] = revision
        lines = [f"attribute git_revision {digest_text(revision):016x}" if line.startswith("attribute git_revision ")
                 else line for line in f.attrs["checksums"].split("\n")]
        f.attrs["checksums"] = "\n".join(lines)


@pytest.fixture
def foreign_checkpoint(tmp_path):
    scenario = scenario_file(tmp_path, SHORT)
    checkpoint = tmp_path / "c.h5"
    chute.run(chute.Scenario.from_toml(scenario), checkpoint=checkpoint)  # the last periodic one stays
    as_if_from_another_build(checkpoint)
    assert chute.load(checkpoint).provenance["git_revision"] == "0123abc"  # still a valid file
    return scenario, checkpoint


def test_a_checkpoint_of_another_build_is_a_warning_in_both(foreign_checkpoint, tmp_path):
    scenario, checkpoint = foreign_checkpoint
    said = {}
    for program in PROGRAMS:
        out = tmp_path / f"{program}.h5"
        r = subprocess.run(command(program) + ["run", str(scenario), "--restart", str(checkpoint), "-o", str(out), "-q"],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        assert chute.load(out).complete
        said[program] = r.stderr.replace(f"{program}:", "PROGRAM:")
    assert said["chute_sim"] == said["chute"]
    assert said["chute"].startswith(f"PROGRAM: warning: {checkpoint} was computed by build 0123abc (")
    assert said["chute"].endswith("the continued run is bitwise the uninterrupted one only for the same source and "
                                  "flags\n") and said["chute"].count("\n") == 1
    with pytest.warns(RuntimeWarning, match="was computed by build 0123abc"):
        assert chute.resume(checkpoint).complete


@pytest.mark.parametrize("with_scenario", [True, False], ids=["scenario given", "checkpoint only"])
def test_chute_run_reads_its_checkpoint_once_on_restart(with_scenario, tmp_path):
    scenario = scenario_file(tmp_path, SHORT)
    checkpoint, out = tmp_path / "c.h5", tmp_path / "out.h5"
    chute.run(chute.Scenario.from_toml(scenario), checkpoint=checkpoint)
    before = _core.files_read()
    given = [str(scenario)] if with_scenario else []
    assert cli.main(["run", *given, "--restart", str(checkpoint), "-o", str(out), "-q"]) == 0
    assert _core.files_read() - before == 1
    assert chute.load(out).complete
