"""Plant.linearize and ce150.control against independent references: central differences of the
derivative, model.md's quoted poles, the nonlinear step's small-signal response."""

import math

import numpy as np
import pytest

import ce150

ct = pytest.importorskip("control")
from ce150 import control as cc  # noqa: E402

DEG = math.pi / 180.0


def test_jacobians_match_central_differences_of_the_derivative():
    plant = ce150.Plant(ce150.Params(c_psi=2e-3, coulomb_band=0.05))
    rng = np.random.default_rng(7)
    h = 1e-6
    for _ in range(20):
        x = np.concatenate(
            [
                [rng.uniform(-0.7, 0.7), rng.uniform(0.1, 1.0)],
                [rng.uniform(-2.0, 2.0), rng.uniform(-1.0, -0.1)],
                rng.uniform(-0.9, 0.9, 5),
            ]
        )
        u = rng.uniform(-0.9, 0.9, 2)
        a, b, c = plant.linearize(state=x, u=u)
        assert a.shape == (9, 9) and b.shape == (9, 2) and c.shape == (2, 9)
        for j in range(9):
            e = np.zeros(9)
            e[j] = h
            want = (plant.derivatives(x + e, tuple(u)) - plant.derivatives(x - e, tuple(u))) / (
                2 * h
            )
            np.testing.assert_allclose(a[:, j], want, rtol=1e-6, atol=1e-6)
        for j in range(2):
            e = np.zeros(2)
            e[j] = h
            want = (plant.derivatives(x, tuple(u + e)) - plant.derivatives(x, tuple(u - e))) / (
                2 * h
            )
            np.testing.assert_allclose(b[:, j], want, rtol=1e-6, atol=1e-6)
        np.testing.assert_array_equal(c[:, [0, 2]], np.eye(2))


def test_statespace_has_the_quoted_poles():
    up = ct.poles(cc.statespace(30 * DEG))
    assert abs(max(up.real) - 1.9) < 0.01
    down = ct.poles(cc.statespace(-30 * DEG))
    pair = [z for z in down if z.imag > 1.0]
    assert len(pair) == 1 and abs(pair[0] - (-0.21 + 2.08j)) < 0.01
    # Analytically: s² + (B_ψ/a_ψ) s − mgl sin ψ / a_ψ = 0 for the body.
    p = ce150.Params()
    s = (-p.b_psi / p.a_psi + math.sqrt((p.b_psi / p.a_psi) ** 2 + 2 * p.mgl / p.a_psi)) / 2
    assert abs(max(up.real) - s) < 1e-9
    sys = cc.statespace(0.1)
    assert sys.ninputs == 2 and sys.noutputs == 2 and sys.nstates == 9
    assert sys.input_labels == list(ce150.INPUT_NAMES)
    assert sys.output_labels == ["elevation", "azimuth"]


def test_nonlinear_system_runs_and_matches_the_linearisation_in_the_small():
    dt = 0.01
    psi0 = -20 * DEG
    x0, u0 = ce150.Plant().operating_point(psi0, 0.0)
    sys = cc.nonlinear_system(dt)
    t = np.arange(0, 3.0 + dt / 2, dt)
    # At the trim with the trim inputs it stays put.
    u = np.tile(np.array(u0)[:, None], (1, t.size))
    r = ct.input_output_response(sys, t, u, x0)
    assert np.max(np.abs(r.outputs[0] - psi0)) < 1e-9
    assert np.max(np.abs(r.outputs[1])) < 1e-9
    # A small step on u1 against the discretised linearisation (ZOH): they differ by terms of
    # second order in the step.
    du = 1e-4
    u_step = u.copy()
    u_step[0] += du
    rn = ct.input_output_response(sys, t, u_step, x0)
    lin = ct.c2d(cc.statespace(psi0), dt, "zoh")
    rl = ct.forced_response(lin, t, np.vstack([np.full(t.size, du), np.zeros(t.size)]))
    dev = rn.outputs - np.array([[psi0], [0.0]])
    scale = np.max(np.abs(rl.outputs))
    assert scale > 1e-4  # the step moved it
    assert np.max(np.abs(dev - rl.outputs)) < 0.005 * scale


def test_bad_points_are_named():
    plant = ce150.Plant()
    with pytest.raises(ValueError, match="elevation"):
        plant.linearize(60 * DEG)
    with pytest.raises(ValueError, match="azimuth"):
        plant.operating_point(0.0, math.nan)
    x, u = plant.operating_point(0.0, 0.0)
    bad = x.copy()
    bad[3] = math.inf
    with pytest.raises(ValueError, match="state: element 3"):
        plant.linearize(state=bad, u=np.array(u))
    with pytest.raises(ValueError, match="u1"):
        plant.linearize(state=x, u=np.array([1.5, 0.0]))
    with pytest.raises(ValueError, match="give both"):
        plant.linearize(state=x)
    weak = ce150.Plant(ce150.Params(a2=1e-4, b2=0.0))
    with pytest.raises(ValueError, match="u2.*cannot hold"):
        weak.linearize(0.0)
    with pytest.raises(ValueError, match="dt"):
        cc.nonlinear_system(0.5)
    with pytest.raises(TypeError, match="u"):
        plant.step(x, [0.5, 0.0], 0.01)
