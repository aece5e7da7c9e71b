"""Hostile inputs in a child interpreter: every call raises a Python exception or returns,
none crashes the process (segfault, abort, Rust panic across the boundary)."""

import subprocess
import sys
import textwrap

CHILD = textwrap.dedent(
    r'''
    import math, pickle, sys, tempfile, os
    import numpy as np
    import ce150

    nan, inf = float("nan"), float("inf")
    tmp = tempfile.mkdtemp()
    garbage = os.path.join(tmp, "garbage.mcap")
    open(garbage, "wb").write(b"\x89MCAP0\r\n" + os.urandom(4000))
    r = ce150.simulate("nominal", duration=0.5)
    cases = [
        lambda: ce150.Params(a_psi=nan),
        lambda: ce150.Params(t1=-0.0),
        lambda: ce150.Params(**{f"x{i}": 1.0 for i in range(1000)}),
        lambda: ce150.Params(mgl=10**400),
        lambda: ce150.Plant(state=np.full(9, nan)),
        lambda: ce150.Plant(state=np.zeros((3, 3))),
        lambda: ce150.Plant(state=np.zeros(9, dtype=object)),
        lambda: ce150.Plant().run(np.zeros((0, 2)), 1e-3),
        lambda: ce150.Plant().run(np.zeros((10, 4))[:, ::2], 1e-3),
        lambda: ce150.Plant().run(np.asfortranarray(np.zeros((5, 2))), 1e-3),
        lambda: ce150.Plant().run(np.zeros((5, 2))[::-1], 1e-3),
        lambda: ce150.Plant().run(np.full((5, 2), 1e300), 1e-3),
        lambda: ce150.Plant().run(np.zeros((5, 2)), nan),
        lambda: ce150.Plant().run(np.zeros((5, 2)), 1e-3, disturbance=np.full((5, 2), inf)),
        lambda: ce150.Plant().run("u", 1e-3),
        lambda: ce150.Plant().run(None, None),
        lambda: ce150.Plant().trim(psi=nan),
        lambda: ce150.Plant().derivatives(np.zeros(9), (nan, inf), (1e308, -1e308)),
        lambda: ce150.DisturbanceObserver(nan, 1.0, 1e-3),
        lambda: ce150.DisturbanceObserver(1e12, 1e12, 1e-3),
        lambda: ce150.DisturbanceObserver(1.0, 1.0, 0.0).step(0.0, 0.0),
        lambda: [ce150.DisturbanceObserver(1.0, 1.0, 1e-3).step(q, q) for q in (nan, inf, -inf, 1e308)],
        lambda: ce150.Controller("paper", dt=inf),
        lambda: ce150.Controller("paper", **{"psi_k": nan}),
        lambda: ce150.Controller("\x00" * 10000),
        lambda: [ce150.Controller("actuator-aware").step(v, -v, v, v) for v in (nan, inf, -inf, 1e308, -0.0)],
        lambda: ce150.Scenario.parse("\x00\xff" * 100),
        lambda: ce150.Scenario.parse("a = " + "[" * 10000),
        lambda: ce150.Scenario.parse("duration = 1e308\n"),
        lambda: ce150.Scenario.parse("duration = 1\ndt = 1e-300\n"),
        lambda: ce150.Scenario.from_json("{" * 5000),
        lambda: ce150.Scenario.from_json('{"name": 1}'),
        lambda: ce150.Scenario.load(tmp),
        lambda: ce150.Scenario.load("/nonexistent/x.toml"),
        lambda: ce150.Scenario.builtin("nominal").replace(substeps=-1),
        lambda: ce150.Scenario.builtin("nominal").replace(substeps=2**70),
        lambda: ce150.Scenario.builtin("nominal").replace(plant_seed=-5),
        lambda: ce150.Scenario.builtin("nominal").replace(gains=[1, 2]),
        lambda: ce150.simulate("nominal", duration=1e12),
        lambda: ce150.simulate("nominal", uncertainty=0.95),
        lambda: ce150.simulate(b"nominal"),
        lambda: ce150.sweep("nominal", 2**62),
        lambda: ce150.sweep("nominal", -3),
        lambda: ce150.sweep("nominal", 2, uncertainty=nan),
        lambda: ce150.read_mcap(garbage),
        lambda: ce150.read_mcap(tmp),
        lambda: r.to_mcap(os.path.join(tmp, "\x00bad")),
        lambda: ce150._native.write_mcap(r.scenario, {}, os.path.join(tmp, "a.mcap")),
        lambda: ce150._native.write_mcap(r.scenario, {**r.arrays, "psi": r.psi[:10]}, os.path.join(tmp, "b.mcap")),
        lambda: ce150._native.write_mcap(r.scenario, {**r.arrays, "psi": r.psi.astype(np.float32)}, os.path.join(tmp, "c.mcap")),
        lambda: ce150._native.sweep_range(r.scenario, 5, 2),
        lambda: pickle.loads(pickle.dumps(r.scenario)[:-5]),
        lambda: ce150.Params._from_items([("a_psi", nan)]),
    ]
    raised = 0
    for i, f in enumerate(cases):
        try:
            f()
        except (Exception, KeyboardInterrupt) as e:
            if isinstance(e, KeyboardInterrupt):
                raise
            raised += 1
    print(f"cases={len(cases)} raised={raised}")
    '''
)


def test_no_hostile_input_crashes_the_interpreter():
    p = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    assert "panicked" not in p.stderr, p.stderr[-2000:]
    n, raised = (int(x.split("=")[1]) for x in p.stdout.split())
    assert n >= 50
    # Nearly all are rejected; a few (NaN measurements, empty inputs) are legal and return.
    assert raised >= n - 12, p.stdout
