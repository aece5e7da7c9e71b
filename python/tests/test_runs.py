"""simulate, logs, sweeps, executors, interrupts and figures (tuning: test_tune.py)."""

import _thread
import os
import pickle
import subprocess
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import ce150


def test_simulate_is_the_cli_bit_for_bit(cli, tmp_path):
    out = subprocess.run(
        [cli, "run", "rig", "--out", str(tmp_path / "cli.mcap")],
        capture_output=True,
        text=True,
        check=True,
    )
    r = ce150.simulate("rig")
    table = "".join(line + "\n" for line in out.stdout.splitlines() if line.startswith("|"))
    assert r.table == table
    log = ce150.read_mcap(tmp_path / "cli.mcap")
    st = log["/state"]
    assert len(st["elevation"]) == len(r.t) == 61_000
    # One vocabulary: every array simulate returns is in the log under the same name, equal.
    assert set(log.arrays) == set(r.arrays) == set(ce150.CHANNELS)
    for name in ce150.CHANNELS:
        if name == "t":  # the log's time is the message time, rounded to ns
            assert np.max(np.abs(log.arrays["t"] - r.t)) < 1e-9
        else:
            assert np.array_equal(log.arrays[name], r.arrays[name]), name
    assert np.array_equal(r.u1, log["/command"]["u1"])
    assert np.array_equal(r.elevation_measured, log["/measurement"]["elevation_measured"])
    assert log["/metrics"]["elevation_iae"][0] == r.metrics["elevation"]["iae"]
    assert np.array_equal(st["log_time"], np.round(r.t * 1e9).astype(np.uint64))
    # Schemas as the mcap package sees them: jsonschema, and each message has every field.
    import json

    from mcap.reader import make_reader

    with open(tmp_path / "cli.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary.statistics.message_count == 6 * 61_000 + 1
    for ch in summary.channels.values():
        schema = summary.schemas[ch.schema_id]
        assert schema.encoding == "jsonschema" and ch.message_encoding == "json"
        props = json.loads(schema.data)["properties"]
        assert set(props) == set(log[ch.topic]) - {"log_time"}, ch.topic
        counts = summary.statistics.channel_message_counts[ch.id]
        assert counts == (1 if ch.topic == "/metrics" else 61_000)


def test_to_mcap_round_trips_and_keeps_existing_files(tmp_path):
    r = ce150.simulate("nominal", duration=5.0)
    path = r.to_mcap(tmp_path / "a.mcap")
    log = ce150.read_mcap(path)
    assert set(log.topics) == {
        "/state",
        "/measurement",
        "/reference",
        "/command",
        "/controller",
        "/disturbance",
        "/metrics",
    }
    for topic, field, arr in [
        ("/state", "azimuth_rate", r.azimuth_rate),
        ("/reference", "elevation_reference_smoothed", r.elevation_reference_smoothed),
        ("/command", "u2_saturated", r.u2_saturated),
        ("/controller", "fault", r.fault),
        ("/disturbance", "azimuth_disturbance", r.azimuth_disturbance),
    ]:
        assert np.array_equal(log[topic][field], arr), (topic, field)
    assert log.metadata["scenario"]["duration_s"] == "5.0"
    with pytest.raises(FileExistsError, match="--force"):
        r.to_mcap(tmp_path / "a.mcap")
    r.to_mcap(tmp_path / "a.mcap", force=True)
    with pytest.raises(OSError, match="cannot write"):
        r.to_mcap(tmp_path / "no" / "dir" / "a.mcap")
    assert sorted(os.listdir(tmp_path)) == ["a.mcap"]


def test_scenarios_errors_and_pickling(tmp_path):
    with pytest.raises(ValueError, match='unknown scenario "nope"'):
        ce150.simulate("nope")
    with pytest.raises(TypeError, match="scenario: expected"):
        ce150.simulate(42)
    with pytest.raises(ValueError, match="`duration` must be > 0"):
        ce150.simulate("nominal", duration=-1.0)
    with pytest.raises(ValueError, match='unknown scenario setting "durration"'):
        ce150.simulate("nominal", durration=1.0)
    with pytest.raises(ValueError, match=r"<string>:2:1: unknown field `bogus`"):
        ce150.Scenario.parse("duration = 1\nbogus = 2\n")
    f = tmp_path / "s.toml"
    f.write_text('base = "paper-sim"\nduration = 2.0\n[controller.elevation]\nk1 = 1.5\n')
    sc = ce150.Scenario.load(f)
    assert sc.duration == 2.0 and sc.name == "s"
    r = ce150.simulate(str(f))
    assert len(r.t) == 2000
    # Scenarios and results pickle, exactly.
    assert pickle.loads(pickle.dumps(sc)) == sc
    r2 = pickle.loads(pickle.dumps(r))
    assert np.array_equal(r2.elevation, r.elevation) and r2.metrics == r.metrics
    p = ce150.Params(mgl=0.04)
    assert pickle.loads(pickle.dumps(p)) == p


def test_simulate_releases_the_gil():
    sc = ce150.Scenario.builtin("nominal").replace(duration=600.0)
    done = threading.Event()
    ticks = 0

    def work():
        ce150.simulate(sc)
        done.set()

    th = threading.Thread(target=work)
    th.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    th.join()
    assert ticks > 20, ticks


@pytest.mark.parametrize("what", ["simulate", "sweep"])
def test_ctrl_c_returns_within_half_a_second(what):
    long = ce150.Scenario.builtin("nominal").replace(duration=1800.0, substeps=20)
    fired = []

    def interrupt():
        fired.append(time.perf_counter())
        _thread.interrupt_main()

    timer = threading.Timer(0.3, interrupt)
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        if what == "simulate":
            ce150.simulate(long)
        else:
            ce150.sweep("paper-sim", 100_000)
        time.sleep(5)  # not reached if the interrupt worked
    took = time.perf_counter() - fired[0]
    assert took < 0.5, took


def _strip(draws):
    return [(d.index, d.seed, d.relative, d.metrics, d.error) for d in draws]


def test_sweeps_give_the_same_numbers_in_process_and_through_executors():
    sc = ce150.Scenario.builtin("paper-sim").replace(duration=3.0)
    here = ce150.sweep(sc, 12, uncertainty=0.3, seed=4)
    assert len(here.draws) == 12 and not here.failures
    with ProcessPoolExecutor(2) as ex:
        pooled = ce150.sweep(sc, 12, uncertainty=0.3, seed=4, executor=ex, chunk_size=5)
    assert _strip(pooled.draws) == _strip(here.draws)
    d = here.distribution("elevation", "iae")
    assert d["median"] <= d["p95"] <= d["worst"]
    w = here.worst()
    assert w is not None and set(w.deviations()) == set(ce150.PARAMETER_NAMES)
    assert pickle.loads(pickle.dumps(here)).draws == here.draws
    with pytest.raises(ValueError, match="uncertainty"):
        ce150.sweep(sc, 3, uncertainty=2.0)
    with pytest.raises(ValueError, match="n must be at least 1"):
        ce150.sweep(sc, 0)
    with pytest.raises(ValueError, match="draw count must be in 1..=10000000"):
        ce150.sweep(sc, 10_000_001)


def test_a_sweep_through_a_dask_cluster_matches():
    distributed = pytest.importorskip("dask.distributed")
    sc = ce150.Scenario.builtin("paper-sim").replace(duration=3.0)
    here = ce150.sweep(sc, 8, seed=9)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        with distributed.Client(cluster) as client:
            remote = ce150.sweep(sc, 8, seed=9, executor=client.get_executor(), chunk_size=3)
    assert _strip(remote.draws) == _strip(here.draws)


def test_figures_are_written(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "ce150", "figures", str(tmp_path)],
        capture_output=True,
        text=True,
        check=True,
    )
    names = sorted(os.listdir(tmp_path))
    assert names == sorted(
        [
            f"{s}-{k}.png"
            for s in ("paper-sim", "rig")
            for k in ("responses", "commands", "disturbance")
        ]
        + ["paper-sim-sweep.png"]
    ), out.stdout
    for n in names:
        assert (tmp_path / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert (tmp_path / n).stat().st_size > 20_000
    bad = subprocess.run([sys.executable, "-m", "ce150"], capture_output=True, text=True)
    assert bad.returncode == 2 and "usage" in bad.stderr
