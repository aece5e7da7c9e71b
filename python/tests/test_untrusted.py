"""The Python half of the red-team pass over untrusted input (issue 21): each test reproduces a
defect as it was reported and asserts what happens now."""

import json
import os
import subprocess
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import ce150

EXAMPLE = Path(__file__).resolve().parents[2] / "scenarios" / "example.toml"


def test_another_preset_runs_without_the_scenarios_gain_overrides_as_the_cli_does():
    # example.toml overrides DOB-SMC gains; with preset="paper" Python applied them to paper
    # (IAE 487.665) while the CLI's --preset dropped them (502.663). One rule now: the CLI's.
    cli = os.environ.get("CE150_SIM_BIN")
    if cli is None:
        pytest.skip("CE150_SIM_BIN not set")
    r = ce150.simulate(str(EXAMPLE), preset="paper")
    out = subprocess.run(
        [cli, "run", str(EXAMPLE), "--preset", "paper", "--no-log"],
        capture_output=True,
        text=True,
        check=True,
    )
    table = "".join(line + "\n" for line in out.stdout.splitlines() if line.startswith("|"))
    assert r.table == table
    assert r.preset == "paper"
    # pid has no DOB-SMC gains: the CLI ran it, Python raised; both run it now.
    assert ce150.simulate(str(EXAMPLE), preset="pid", duration=1.0).preset == "pid"


@pytest.mark.parametrize("chunk_size", [-1, 0])
def test_a_chunk_size_below_one_is_an_error_not_an_empty_sweep(chunk_size):
    with ThreadPoolExecutor(2) as ex, pytest.raises(ValueError, match="chunk_size"):
        ce150.sweep("nominal", 4, executor=ex, chunk_size=chunk_size)


def test_a_half_written_log_is_a_value_error_naming_the_file(tmp_path):
    r = ce150.simulate("nominal", duration=1.0)
    path = Path(r.to_mcap(tmp_path / "a.mcap"))
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="cut.mcap"):
        ce150.read_mcap(cut)
    with pytest.raises(FileNotFoundError):
        ce150.read_mcap(tmp_path / "missing.mcap")


@pytest.mark.parametrize(
    "overrides, kind, words",
    [
        ({"substeps": "3"}, TypeError, "substeps must be an int"),
        ({"delay": 1}, TypeError, "delay must be a bool"),
        ({"duration": True}, TypeError, "duration must be a number"),
        ({"plant_seed": -1}, ValueError, "plant_seed must be in"),
        ({"name": 3}, TypeError, "name must be a str"),
    ],
)
def test_replace_raises_the_documented_types_naming_the_argument(overrides, kind, words):
    with pytest.raises(kind, match=words):
        ce150.Scenario.builtin("nominal").replace(**overrides)


def test_sweep_argument_types():
    with pytest.raises(TypeError, match="n: expected an int"):
        ce150.sweep("nominal", 2.0)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="executor"):
        ce150.sweep("nominal", 2, executor=5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="at least 1"):
        ce150.sweep("nominal", -1)


def test_a_broadcast_beyond_memory_is_a_memory_error_not_an_abort():
    u = np.broadcast_to(np.zeros(2), (10**12, 2))
    with pytest.raises(MemoryError, match="do not fit in memory"):
        ce150.Plant().run(u, 1e-3)


def test_a_plant_shared_by_two_threads_says_so():
    # Documented (docs/python.md): a Plant is one mutable object; a second thread calling it
    # while a run holds it gets a RuntimeError, never a corrupt state.
    p = ce150.Plant()
    u = np.zeros((2_000_000, 2))
    errors = []

    def other():
        try:
            p.run(np.zeros((1, 2)), 1e-3)
        except RuntimeError as e:
            errors.append(str(e))

    t = threading.Thread(target=lambda: p.run(u, 1e-4))
    t.start()
    threads = [threading.Thread(target=other) for _ in range(20)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    t.join()
    assert all("borrowed" in e for e in errors), errors
    assert np.all(np.isfinite(p.state))


def test_to_mcap_from_eight_threads_to_one_path_gives_one_file_and_seven_clear_errors(tmp_path):
    r = ce150.simulate("nominal", duration=2.0)
    target = tmp_path / "one.mcap"
    results: list = []

    def write() -> None:
        try:
            results.append(r.to_mcap(target))
        except FileExistsError as e:
            results.append(e)
        except OSError as e:  # reserved by a writer still going
            results.append(e)

    threads = [threading.Thread(target=write) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    written = [x for x in results if isinstance(x, str)]
    errors = [x for x in results if isinstance(x, OSError)]
    assert len(written) == 1 and len(errors) == 7, results
    for e in errors:
        assert "one.mcap" in str(e) and ("exists" in str(e) or "being written" in str(e)), e
    assert sorted(os.listdir(tmp_path)) == ["one.mcap"]
    assert ce150.read_mcap(target).arrays["elevation"].shape == (2000,)


def test_every_and_channels_keep_fewer_samples_with_the_full_rate_metrics():
    full = ce150.simulate("nominal", duration=5.0)
    part = ce150.simulate("nominal", duration=5.0, every=10, channels=["elevation", "/command"])
    assert part.metrics == full.metrics and part.table == full.table
    assert set(part.arrays) == {
        "t",
        "elevation",
        "u1",
        "u2",
        "main_torque",
        "tail_torque",
        "u1_saturated",
        "u2_saturated",
    }
    assert np.array_equal(part.elevation, full.elevation[::10])
    assert np.array_equal(part.t, full.t[::10])
    with pytest.raises(ValueError, match="unknown channel"):
        ce150.simulate("nominal", duration=1.0, channels=["bogus"])
    with pytest.raises(ValueError, match="every must be at least 1"):
        ce150.simulate("nominal", duration=1.0, every=0)
    with pytest.raises(ValueError, match="full-rate"):
        part.to_mcap("never.mcap")
    with pytest.raises(ValueError, match="every must be at least 1"):
        ce150.simulate("nominal", duration=1.0, every=-1)
    some = ce150.simulate("nominal", duration=1.0, channels=["/state"])
    with pytest.raises(ValueError, match="needs every channel"):
        some.to_mcap("never.mcap")
    with pytest.raises(ValueError, match="besides `t`"):
        ce150.simulate("nominal", duration=1.0, channels=["t"])
    with pytest.raises(MemoryError, match="stream a log"):
        ce150.simulate("nominal", duration=1e7)


@pytest.mark.parametrize(
    "call",
    [
        lambda s: ce150.Controller(s),  # preset
        lambda s: ce150.Controller("paper", **{s: 1.0}),  # gain
        lambda s: ce150.Params(**{s: 1.0}),  # parameter
        lambda s: ce150.Scenario.builtin("nominal").replace(**{s: 1.0}),  # setting (key)
        lambda s: ce150.Scenario.builtin(s),  # scenario name
        lambda s: ce150.simulate("nominal", duration=0.1, channels=[s]),  # channel
        lambda s: ce150.sweep("nominal", 1, preset=s),  # preset again, through the sweep
        # A TOML basic string with escapes (\n, \u001b) puts the characters into the file's value.
        lambda s: ce150.Scenario.parse(f"duration = 1\n[controller]\npreset = {json.dumps(s)}\n"),
    ],
    ids=["preset", "gain", "parameter", "setting", "scenario", "channel", "sweep-preset", "file"],
)
@pytest.mark.parametrize("text", ["a\nb", "esc\x1b[2Jx", "nul\x00x", "bell\x07"])
def test_user_strings_in_errors_are_escaped_on_one_line(call, text):
    with pytest.raises(ValueError) as e:
        call(text)
    message = str(e.value)
    assert "\n" not in message and "\x1b" not in message and "\x00" not in message, message
    assert not any(ord(c) < 32 for c in message), message
