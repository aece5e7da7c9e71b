"""ce150.loops against independent references: the identified controllers' poles against
their configurations, the sampled loop against a continuous-time PID written from its gains,
and the preset PID's documented stable range."""

import math

import numpy as np
import pytest

pytest.importorskip("control")
import control as ct  # noqa: E402

import ce150  # noqa: E402
from ce150 import loops  # noqa: E402

DEG = math.pi / 180.0
DT = 1e-3


def poles(real):
    a = real[0]
    return np.sort_complex(np.log(np.linalg.eigvals(a).astype(complex)) / DT)


def test_identified_controllers_have_the_configured_poles():
    # PID: an integrator and the derivative filter 1/(T_d s + 1), T_d = 10 ms / 20 ms.
    el = poles(loops.identify("pid", 0.0, 0))
    np.testing.assert_allclose(el, [-100.0, 0.0], atol=1e-3)
    az = poles(loops.identify("pid", 0.0, 1))
    np.testing.assert_allclose(az, [-50.0, 0.0], atol=1e-3)
    # dob (α = 1): acc = (q̈_des − Q s² q)/(1 − Q), Q = l1/(s² + l2 s + l1), so the poles of
    # 1 − Q's inverse, 0 and −l2 = −1.7, the velocity filter's −1/5 ms, and the sampled
    # differentiator's fast pole.
    # Sampled, the observer's −l2 moves by a fraction of a percent.
    d = poles(loops.identify("dob", 0.3, 0))
    assert len(d) == 3, d
    for want in (0.0, -1.7, -200.0):
        assert np.min(np.abs(d - want)) < 1e-2 * max(1.0, abs(want)), (want, d)


def test_sampled_loop_matches_a_continuous_pid_written_from_its_gains():
    psi = -20 * DEG
    a, b, c = ce150.Plant().linearize(psi)
    el = [0, 1, 4, 5]  # elevation, its rate, the main motor's two lags
    g = ct.ss(a[np.ix_(el, el)], b[el, :1], c[:1, el], 0)
    kp, ki, kd, td = 0.1, 0.01, 0.1, 0.01  # the `pid` preset's elevation gains
    s = ct.tf("s")
    pid = kp + ki / s + kd * s / (td * s + 1)
    want = ct.poles(ct.feedback(pid * g, 1))
    ctrl = (loops.identify("pid", psi, 0), loops.identify("pid", psi, 1))
    got = loops.closed_loop_poles(psi, ctrl, DT, coupled=False)
    # Every slow continuous pole (|s| < 20 s⁻¹) has a sampled counterpart within 1 %.
    for p in want[np.abs(want) < 20]:
        assert np.min(np.abs(got - p)) < 0.01 * max(1.0, abs(p)), (p, got)


def test_the_preset_pid_holds_minus_45_to_plus_15_degrees_and_not_20():
    # docs/results.md: stable on [−45°, +15°] for the elevation alone, unstable at +20°.
    pts = loops.analyse("pid", [e * DEG for e in (-45, -30, 0, 15, 20)], coupled=False)
    worst = [p.worst for p in pts]
    assert all(w < 0 for w in worst[:4]), worst
    assert worst[4] > 0.05, worst
    # Stable but barely: the margins at u1 are small and positive.
    assert 0 < pts[0].phase_margin < 10 and pts[0].gain_margin > 0


def test_lqi_design_solves_the_riccati_equation_and_places_its_poles():
    import scipy.linalg

    from ce150 import lqi

    d = lqi.design(30 * DEG)
    # The gain from an independent solver of the same Riccati equation.
    p = scipy.linalg.solve_continuous_are(d.a, d.b, lqi.DEFAULT_Q, lqi.DEFAULT_R)
    k = np.linalg.solve(lqi.DEFAULT_R, d.b.T @ p)
    np.testing.assert_allclose(d.gain, k, rtol=1e-6)
    # The designed poles against those of the loop closed with the independent gain.
    closed = np.linalg.eigvals(d.a - d.b @ k)
    np.testing.assert_allclose(np.sort_complex(closed), np.sort_complex(d.poles), rtol=1e-8)
    assert np.max(closed.real) < 0  # stabilises the +1.9 s⁻¹ pole at +30°
    with pytest.raises(ValueError, match="r: must be positive definite"):
        lqi.design(0.0, r=np.diag([1.0, 0.0]))
    with pytest.raises(ValueError, match="q: must be positive semidefinite"):
        lqi.design(0.0, q=-np.eye(11))
    with pytest.raises(ValueError, match="q: expected shape"):
        lqi.design(0.0, q=np.eye(3))


def test_the_predicted_dob_instability_is_the_nonlinear_simulations_growth():
    # A 0.001° reference step from the hover, simulated by the Rust simulator on the nonlinear
    # plant: the error's envelope grows at the rate of the loop's unstable pole.
    sc = ce150.Scenario.parse(
        """
        name = "tiny-step"
        description = "a 0.001° elevation step from the hover"
        duration = 22.0
        [initial]
        state = "trimmed"
        elevation_deg = 0.0
        azimuth_deg = 0.0
        [reference]
        elevation = [{ at = 0.0, hold_deg = 0.001 }]
        azimuth = [{ at = 0.0, hold_deg = 0.0 }]
        """
    )
    r = ce150.simulate(sc, preset="dob")
    e = np.abs(r.elevation - 0.001 * DEG)
    # The growth rate: a line through the logarithms of the error's local maxima from 6 s on.
    k = np.nonzero((e[1:-1] > e[:-2]) & (e[1:-1] >= e[2:]) & (r.t[1:-1] > 6.0))[0] + 1
    growth = np.polyfit(r.t[k], np.log(e[k]), 1)[0]
    (point,) = loops.analyse("dob", [0.0])
    assert point.worst > 0.3
    assert abs(growth - point.worst) < 0.05 * point.worst, (growth, point.worst)
    assert e.max() < 1 * DEG  # still small: the linear regime
