"""Interruption, checkpoints and restart, faults, provenance: a run stopped by a signal or Ctrl-C
leaves a valid file marked incomplete, and continuing it gives bitwise the result never stopped."""

import shutil
import signal
import subprocess
import sys
import textwrap
import threading
import time

import h5py
import numpy as np
import pytest

import chute
from conftest import restore_sigint
from test_cli import command

# ~0.5 s of run on this machine; the first checkpoint comes after 1000 steps (a few ms)
LONG = {"numerics.cells": 1000, "output.t_end": 8.0, "output.checkpoint_steps": 1000}


def datasets(path):
    """Every dataset of a result file as bytes (attributes like the start time differ between runs)."""
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()].tobytes()) if isinstance(obj, h5py.Dataset) else None)
    return out


def same_result(a, b):
    for name in ("x", "time", "h", "u"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    for name in a.series:
        assert a.series[name].tobytes() == b.series[name].tobytes(), name
    assert a.steps == b.steps
    for name in ("impact_time", "impact_velocity", "stop_time"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name


@pytest.fixture(scope="module")
def long_scenario(tmp_path_factory):
    path = tmp_path_factory.mktemp("long") / "long.toml"
    path.write_text(chute.Scenario.default().with_values(LONG).toml)
    return path


@pytest.fixture(scope="module")
def uninterrupted(long_scenario, tmp_path_factory):
    out = tmp_path_factory.mktemp("whole") / "whole.h5"
    assert subprocess.run(command("chute_sim") + ["run", str(long_scenario), "-o", str(out), "-q"]).returncode == 0
    return out


def wait_for(path, process, seconds=60):
    deadline = time.monotonic() + seconds
    while not path.exists():
        assert process.poll() is None, "the run ended before its first checkpoint"
        assert time.monotonic() < deadline, f"no {path.name} after {seconds} s"
        time.sleep(0.005)


def stopped_by_signal(program, scenario, out, sig):
    """Runs `program run SCENARIO -o OUT -q`, sends it sig once its first checkpoint is written; its exit
    status and standard error."""
    p = subprocess.Popen(command(program) + ["run", str(scenario), "-o", str(out), "-q"],
                         stderr=subprocess.PIPE, text=True, preexec_fn=restore_sigint)
    wait_for(out.with_name(out.stem + ".checkpoint.h5"), p)
    p.send_signal(sig)
    _, err = p.communicate(timeout=120)
    return p.returncode, err


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP], ids=["SIGINT", "SIGTERM", "SIGHUP"])
@pytest.mark.parametrize("program", ["chute_sim", "chute"])
def test_signal_flushes_a_valid_incomplete_file_that_restarts_bitwise(program, sig, long_scenario, uninterrupted,
                                                                      tmp_path):
    out = tmp_path / "run.h5"
    status, err = stopped_by_signal(program, long_scenario, out, sig)
    assert status == -sig, err  # ended by the signal, as the shell expects (130 / 143 / 129)
    assert err.count("\n") == 1 and f"interrupted by {sig.name}" in err and f"--restart {out}" in err, err
    stopped = chute.load(out)
    assert not stopped.complete and stopped.message.startswith(f"interrupted by {sig.name} at t = ")
    assert 0 < stopped.series["time"][-1] < LONG["output.t_end"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.checkpoint.h5", "run.h5"]  # no temporary left

    again = tmp_path / "again.h5"
    r = subprocess.run(command("chute_sim") + ["run", "--restart", str(out), "-o", str(again), "-q"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert datasets(again) == datasets(uninterrupted)
    resumed = chute.load(again)
    assert resumed.complete and resumed.message == "" and resumed.provenance["restarts"] == 1
    assert resumed.provenance["started"] == stopped.provenance["started"]


def test_periodic_checkpoint_restarts_bitwise_and_is_removed_on_completion(long_scenario, uninterrupted, tmp_path):
    out, checkpoint = tmp_path / "run.h5", tmp_path / "run.checkpoint.h5"
    p = subprocess.Popen(command("chute_sim") + ["run", str(long_scenario), "-o", str(out), "-q"])
    wait_for(checkpoint, p)
    p.kill()  # SIGKILL: nothing is flushed, the last checkpoint is what survives
    p.wait(timeout=60)
    assert not out.exists() and checkpoint.exists()
    saved = chute.load(checkpoint)
    assert not saved.complete and saved.message.startswith("checkpoint at t = ")

    again = tmp_path / "again.h5"
    r = subprocess.run(command("chute_sim") + ["run", str(long_scenario), "--restart", str(checkpoint),
                                               "-o", str(again), "-q"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert datasets(again) == datasets(uninterrupted)
    assert not (tmp_path / "again.checkpoint.h5").exists()  # superseded by the complete output


def test_restart_refuses_changes_and_files_without_a_state(long_scenario, uninterrupted, tmp_path):
    checkpoint = tmp_path / "c.h5"
    chute.run(chute.Scenario.from_toml(long_scenario), checkpoint=checkpoint)
    cmd = command("chute_sim") + ["run", "-o", str(tmp_path / "x.h5")]
    r = subprocess.run(cmd + ["--restart", str(uninterrupted)], capture_output=True, text=True)
    assert r.returncode == 1 and "holds no state to continue from" in r.stderr and "complete" in r.stderr
    r = subprocess.run(cmd + ["--restart", str(uninterrupted), "--set", "numerics.cfl=0.4"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "not allowed with --restart" in r.stderr
    other = tmp_path / "other.toml"
    other.write_text("[numerics]\ncells = 500\n")
    r = subprocess.run(cmd + [str(other), "--restart", str(checkpoint)], capture_output=True, text=True)
    assert r.returncode == 2 and "differs from the scenario of the checkpoint" in r.stderr
    assert not (tmp_path / "x.h5").exists()


def test_python_checkpoint_and_resume_are_bitwise(tmp_path):
    scenario = chute.Scenario.default().with_values({"numerics.cells": 200, "output.t_end": 3.0,
                                                     "output.checkpoint_steps": 1000,
                                                     "inflow.materials": [{"name": "a", "volume": 7.0},
                                                                          {"name": "b", "volume": 8.0}]})
    checkpoint = tmp_path / "c.h5"
    whole = chute.run(scenario, checkpoint=checkpoint)
    saved = chute.load(checkpoint)  # the last periodic checkpoint
    assert not saved.complete and 0 < saved.steps < whole.steps
    resumed = chute.resume(checkpoint)
    same_result(whole, resumed)
    assert resumed.strata.tobytes() == whole.strata.tobytes()
    assert resumed.isochrons.tobytes() == whole.isochrons.tobytes()
    assert resumed.isochron_time.tobytes() == whole.isochron_time.tobytes()
    assert resumed.provenance["restarts"] == 1
    whole.save(tmp_path / "whole.h5")
    with pytest.raises(chute.OutputError, match="holds no state to continue from"):
        chute.resume(tmp_path / "whole.h5")


def test_ctrl_c_in_python_writes_a_checkpoint_then_raises(tmp_path, long_scenario):
    checkpoint = tmp_path / "c.h5"
    script = textwrap.dedent(f"""
        import chute
        chute.run(chute.Scenario.from_toml({str(long_scenario)!r}), checkpoint={str(checkpoint)!r})
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE, text=True, preexec_fn=restore_sigint)
    wait_for(checkpoint, p)
    first = checkpoint.stat().st_mtime_ns
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode != 0 and "KeyboardInterrupt" in err
    assert checkpoint.stat().st_mtime_ns >= first
    stopped = chute.load(checkpoint)
    assert not stopped.complete
    same_result(chute.run(long_scenario), chute.resume(checkpoint))


def test_numerical_fault_keeps_the_output_so_far(tmp_path):
    out = tmp_path / "fault.h5"
    r = subprocess.run(command("chute_sim") + ["run", "-o", str(out), "--set", "numerics.cells=200",
                                               "--set", "numerics.mass_tolerance=1e-300", "/dev/null"],
                       capture_output=True, text=True)
    assert r.returncode == 1
    assert r.stderr.count("\n") == 1 and "numerical fault at t = " in r.stderr and "mass balance" in r.stderr
    kept = chute.load(out)
    assert not kept.complete and "numerical fault" in kept.message and kept.series["time"].size >= 1
    result = chute.run(chute.Scenario.default().with_values({"numerics.cells": 200, "numerics.min_time_step": 1.0}))
    assert not result.complete and "below numerics.min_time_step = 1 s" in result.message


def test_provenance_in_every_file(coarse_result, tmp_path):
    p = coarse_result.provenance
    assert p["chute_version"] == chute.__version__
    assert p["build_type"] not in ("", "unknown") and p["compiler"] != "unknown" and p["git_revision"] != ""
    assert p["started"] <= p["finished"] and p["finished"].endswith("Z") and p["restarts"] == 0
    coarse_result.save(tmp_path / "r.h5")
    assert chute.load(tmp_path / "r.h5").provenance == p
    with h5py.File(tmp_path / "r.h5") as f:
        assert f.attrs["scenario"] == coarse_result.scenario.toml
        assert {"chute_version", "build_type", "git_revision", "compiler", "host", "started", "finished",
                "restarts"} <= set(f.attrs)


@pytest.mark.parametrize("program", ["chute_sim", "chute"])
def test_checkpoint_must_not_be_the_output_and_others_files_are_left_alone(program, tmp_path):
    out = tmp_path / "run.h5"
    short = ["--set", "numerics.cells=100", "--set", "output.t_end=0.5"]
    r = subprocess.run(command(program) + ["run", "/dev/null", "-o", str(out), "--checkpoint", str(out)] + short,
                       capture_output=True, text=True)
    assert r.returncode == 2 and "is the output file" in r.stderr and not out.exists()
    # a checkpoint this run did not write (another run's) survives the run's completion
    other = tmp_path / "run.checkpoint.h5"
    other.write_bytes(b"another run's checkpoint")
    r = subprocess.run(command(program) + ["run", "/dev/null", "-o", str(out), "-q"] + short,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert chute.load(out).complete and other.read_bytes() == b"another run's checkpoint"


def test_a_checkpoint_that_cannot_be_written_is_a_warning_and_the_run_goes_on(tmp_path, long_scenario):
    # the checkpoints' folder disappears after the first checkpoint: every later one fails
    folder = tmp_path / "checkpoints"
    folder.mkdir()
    checkpoint, out = folder / "c.h5", tmp_path / "run.h5"
    p = subprocess.Popen(command("chute_sim") + ["run", str(long_scenario), "-o", str(out), "-q",
                                                 "--checkpoint", str(checkpoint)], stderr=subprocess.PIPE, text=True)
    wait_for(checkpoint, p)
    shutil.rmtree(folder)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 0, err
    assert err.count("warning: cannot write") == 1 and "(the run goes on; later failures are not reported)" in err
    assert chute.load(out).complete

    folder.mkdir()
    scenario = chute.Scenario.from_toml(long_scenario)
    remover = threading.Thread(target=lambda: (wait_for_file(checkpoint), shutil.rmtree(folder)))
    remover.start()
    with pytest.warns(RuntimeWarning, match="the run went on"):
        result = chute.run(scenario, checkpoint=checkpoint)
    remover.join()
    assert result.complete


def wait_for_file(path, seconds=60):
    deadline = time.monotonic() + seconds
    while not path.exists() and time.monotonic() < deadline:
        time.sleep(0.001)


def test_a_damaged_resume_group_is_an_output_error(tmp_path):
    checkpoint = tmp_path / "c.h5"
    scenario = chute.Scenario.default().with_values({"numerics.cells": 100, "output.t_end": 1.0,
                                                     "output.checkpoint_steps": 100})
    chute.run(scenario, checkpoint=checkpoint)
    with h5py.File(checkpoint, "a") as f:
        del f["resume/h"]
        f["resume"].attrs["steps"] = "many"
    with pytest.raises(chute.OutputError, match="group 'resume'"):
        chute.resume(checkpoint)
    assert chute.load(checkpoint).steps > 0  # the result part is still readable
