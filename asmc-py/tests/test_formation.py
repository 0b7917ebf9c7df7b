"""The programs' work as functions: the same results, bit for bit, as the Rust programs."""

import csv
import io
import json

import numpy as np
import pytest

import asmc

CONFIGS = [
    dict(law="9", scenario="varying", seed=3),
    dict(law="21", scenario="constant", mu=0.75, seed=2, actuator="gain"),
    dict(law="19", scenario="varying", seed=1, noise=False, limits=(0.3, 0.6)),
    dict(law="ptpb13", scenario="varying", seed=4, actuator="lag+beta"),
    dict(law="9", scenario="constant", seed=5, gains={"eta": 0.05, "rho": 250.0}, t_end=30.0),
]


def argv(cfg):
    return asmc._formation_argv(
        cfg.get("law", "9"), cfg.get("scenario"), cfg.get("mu"), cfg.get("seed", 1), cfg.get("noise"),
        cfg.get("actuator"), cfg.get("gains"), None, None, cfg.get("limits"), None, None,
        cfg.get("t_end"), None,
    )


@pytest.mark.parametrize("cfg", CONFIGS, ids=lambda c: " ".join(f"{k}={v}" for k, v in c.items()))
def test_report_and_trace_equal_the_program_bit_for_bit(cfg, program, tmp_path):
    r = asmc.run_formation(**cfg)
    csv_path = tmp_path / "trace.csv"
    out = program("formation", *argv(cfg), "--format", "json", "--csv", str(csv_path))
    assert r["report"] == json.loads(out)
    rows = list(csv.DictReader(io.StringIO(csv_path.read_text())))
    tr = r["trajectories"]
    assert len(rows) == len(tr["t"])
    col = lambda name: np.array([float(row[name]) for row in rows])
    # The CSV writes shortest round-trip decimals: parsing gives back the same doubles.
    pairs = {
        "t": tr["t"], "x_u": tr["x"][:, 0], "x_v": tr["x"][:, 1], "meas_u": tr["measured"][:, 0],
        "meas_v": tr["measured"][:, 1], "err_x": tr["r_err"][:, 0], "err_y": tr["r_err"][:, 1],
        "b_cmd": tr["u"][:, 0], "w_cmd": tr["u"][:, 1], "sigma_u": tr["sigma"][:, 0],
        "sigma_v": tr["sigma"][:, 1], "e_u": tr["e"][:, 0], "e_v": tr["e"][:, 1], "gain": tr["gain"],
        "leader_x": tr["leader"][:, 0], "follower_theta": tr["follower"][:, 2],
    }
    for name, values in pairs.items():
        np.testing.assert_array_equal(col(name), values, err_msg=name)


def test_table1_rows_equal_the_program(program):
    out = program("table1", "--seeds", "2", "--actuator", "gain", "--format", "json")
    assert asmc.table1_rows(2, actuator="gain", jobs=2) == json.loads(out)


def test_table1_records_are_one_per_run_in_table_order():
    records = asmc.table1(seeds=2, scenarios=["constant"])
    assert len(records) == 9 * 2
    keys = set(records[0])
    assert all(set(r) == keys for r in records)  # pandas.DataFrame(records) takes it as is
    assert [r["seed"] for r in records[:4]] == [1, 2, 1, 2]
    assert records[0]["design"] == "(9) mu=1" and records[0]["paper"] == "value"
    assert isinstance(records[0]["rmse_mm"], float)
    # The job count does not change anything.
    assert asmc.table1(seeds=2, scenarios=["constant"], jobs=2) == records


def test_trajectories_are_numpy_arrays_with_the_samples():
    r = asmc.run_formation("9", "constant", seed=1, t_end=30.0)
    tr = r["trajectories"]
    n = len(tr["t"])
    assert n == 901
    assert tr["leader"].shape == (n, 3) and tr["x"].shape == (n, 2) and tr["gain"].shape == (n,)
    assert tr["restarted"].dtype == bool
    assert r["report"]["stop_reason"] == "completed"


def test_scenario_and_gains_files(tmp_path):
    scen = json.loads((asmc_repo() / "examples/scenarios/varying.json").read_text())
    scen["run"]["t_end"] = 40.0
    path = tmp_path / "short.json"
    path.write_text(json.dumps(scen))
    r = asmc.run_formation("9", scenario_file=path, seed=2)
    assert len(r["trajectories"]["t"]) == 40 * 30 + 1
    g = asmc.run_formation("9", scenario_file=path, seed=2, gains_file=asmc_repo() / "examples/gains/paper.json")
    assert g["report"] == r["report"]


def asmc_repo():
    import pathlib

    return pathlib.Path(__file__).resolve().parents[2]
