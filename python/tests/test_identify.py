"""identify against logs from an independent integration: model.md's equations (test_model's
``model_md_rhs``) integrated by scipy's DOP853 between the samples of a closed loop with the
actuator-aware controller, quantised and noisy; the truth is a ±30 % plant the fit never sees.
Also: the Python layer returns the CLI's numbers, and bad input is a ValueError."""

import math
import subprocess

import numpy as np
import pytest
from scipy import integrate
from test_model import model_md_rhs

import ce150

DEFAULT_FREE = [
    "mgl",
    "b_psi",
    "k_g",
    "b_phi",
    "a1",
    "b1",
    "a2",
    "b2",
    "t1",
    "t2",
    "k_r",
    "t_z",
    "t_p",
]
COUNT = 2 * math.pi / 4096
NOISE = math.radians(0.02)


def trim(p):
    u1 = (-p.b1 + math.sqrt(p.b1**2 + 4 * p.a1 * p.mgl)) / (2 * p.a1)
    u2 = (-p.b2 + math.sqrt(p.b2**2 + 4 * p.a2 * p.k_r * u1)) / (2 * p.a2)
    return u1, u2


def dop853_log(truth, seed, duration=40.0, dt=1e-2, rate=1e-3):
    """A closed-loop log at 1 kHz: the controller (on the published model) every ``dt``, the
    plant integrated by DOP853 from sample to sample with the command held."""
    rng = np.random.default_rng(seed)
    ctl = ce150.Controller("actuator-aware", dt=dt)
    u1, u2 = trim(truth)
    ctl.reset(0.0, 0.0, u1, u2)
    x = np.array([0.0, 0.0, 0.0, 0.0, u1, u1, u2, u2, u1])
    levels_e = np.radians(rng.uniform(-25, 35, size=int(duration / 2) + 1))
    levels_a = np.radians(rng.uniform(-90, 90, size=int(duration / 3) + 1))
    sub = round(dt / rate)
    n = round(duration / rate)
    out = {k: np.empty(n) for k in ("t", "u1", "u2", "psi", "phi")}

    def measure(q):
        return np.round(q / COUNT) * COUNT + NOISE * rng.standard_normal()

    k = 0
    y = (measure(x[0]), measure(x[2]))
    while k < n:
        t = k * rate
        u = ctl.step(y[0], y[1], levels_e[int(t / 2)], levels_a[int(t / 3)])
        sol = integrate.solve_ivp(
            model_md_rhs(truth, u),
            (t, t + dt),
            x,
            method="DOP853",
            t_eval=[t + rate * (i + 1) for i in range(sub)],
            rtol=1e-9,
            atol=1e-11,
        )
        for i in range(min(sub, n - k)):
            # The controller's own sample first, then the log's samples between.
            yk = y if i == 0 else (measure(sol.y[0, i - 1]), measure(sol.y[2, i - 1]))
            out["t"][k], out["u1"][k], out["u2"][k] = k * rate, u[0], u[1]
            out["psi"][k], out["phi"][k] = yk
            k += 1
        x = sol.y[:, -1]
        y = (measure(x[0]), measure(x[2]))
    assert np.all(np.abs(out["psi"]) < math.radians(44)), "the scipy plant has no stops"
    return out


def plant(seed):
    rng = np.random.default_rng(seed)
    p = ce150.Params()
    return ce150.Params(**{n: getattr(p, n) * (1 + rng.uniform(-0.3, 0.3)) for n in DEFAULT_FREE})


@pytest.fixture(scope="module")
def fitted():
    truth = plant(3)
    log = dop853_log(truth, 4)
    val = dop853_log(truth, 5, duration=20.0)
    return truth, log, val, ce150.identify([log], validate=[val])


def test_a_dop853_log_gives_every_determined_parameter_within_two_percent(fitted):
    truth, _, _, r = fitted
    assert r.free == DEFAULT_FREE
    inside = 0
    for name in r.free:
        want = getattr(truth, name)
        rel = (getattr(r.params, name) - want) / want
        lo, hi = r.interval[name]
        inside += lo <= want <= hi
        bound = 0.05 if name in ("t_z", "t_p") else 0.02
        if r.determined[name]:
            assert abs(rel) <= bound, (name, rel, r.report())
        else:
            assert any(w.startswith(name) for w in r.warnings), r.warnings
    assert sum(r.determined.values()) >= 10, r.report()
    assert inside >= 10, r.report()
    (fit,) = r.validation.values()
    assert min(fit) >= 98.0, fit
    assert r.correlation.shape == (13, 13)
    assert np.allclose(np.diag(r.correlation), 1.0)


def test_the_python_result_is_the_clis(fitted, cli, tmp_path):
    _, log, _, r = fitted
    path = tmp_path / "log.csv"
    cols = ("t", "u1", "u2", "psi", "phi")
    np.savetxt(
        path,
        np.column_stack([log[c] for c in cols]),
        delimiter=",",
        header=",".join(cols),
        comments="",
        fmt="%.17g",
    )
    out = tmp_path / "p.toml"
    done = subprocess.run(
        [cli, "identify", str(path), "--out", str(out)], capture_output=True, text=True, check=True
    )
    from_file = ce150.identify([str(path)])
    assert from_file.report() == done.stdout.rsplit("parameters: ", 1)[0]
    assert from_file.params == r.params
    # The parameter file is what a scenario loads as the controller's model.
    sc = tmp_path / "s.toml"
    sc.write_text(f'base = "nominal"\n[controller]\nmodel = "{out.name}"\n')
    ce150.Scenario.resolve(str(sc))


def test_plot_and_simulate(fitted):
    pytest.importorskip("matplotlib")
    import ce150.plot

    _, log, val, r = fitted
    sim = r.simulate(val)
    assert np.isnan(sim["elevation"][:5000]).all()
    resid = sim["elevation_measured"][5000:] - sim["elevation"][5000:]
    assert np.sqrt(np.mean(resid**2)) < 2 * NOISE + COUNT
    fig = ce150.plot.identification(r, val)
    assert len(fig.axes) == 4


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda d: d["u1"].__setitem__(50, np.nan), "log 0: u1: element 50 is NaN"),
        (lambda d: d["t"].__setitem__(60, 0.0), "row 61: time does not increase"),
        (lambda d: d["u2"].__setitem__(70, 2.0), "row 71: u2 = 2 is outside"),
        (lambda d: d.pop("phi"), 'missing array "phi"'),
    ],
)
def test_bad_logs_are_value_errors_naming_the_row(change, message):
    n = 7000
    t = np.arange(n) * 1e-3
    d = {"t": t, "u1": 0.55 + 0.05 * np.sin(7 * t), "u2": 0.2 + 0 * t, "psi": 0 * t, "phi": 0 * t}
    change(d)
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        ce150.identify([d])


def test_unknown_parameters_are_value_errors():
    with pytest.raises(ValueError, match='unknown parameter "mass"'):
        ce150.identify([{"t": np.zeros(3)}], fix=["mass"])
