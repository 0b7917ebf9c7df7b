"""Verification from Python: theorem checks on random cases, replay, and the falsifier."""

import json

import asmc


def test_random_law9_cases_are_checked_and_replay_bit_for_bit():
    reports = asmc.verify_random("9", dim=2, count=2, seed=11, t_end=5.0)
    assert len(reports) == 2
    for r in reports:
        assert r["law"] == "(9)"
        assert isinstance(r["holds"], bool) and isinstance(r["failed"], list)
        claims = {c["name"] for c in r["trajectory"]["claims"]}
        assert "invariance" in claims and "T1.17.printed" in claims
        # Plain data: through JSON and back, the case replays to the same report.
        case = json.loads(json.dumps(r["case"]))
        assert asmc.verify_case(case, law="9") == r
        assert asmc.verify_case(r) == r
    # The same seed draws the same cases.
    assert asmc.verify_random("9", dim=2, count=2, seed=11, t_end=5.0) == reports
    # The invariance of the box holds on every case (Theorem 1).
    assert all("invariance" not in r["failed"] for r in reports)


def test_law21_and_law19_and_other_dimensions():
    for law, dim in [("21", 2), ("19", 1), ("9", 3)]:
        (r,) = asmc.verify_random(law, dim=dim, count=1, seed=3, t_end=4.0)
        assert r["law"] == f"({law})" and len(r["case"]["s0"]) == dim
        assert asmc.verify_case(r) == r


def test_falsifier_returns_a_case_that_replays():
    (base,) = asmc.verify_random("9", dim=2, count=1, seed=5, t_end=4.0)
    found = asmc.falsify(base, "T1.17.printed", budget=12, seed=7)
    s = found["search"]
    assert s["evaluations"] <= 12 and s["best_value"] <= s["start_value"]
    assert found["counterexample"] == (s["best_value"] < 0.0)
    again = asmc.verify_case(found["case"], law="9")
    assert again == found["report"]
    margin = {c["name"]: c["worst_margin"] for c in again["trajectory"]["claims"]}["T1.17.printed"]
    assert margin == s["best_value"]
