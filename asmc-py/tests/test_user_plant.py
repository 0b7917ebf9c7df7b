"""The user's own plant from Python callables, dimension 1 to 6, under laws (9), (19), (21)."""

import time

import numpy as np
import pytest

import asmc


def box(n):
    return -0.4 * np.ones(n), 0.3 * np.ones(n)


# Gains stronger than the paper's formation gains (which adapt slowly for this plant).
GAINS = {
    "9": {"eta": 1.0, "rho": 20.0, "kbar0": 0.5, "omega": 1.0, "gamma": 1.0},
    "21": {"varrho": 0.5, "omega": 1.0},
}


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 6])
@pytest.mark.parametrize("law", ["9", "21"])
def test_constrained_laws_keep_the_state_in_the_box_and_converge(n, law):
    lo, hi = box(n)
    rot = np.eye(n) + 0.1 * np.triu(np.ones((n, n)), 1)
    r = asmc.simulate_plant(
        alpha=lambda x, t: 0.1 * np.sin(t + np.arange(len(x))) + 0.2 * x,
        beta=lambda x, t: 0.8 + 0.2 * np.cos(t),
        phi=lambda x: rot,
        x0=0.2 * np.ones(n),
        beta_lo=0.6,
        alpha0=lambda x: 0.2 * np.linalg.norm(x),
        law=law,
        params=GAINS[law],
        lower=lo,
        upper=hi,
        t_end=15.0,
        fs=50.0,
    )
    assert r["stop_reason"] == "completed", r["stop_detail"]
    assert r["dim"] == n and r["x"].shape == (15 * 50 + 1, n)
    assert ((r["x"] > lo) & (r["x"] < hi)).all()
    # Into a band around 0 (the perturbation keeps it from 0) for the last 3 s.
    assert np.abs(r["x"][-150:]).max() < 0.15 * np.abs(r["x"][0]).max()
    assert r["callbacks"] > 0


def test_law19_runs_unconstrained_and_the_box_is_only_monitored():
    r = asmc.simulate_plant(
        alpha=lambda x, t: np.array([0.3]),
        beta=lambda x, t: 1.0,
        phi=lambda x: [[1.0]],
        x0=[0.1],
        beta_lo=0.5,
        law="19",
        params=GAINS["9"],
        lower=[-0.2],
        upper=[0.2],
        t_end=15.0,
    )
    assert r["stop_reason"] == "completed"
    assert np.abs(r["x"][-90:]).max() < 1e-3


def test_gains_by_name_change_the_run_and_runs_are_deterministic():
    args = dict(alpha=lambda x, t: 0.1 * np.sin(t) * np.ones(2), beta=lambda x, t: 1.0,
                phi=lambda x: np.eye(2), x0=[0.1, -0.05], beta_lo=0.5,
                lower=[-0.38, -0.47], upper=[0.4, 0.11], t_end=5.0)
    a = asmc.simulate_plant(**args)
    b = asmc.simulate_plant(**args)
    np.testing.assert_array_equal(a["x"], b["x"])
    c = asmc.simulate_plant(**args, params={"omega": [0.5, 0.3], "gamma": 0.01, "mu": 0.75})
    assert not np.array_equal(a["x"], c["x"])


def test_cost_per_callback_is_measured():
    """Prints the Python-side cost per callback (README, "Using asmc from Python")."""
    args = dict(alpha=lambda x, t: np.zeros(2), beta=lambda x, t: 1.0, phi=lambda x: np.eye(2),
                x0=[0.1, -0.05], beta_lo=0.5, lower=[-0.38, -0.47], upper=[0.4, 0.11], t_end=20.0)
    started = time.perf_counter()
    r = asmc.simulate_plant(**args)
    wall = time.perf_counter() - started
    per_call = wall / r["callbacks"]
    print(f"\n{r['callbacks']} callbacks in {wall * 1e3:.1f} ms: {per_call * 1e6:.2f} us per callback")
    assert per_call < 1e-3
