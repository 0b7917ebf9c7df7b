"""Errors as ValueError with the Rust message; stops as data; hostile calls do not crash."""

import math

import numpy as np
import pytest

import asmc

BOX = dict(lower=[-0.38, -0.47], upper=[0.4, 0.11])


def plant_2d(**over):
    args = dict(
        alpha=lambda x, t: 0.05 * np.sin(t) * np.ones(2),
        beta=lambda x, t: 1.0,
        phi=lambda x: np.eye(2),
        x0=[0.1, -0.05],
        beta_lo=0.5,
        t_end=2.0,
        **BOX,
    )
    args.update(over)
    return asmc.simulate_plant(**args)


def test_nan_gain_is_a_value_error_naming_it():
    with pytest.raises(ValueError, match="eta"):
        asmc.run_formation("9", gains={"eta": math.nan})
    with pytest.raises(ValueError, match="rho"):
        asmc.run_formation("9", gains={"rho": -1.0})


def test_bad_options_are_value_errors_with_the_programs_message():
    with pytest.raises(ValueError, match="--mu does not apply to --law bf12"):
        asmc.run_formation("bf12", mu=0.5)
    with pytest.raises(ValueError, match="invalid value 'nope'"):
        asmc.run_formation("nope")
    with pytest.raises(ValueError, match="t_end"):
        asmc.run_formation("9", t_end=-1.0)
    with pytest.raises(ValueError, match="scenario-file"):
        asmc.run_formation("9", scenario_file="/nonexistent.json")
    with pytest.raises(ValueError, match="seeds"):
        asmc.table1(seeds=0)


def test_user_plant_parameter_errors():
    with pytest.raises(ValueError, match="eta"):
        plant_2d(params={"eta": math.nan})
    with pytest.raises(ValueError, match="Gamma"):
        plant_2d(params={"gamma": [[1.0, 0.0], [0.0, -1.0]]})
    with pytest.raises(ValueError, match="unknown parameter `etta`"):
        plant_2d(params={"etta": 1.0})
    with pytest.raises(ValueError, match="beta_lo"):
        plant_2d(beta_lo=0.0)
    with pytest.raises(ValueError, match="needs the box"):
        plant_2d(lower=None, upper=None)
    with pytest.raises(ValueError, match="unknown law"):
        plant_2d(law="7")
    with pytest.raises(ValueError, match="dimension of 1 to 6"):
        plant_2d(x0=np.zeros(7))
    with pytest.raises(ValueError, match=r"delta1\[0\]` = 0: must be < 0"):
        plant_2d(lower=[0.0, 0.0], upper=[0.0, 1.0])
    with pytest.raises(ValueError, match="x0"):
        plant_2d(lower=[-1.0, -1.0, -1.0], upper=[1.0, 1.0, 1.0])


def test_wrong_shapes_from_callables():
    with pytest.raises(ValueError, match=r"alpha\(x, t\) returned 3 numbers: expected 2"):
        plant_2d(alpha=lambda x, t: np.zeros(3))
    with pytest.raises(ValueError, match=r"Phi\(x\) returned 2 numbers: expected 4"):
        plant_2d(phi=lambda x: np.ones(2))
    with pytest.raises(ValueError, match=r"beta\(x, t\) returned"):
        plant_2d(beta=lambda x, t: "one")
    with pytest.raises(ValueError, match="ragged"):
        plant_2d(phi=lambda x: [[1.0, 0.0], [1.0]])


def test_a_callable_that_raises_ends_the_run_with_its_exception():
    calls = []

    def alpha(x, t):
        calls.append(t)
        if t > 0.5:
            raise ZeroDivisionError("the user's bug")
        return np.zeros(2)

    with pytest.raises(ZeroDivisionError, match="the user's bug"):
        plant_2d(alpha=alpha)
    assert max(calls) > 0.5


def test_a_callable_returning_nan_is_a_typed_stop():
    r = plant_2d(alpha=lambda x, t: np.full(2, math.nan) if t > 1.0 else np.zeros(2))
    assert r["stop_reason"] != "completed"
    assert r["stopped_at"] is not None and 1.0 <= r["stopped_at"] <= 1.2
    assert np.isfinite(r["x"]).all()  # the recorded samples are the ones before the stop


def test_verification_errors():
    with pytest.raises(ValueError, match="dim"):
        asmc.verify_random("9", dim=5, count=1)
    with pytest.raises(ValueError, match="unknown law"):
        asmc.verify_random("12", dim=2, count=1)
    with pytest.raises(ValueError, match="case"):
        asmc.verify_case({"s0": [0.0, 0.0]}, law="9")
