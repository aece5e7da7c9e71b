"""Hostile inputs.

Each rejected case runs in one child interpreter, so a segfault, an abort or a Rust panic across
the boundary fails the test run instead of ending it, and must raise the exception type listed
beside it: ``TypeError`` for a wrong type, ``ValueError`` for a bad value, an ``OSError`` subclass
for a file the OS cannot give. Inputs that look hostile but are legal are checked in process for a
sensible result.
"""

import json
import pickle
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import ce150

# Run in the child before the cases, with `tmp` a fresh directory.
SETUP = textwrap.dedent(
    r"""
    import os, pickle, random
    import numpy as np
    import ce150

    nan, inf = float("nan"), float("inf")
    garbage = os.path.join(tmp, "garbage.mcap")
    with open(garbage, "wb") as f:
        f.write(b"\x89MCAP0\r\n" + random.Random(0).randbytes(4000))
    not_mcap = os.path.join(tmp, "not.mcap")
    with open(not_mcap, "wb") as f:
        f.write(b"not an MCAP log\n")
    r = ce150.simulate("nominal", duration=0.5)
    # Any float64 signal of the run: the names are not what these cases are about.
    signal = next(k for k, v in r.arrays.items() if k != "t" and v.dtype == np.float64)
    """
)

# Evaluates each expression of the JSON list on stdin and prints one JSON line per case as it
# goes, so a crash shows which case it was.
CHILD = textwrap.dedent(
    r"""
    import json, sys
    ns = {"tmp": sys.argv[2]}
    exec(sys.argv[1], ns)
    for expr in json.load(sys.stdin):
        try:
            value = eval(expr, ns)
        except BaseException as e:
            mro = [f"{t.__module__}.{t.__qualname__}" for t in type(e).__mro__]
            out = {"raised": mro, "message": str(e)[:300]}
        else:
            out = {"returned": repr(value)[:300]}
        print(json.dumps({"expr": expr, **out}), flush=True)
    """
)


REJECTED = [
    # Params
    pytest.param("ce150.Params(mgl=nan)", ValueError, id="params-nan"),
    pytest.param("ce150.Params(t1=-0.0)", ValueError, id="params-negative-zero-time-constant"),
    pytest.param(
        'ce150.Params(**{f"x{i}": 1.0 for i in range(1000)})', ValueError, id="params-unknown-names"
    ),
    pytest.param(
        "ce150.Params(mgl=10**400)",
        ValueError,
        id="params-int-beyond-float",
    ),
    pytest.param('ce150.Params(mgl="0.04")', TypeError, id="params-str"),
    pytest.param('ce150.Params._from_items([("mgl", nan)])', ValueError, id="params-unpickle-nan"),
    # Plant
    pytest.param("ce150.Plant(state=np.full(9, nan))", ValueError, id="plant-state-nan"),
    pytest.param("ce150.Plant(state=np.zeros((3, 3)))", ValueError, id="plant-state-shape"),
    pytest.param("ce150.Plant(state=np.zeros(9, dtype=object))", TypeError, id="plant-state-dtype"),
    pytest.param("ce150.Plant().run(np.full((5, 2), nan), 1e-3)", ValueError, id="run-u-nan"),
    pytest.param("ce150.Plant().run(np.full((5, 2), -inf), 1e-3)", ValueError, id="run-u-inf"),
    pytest.param("ce150.Plant().run(np.zeros((5, 3)), 1e-3)", ValueError, id="run-u-shape"),
    pytest.param("ce150.Plant().run(np.zeros(5), 1e-3)", ValueError, id="run-u-1d"),
    pytest.param(
        "ce150.Plant().run(np.zeros((5, 2), dtype=np.float32), 1e-3)", TypeError, id="run-u-float32"
    ),
    pytest.param("ce150.Plant().run(np.zeros((5, 2)), nan)", ValueError, id="run-dt-nan"),
    pytest.param("ce150.Plant().run(np.zeros((5, 2)), 0.0)", ValueError, id="run-dt-zero"),
    pytest.param(
        "ce150.Plant().run(np.zeros((5, 2)), 1e-3, disturbance=np.full((5, 2), inf))",
        ValueError,
        id="run-disturbance-inf",
    ),
    pytest.param(
        "ce150.Plant().run(np.zeros((5, 2)), 1e-3, disturbance=np.zeros((4, 2)))",
        ValueError,
        id="run-disturbance-rows",
    ),
    pytest.param('ce150.Plant().run("u", 1e-3)', TypeError, id="run-u-str"),
    pytest.param("ce150.Plant().run(None, None)", TypeError, id="run-none"),
    pytest.param("ce150.Plant().trim(nan)", ValueError, id="trim-nan"),
    pytest.param(
        "ce150.Plant().derivatives(np.full(9, nan), (0.0, 0.0))",
        ValueError,
        id="derivatives-state-nan",
    ),
    pytest.param(
        "ce150.Plant().derivatives(np.zeros(9), (nan, inf), (1e308, -1e308))",
        ValueError,
        id="derivatives-u-nonfinite",
    ),
    pytest.param(
        "ce150.Plant().derivatives(np.zeros(9), (0.0, 0.0), (inf, 0.0))",
        ValueError,
        id="derivatives-d-nonfinite",
    ),
    # DisturbanceObserver
    pytest.param("ce150.DisturbanceObserver(nan, 1.0, 1e-3)", ValueError, id="observer-l1-nan"),
    pytest.param("ce150.DisturbanceObserver(1e12, 1e12, 1e-3)", ValueError, id="observer-too-fast"),
    pytest.param("ce150.DisturbanceObserver(1.0, 1.0, 0.0)", ValueError, id="observer-dt-zero"),
    pytest.param(
        "ce150.DisturbanceObserver(1.0, 1.0, 1e-3).reset(nan)", ValueError, id="observer-reset-nan"
    ),
    *(
        pytest.param(
            f"ce150.DisturbanceObserver(1.0, 1.0, 1e-3).step({q}, {a})",
            ValueError,
            id=f"observer-step-{name}",
        )
        for name, q, a in (
            ("q-nan", "nan", "0.0"),
            ("q-inf", "inf", "0.0"),
            ("u-inf", "0.0", "-inf"),
        )
    ),
    # Controller
    pytest.param('ce150.Controller("paper", dt=inf)', ValueError, id="controller-dt-inf"),
    pytest.param('ce150.Controller("paper", k=nan)', ValueError, id="controller-gain-nan"),
    pytest.param('ce150.Controller("paper", k="1")', TypeError, id="controller-gain-str"),
    pytest.param(
        'ce150.Controller("paper", no_such_gain=1.0)', ValueError, id="controller-gain-unknown"
    ),
    pytest.param(r'ce150.Controller("\x00" * 10000)', ValueError, id="controller-preset-nul"),
    # Scenario
    pytest.param(r'ce150.Scenario.parse("\x00\xff" * 100)', ValueError, id="parse-binary"),
    pytest.param('ce150.Scenario.parse("a = " + "[" * 10000)', ValueError, id="parse-deep"),
    pytest.param(
        r'ce150.Scenario.parse("duration = 1e308\n")', ValueError, id="parse-duration-huge"
    ),
    pytest.param(
        r'ce150.Scenario.parse("duration = 1\ndt = 1e-300\n")', ValueError, id="parse-dt-tiny"
    ),
    pytest.param('ce150.Scenario.from_json("{" * 5000)', ValueError, id="json-deep"),
    pytest.param("ce150.Scenario.from_json('{\"name\": 1}')", ValueError, id="json-name-int"),
    pytest.param(
        "ce150.Scenario.load(tmp)",
        OSError,
        id="load-directory",
    ),
    pytest.param(
        'ce150.Scenario.load(os.path.join(tmp, "missing.toml"))',
        FileNotFoundError,
        id="load-missing",
    ),
    pytest.param(
        'ce150.Scenario.builtin("nominal").replace(substeps=-1)', ValueError, id="substeps-negative"
    ),
    pytest.param(
        'ce150.Scenario.builtin("nominal").replace(substeps=2**70)', ValueError, id="substeps-huge"
    ),
    pytest.param(
        'ce150.Scenario.builtin("nominal").replace(plant_seed=-5)',
        ValueError,
        id="plant-seed-negative",
    ),
    pytest.param(
        'ce150.Scenario.builtin("nominal").replace(gains=[1, 2])', TypeError, id="gains-list"
    ),
    pytest.param(
        'ce150.Scenario.builtin("nominal").replace(gains={"no_such_gain": 1.0})',
        ValueError,
        id="gains-unknown",
    ),
    pytest.param(
        'ce150.Scenario.builtin("nominal").replace(colour=1)', ValueError, id="setting-unknown"
    ),
    # simulate, sweep
    pytest.param(
        'ce150.simulate("nominal", duration=1e12)', ValueError, id="simulate-duration-huge"
    ),
    pytest.param(
        'ce150.simulate("nominal", uncertainty=0.95)', ValueError, id="simulate-uncertainty"
    ),
    pytest.param('ce150.simulate(b"nominal")', TypeError, id="simulate-bytes"),
    pytest.param('ce150.simulate("no-such-scenario")', ValueError, id="simulate-unknown-name"),
    pytest.param('ce150.sweep("nominal", 2**62)', ValueError, id="sweep-n-huge"),
    pytest.param(
        'ce150.sweep("nominal", -3)',
        ValueError,
        id="sweep-n-negative",
    ),
    pytest.param('ce150.sweep("nominal", 2.0)', TypeError, id="sweep-n-float"),
    pytest.param(
        'ce150.sweep("nominal", 2, uncertainty=nan)', ValueError, id="sweep-uncertainty-nan"
    ),
    pytest.param(
        "ce150._native.sweep_range(r.scenario, 5, 2)", ValueError, id="sweep-range-reversed"
    ),
    # MCAP
    pytest.param("ce150.read_mcap(garbage)", ValueError, id="read-mcap-garbage"),
    pytest.param("ce150.read_mcap(not_mcap)", ValueError, id="read-mcap-not-mcap"),
    pytest.param("ce150.read_mcap(tmp)", IsADirectoryError, id="read-mcap-directory"),
    pytest.param(
        r'r.to_mcap(os.path.join(tmp, "\x00bad"))',
        ValueError,
        id="to-mcap-nul-in-path",
    ),
    pytest.param(
        'ce150._native.write_mcap(r.scenario, {}, os.path.join(tmp, "a.mcap"))',
        ValueError,
        id="write-mcap-empty",
    ),
    pytest.param(
        "ce150._native.write_mcap("
        'r.scenario, {**r.arrays, signal: r.arrays[signal][:10]}, os.path.join(tmp, "b.mcap"))',
        ValueError,
        id="write-mcap-lengths",
    ),
    pytest.param(
        "ce150._native.write_mcap(r.scenario, "
        '{**r.arrays, signal: r.arrays[signal].astype(np.float32)}, os.path.join(tmp, "c.mcap"))',
        TypeError,
        id="write-mcap-float32",
    ),
    pytest.param(
        "pickle.loads(pickle.dumps(r.scenario)[:-5])",
        pickle.UnpicklingError,
        id="unpickle-truncated",
    ),
]


@pytest.fixture(scope="module")
def child(tmp_path_factory: pytest.TempPathFactory):
    """Runs every case once in a child interpreter: its exit status, stderr and outcomes."""
    exprs = [p.values[0] for p in REJECTED]
    tmp = tmp_path_factory.mktemp("hostile")
    p = subprocess.run(
        [sys.executable, "-c", CHILD, SETUP, str(tmp)],
        input=json.dumps(exprs),
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    outcomes = {}
    for line in p.stdout.splitlines():
        o = json.loads(line)
        outcomes[o["expr"]] = o
    return p.returncode, p.stderr, outcomes


def test_no_hostile_input_crashes_the_interpreter(child) -> None:
    returncode, stderr, outcomes = child
    assert returncode == 0, stderr[-2000:]
    assert "panicked" not in stderr, stderr[-2000:]
    assert len(outcomes) == len(REJECTED)


@pytest.mark.parametrize(("expr", "expected"), REJECTED)
def test_rejected_with_the_right_exception(child, expr: str, expected: type) -> None:
    _, stderr, outcomes = child
    if expr not in outcomes:
        pytest.fail(f"the child interpreter died before this case: {stderr[-2000:]}")
    o = outcomes[expr]
    assert "raised" in o, f"returned {o['returned']} instead of raising {expected.__name__}"
    name = f"{expected.__module__}.{expected.__qualname__}"
    assert name in o["raised"], f"raised {o['raised'][0]}: {o['message']}"


# Legal inputs that look hostile: each gives a result that can be checked.


def test_run_with_no_commands_returns_the_initial_state() -> None:
    p = ce150.Plant()
    x = p.run(np.zeros((0, 2)), 1e-3)
    assert x.shape == (1, 9)
    assert np.array_equal(x[0], ce150.Plant().state)


@pytest.mark.parametrize(
    "view",
    [
        lambda u: np.repeat(u, 2, axis=1)[:, ::2],
        np.asfortranarray,
        lambda u: np.ascontiguousarray(u[::-1])[::-1],
    ],
    ids=["strided", "fortran", "negative-stride"],
)
def test_run_reads_non_contiguous_commands_as_their_values(view) -> None:
    u = np.random.default_rng(0).uniform(-1.0, 1.0, (50, 2))
    v = view(u)
    assert np.array_equal(v, u)
    expected = ce150.Plant().run(u, 1e-3)
    assert np.array_equal(ce150.Plant().run(v, 1e-3), expected)
    # The commands move the plant: equality above is not two rest trajectories.
    assert not np.array_equal(expected, ce150.Plant().run(np.zeros_like(u), 1e-3))


def test_commands_past_the_limit_saturate() -> None:
    u_max = ce150.Params().u_max
    sign = np.sign(np.random.default_rng(1).uniform(-1.0, 1.0, (200, 2)))
    huge = ce150.Plant().run(1e300 * sign, 1e-3)
    assert np.isfinite(huge).all()
    assert np.array_equal(huge, ce150.Plant().run(u_max * sign, 1e-3))
    assert not np.array_equal(huge, ce150.Plant().run(0.5 * u_max * sign, 1e-3))


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), float("-inf"), 1e308])
@pytest.mark.parametrize("axis", [0, 1])
def test_a_bad_measurement_is_bridged_on_the_model(bad: float, axis: int) -> None:
    """The core's fault policy (docs/fault-policy.md): a bad reading is replaced by the model's
    prediction, ``fault`` is set, and the commands go on as if the reading had been the one a
    controller that saw the same good readings computes; the next good sample steps as usual."""
    u_max = ce150.Params().u_max
    c, d = ce150.Controller("actuator-aware"), ce150.Controller("actuator-aware")
    good = c.step(0.1, 0.05, 0.3, 0.2)
    assert d.step(0.1, 0.05, 0.3, 0.2) == good
    assert good != (0.0, 0.0) and not c.fault
    q = [0.1, 0.05]
    q[axis] = bad
    bridged = c.step(q[0], q[1], 0.3, 0.2)
    assert c.fault
    clean = d.step(0.1, 0.05, 0.3, 0.2)
    assert all(abs(a - b) < 1e-3 for a, b in zip(bridged, clean)), (bridged, clean)
    after = c.step(0.1, 0.05, 0.3, 0.2)
    assert not c.fault
    assert all(np.isfinite(after)) and all(abs(v) <= u_max for v in after)


def test_negative_zero_is_zero() -> None:
    a, b = ce150.Controller("actuator-aware"), ce150.Controller("actuator-aware")
    # Started where it then reads (a reading 0.05 rad from the start is a jump the fault
    # policy rejects, docs/fault-policy.md): -0.0 is 0.0, no fault.
    a.reset(0.1, 0.0, 0.3, 0.1)
    b.reset(0.1, 0.0, 0.3, 0.1)
    assert a.step(0.1, -0.0, 0.1, -0.0) == b.step(0.1, 0.0, 0.1, 0.0)
    assert not a.fault and not b.fault


def _held(reference: "tuple[float, float]") -> "tuple[float, float]":
    c = ce150.Controller("actuator-aware")
    c.reset(0.1, 0.05, 0.3, 0.1)
    c.step(0.1, 0.05, 0.1, 0.05)  # the smoothed reference now sits at (0.1, 0.05)
    u = c.step(0.1, 0.05, *reference)
    assert not c.fault
    return u


def test_a_non_finite_reference_holds_the_smoothed_one() -> None:
    nan, inf = float("nan"), float("inf")
    assert _held((nan, -inf)) == _held((0.1, 0.05))
    assert _held((nan, -inf)) != _held((0.0, 0.0))


def test_a_reference_past_the_range_is_clamped() -> None:
    a = ce150.Controller("actuator-aware").step(0.0, 0.0, 1e308, -1e308)
    b = ce150.Controller("actuator-aware").step(0.0, 0.0, 10.0, -10.0)
    c = ce150.Controller("actuator-aware").step(0.0, 0.0, 0.1, -0.1)
    assert a == b != c
