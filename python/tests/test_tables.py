"""The lists of channels, metrics, gains and parameters are defined once, in Rust; the Python
surface and the stubs must agree with them (the stubs are checked here, not copied by hand)."""

import ast
import math
from pathlib import Path

import numpy as np
import pytest

import ce150
from ce150 import _native


def _stub_module() -> ast.Module:
    return ast.parse((Path(ce150.__file__).parent / "_native.pyi").read_text())


def test_the_stubs_export_exactly_what_the_native_module_has():
    tree = _stub_module()
    exported = next(
        ast.literal_eval(n.value)
        for n in tree.body
        if isinstance(n, ast.Assign) and getattr(n.targets[0], "id", "") == "__all__"
    )
    public = {n for n in dir(_native) if not n.startswith("_")} | {"__version__"}
    assert set(exported) == public


def test_simulate_returns_every_channel_with_its_dtype_and_no_other():
    r = ce150.simulate("nominal", duration=0.5)
    assert list(r.arrays) == [c[0] for c in _native.CHANNELS]
    for name, (_unit, topic, kind, description) in ce150.CHANNELS.items():
        a = r.arrays[name]
        assert a.dtype == np.dtype(kind), name
        assert a.shape == (500,), name
        assert description and (topic is None) == (name == "t"), name
    # Every axis-specific channel is spelled with the axis vocabulary, never psi/phi.
    for name in ce150.CHANNELS:
        assert not name.startswith(("psi", "phi")), name
    assert ce150.AXES == ["elevation", "azimuth"]
    assert set(r.metrics) == set(ce150.AXES)
    for axis in ce150.AXES:
        assert list(r.metrics[axis]) == ce150.METRIC_NAMES
    assert ce150.METRIC_NAMES == [m[0] for m in _native.METRICS]


def test_every_gain_of_the_table_is_accepted_by_its_law_and_rejected_by_the_other():
    assert ce150.GAIN_NAMES == [g[0] for g in _native.GAINS]
    for name, _unit, law, _description in _native.GAINS:
        value = {"alpha": 0.75, "boundary_layer": 0.5}.get(name, 1.0)
        # The ESO's rate is a gain only of an axis that runs the ESO.
        smc = "robust" if name == "eso_rate_bandwidth" else "actuator-aware"
        pid = "pid"
        for preset, has in [(smc, law in (None, "DOB-SMC")), (pid, law in (None, "PID"))]:
            for key in [name, f"elevation_{name}", f"azimuth_{name}"]:
                if has:
                    ce150.Controller(preset, **{key: value})
                else:
                    with pytest.raises(ValueError, match=f"`{name}` is not a gain of the"):
                        ce150.Controller(preset, **{key: value})


def test_params_have_every_field_of_the_table_as_an_attribute():
    p = ce150.Params()
    names = ce150.Params.names()
    assert list(p.to_dict()) == names
    assert names[: len(ce150.PARAMETER_NAMES)] == ce150.PARAMETER_NAMES
    for n in names:
        assert getattr(p, n) == p.to_dict()[n]
    assert math.isclose(p.mgl, 0.0383)
    with pytest.raises(AttributeError, match="no attribute"):
        p.mass  # noqa: B018
