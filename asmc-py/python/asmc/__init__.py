"""asmc from Python: adaptive sliding-mode control of constrained first-order systems
(Keshavan, Belgaonkar and Murali, IEEE Access), on the Rust core.

- :func:`run_formation` runs one design on the visual leader-follower formation (the
  ``formation`` program): the report as a dict, the trajectories as numpy arrays.
- :func:`table1` is the Table 1 reproduction as a list of records (``pandas.DataFrame(records)``
  takes it as is); :func:`table1_rows` is ``table1 --format json`` itself.
- :func:`simulate_plant` runs law (9), (19) or (21) on your own first-order plant given as
  Python callables ``alpha(x, t)``, ``beta(x, t)``, ``phi(x)`` (dimension 1 to 6).
- :func:`verify_random`, :func:`verify_case` and :func:`falsify` check Theorem 1 (laws (9),
  (19)) and Theorem 2 (law (21)) on random cases, replay a case, and search for
  counterexamples.
- :mod:`asmc.campaign` splits campaigns into shards and runs them on Dask.

Bad parameters raise ``ValueError`` with the Rust message (name, value, rule). A run that stops
early (constraint violated, state not finite, ...) is not an error: its stop is in the result.
Results are bit for bit those of the Rust programs for the same options and seed.
"""

from __future__ import annotations

import json
import os
import math
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _asmc

__version__: str = _asmc.__version__

__all__ = [
    "run_formation",
    "table1",
    "table1_rows",
    "table1_records",
    "simulate_plant",
    "verify_random",
    "verify_case",
    "falsify",
]

_PathLike = Union[str, "os.PathLike[str]"]


def _number(name: str, v: Any) -> str:
    """A number as an option value: repr round-trips a float exactly."""
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ValueError(f"invalid {name} = {v!r}: a number")
    return repr(float(v)) if isinstance(v, (float, np.floating)) else str(int(v))


def _on_off(name: str, v: Any) -> str:
    if isinstance(v, bool):
        return "on" if v else "off"
    if v in ("on", "off"):
        return str(v)
    raise ValueError(f"invalid {name} = {v!r}: True/False or 'on'/'off'")


def _limits(v: Any) -> str:
    try:
        b, w = v
    except (TypeError, ValueError):
        raise ValueError(f"invalid limits = {v!r}: a pair (b_max, w_max)") from None
    return f"{_number('limits[0]', b)},{_number('limits[1]', w)}"


def _formation_argv(
    law: str,
    scenario: Optional[str],
    mu: Optional[float],
    seed: int,
    noise: Optional[Union[bool, str]],
    actuator: Optional[str],
    gains: Optional[Mapping[str, float]],
    scenario_file: Optional[_PathLike],
    gains_file: Optional[_PathLike],
    limits: Optional[Tuple[float, float]],
    p_form: Optional[str],
    policy: Optional[str],
    t_end: Optional[float],
    fs: Optional[float],
) -> List[str]:
    argv = ["--law", str(law), "--seed", _number("seed", seed)]
    if scenario is not None:
        argv += ["--scenario", str(scenario)]
    if scenario_file is not None:
        argv += ["--scenario-file", str(scenario_file)]
    if gains_file is not None:
        argv += ["--gains-file", str(gains_file)]
    if mu is not None:
        argv += ["--mu", _number("mu", mu)]
    if noise is not None:
        argv += ["--noise", _on_off("noise", noise)]
    if actuator is not None:
        argv += ["--actuator", str(actuator)]
    if limits is not None:
        argv += ["--limits", _limits(limits)]
    if p_form is not None:
        argv += ["--p-form", str(p_form)]
    if policy is not None:
        argv += ["--policy", str(policy)]
    if t_end is not None:
        argv += ["--t-end", _number("t_end", t_end)]
    if fs is not None:
        argv += ["--fs", _number("fs", fs)]
    for name, value in (gains or {}).items():
        argv += ["--gain", f"{name}={_number('gains[' + repr(name) + ']', value)}"]
    return argv


_TRACE_WIDTH = {"leader": 3, "follower": 3, "x": 2, "measured": 2, "r_err": 2, "u": 2, "sigma": 2, "e": 2}


def run_formation(
    law: str = "9",
    scenario: Optional[str] = None,
    *,
    mu: Optional[float] = None,
    seed: int = 1,
    noise: Optional[Union[bool, str]] = None,
    actuator: Optional[str] = None,
    gains: Optional[Mapping[str, float]] = None,
    scenario_file: Optional[_PathLike] = None,
    gains_file: Optional[_PathLike] = None,
    limits: Optional[Tuple[float, float]] = None,
    p_form: Optional[str] = None,
    policy: Optional[str] = None,
    t_end: Optional[float] = None,
    fs: Optional[float] = None,
) -> Dict[str, Any]:
    """Run one design on the formation, as ``formation --format json`` with the same options.

    Returns ``{"report": ..., "trajectories": ...}``: ``report`` is the program's JSON object
    (``rmse_mm``, ``mape_pct``, ``effort_b``, ``effort_w``, ``constraint_violated``,
    ``feature_lost_at``, ``stop_reason``, ``stop_detail``, ...; metrics ``None`` when the run
    stopped early) and ``trajectories`` maps ``t``, ``leader`` and ``follower`` (poses, n x 3),
    ``x``, ``measured``, ``r_err``, ``u``, ``sigma``, ``e`` (n x 2), ``gain`` and ``restarted``
    to numpy arrays, one row per controller sample.

    ``law`` is one of ``9, 19, 21, bf12, ptpb13, ppc1, api31``; ``gains`` maps gain names to
    values (``--gain NAME=VALUE``). Raises ``ValueError`` on a bad option (the program's message).
    """
    argv = _formation_argv(
        law, scenario, mu, seed, noise, actuator, gains, scenario_file, gains_file, limits,
        p_form, policy, t_end, fs,
    )
    report_json, columns = _asmc.formation_run(argv)
    trajectories: Dict[str, np.ndarray] = {}
    for name, values in columns.items():
        if name == "restarted":
            trajectories[name] = np.asarray(values, dtype=bool)
        else:
            a = np.asarray(values, dtype=np.float64)
            width = _TRACE_WIDTH.get(name)
            trajectories[name] = a.reshape(-1, width) if width else a
    return {"report": json.loads(report_json), "trajectories": trajectories}


def _table_argv(
    seeds: int,
    actuator: Optional[str],
    limits: Optional[Tuple[float, float]],
    scenarios: Optional[Iterable[str]],
    scenario_files: Optional[Iterable[_PathLike]],
    gains_file: Optional[_PathLike],
) -> List[str]:
    argv = ["--seeds", _number("seeds", seeds)]
    if actuator is not None:
        argv += ["--actuator", str(actuator)]
    if limits is not None:
        argv += ["--limits", _limits(limits)]
    for s in scenarios or ():
        argv += ["--scenario", str(s)]
    for f in scenario_files or ():
        argv += ["--scenario-file", str(f)]
    if gains_file is not None:
        argv += ["--gains-file", str(gains_file)]
    return argv


def table1_rows(
    seeds: int = 5,
    *,
    actuator: Optional[str] = None,
    limits: Optional[Tuple[float, float]] = None,
    scenarios: Optional[Iterable[str]] = None,
    scenario_files: Optional[Iterable[_PathLike]] = None,
    gains_file: Optional[_PathLike] = None,
    seed_list: Optional[Sequence[int]] = None,
    jobs: int = 1,
) -> List[Dict[str, Any]]:
    """The rows of ``table1 --format json`` with the same options (one per design and scenario,
    each with its ``runs``), run on ``jobs`` threads (the result does not depend on it).
    ``seed_list`` runs those seeds instead of ``1..=seeds``."""
    argv = _table_argv(seeds, actuator, limits, scenarios, scenario_files, gains_file)
    seeds_arg = None if seed_list is None else [int(s) for s in seed_list]
    return json.loads(_asmc.table1_rows(argv, seeds_arg, int(jobs)))


def table1_records(rows: List[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """Flattens :func:`table1_rows`' rows into one record per run (design, scenario, seed,
    metrics, stop, the paper's values)."""
    records = []
    for row in rows:
        paper = row["paper"]
        paper_rmse = paper_mape = None
        if isinstance(paper, dict) and "Value" in paper:
            paper_rmse, paper_mape = paper["Value"]
            paper_kind = "value"
        else:
            paper_kind = {"Lost": "lost", "NotReported": "not reported"}.get(paper, str(paper))
        for run in row["runs"]:
            m = run["metrics"] or {}
            spec = run["spec"]
            records.append(
                {
                    "design": row["design"],
                    "scenario": row["scenario"],
                    "seed": spec["seed"],
                    "actuator": spec["actuator"],
                    "noise": spec["noise"],
                    "rmse_mm": m.get("rmse_mm"),
                    "mape_pct": m.get("mape_pct"),
                    "effort_b": m.get("effort_b"),
                    "effort_w": m.get("effort_w"),
                    "samples": m.get("samples"),
                    "held": run["feature_lost_at"] is None,
                    "constraint_violated": run["constraint_violated"],
                    "feature_lost_at": run["feature_lost_at"],
                    "stop_reason": run["stop_reason"],
                    "stop_detail": run["stop_detail"],
                    "paper": paper_kind,
                    "paper_rmse_mm": paper_rmse,
                    "paper_mape_pct": paper_mape,
                }
            )
    return records


def table1(
    seeds: int = 5,
    *,
    actuator: Optional[str] = None,
    limits: Optional[Tuple[float, float]] = None,
    scenarios: Optional[Iterable[str]] = None,
    scenario_files: Optional[Iterable[_PathLike]] = None,
    gains_file: Optional[_PathLike] = None,
    seed_list: Optional[Sequence[int]] = None,
    jobs: int = 1,
) -> List[Dict[str, Any]]:
    """Table 1 (every design on every scenario and seed) as a list of records, one per run, in
    the table's order (design, scenario, seed): ``pandas.DataFrame(table1())`` takes it as is.
    Options as ``table1``'s; see :func:`table1_rows` and :func:`table1_records`."""
    return table1_records(
        table1_rows(
            seeds,
            actuator=actuator,
            limits=limits,
            scenarios=scenarios,
            scenario_files=scenario_files,
            gains_file=gains_file,
            seed_list=seed_list,
            jobs=jobs,
        )
    )


def _vector_param(name: str, v: Any, n: int) -> List[float]:
    a = np.asarray(v, dtype=np.float64)
    if a.ndim == 0:
        return [float(a)] * n
    if a.shape != (n,):
        raise ValueError(f"invalid {name}: shape {a.shape}, expected a number or ({n},)")
    return a.tolist()


def _matrix_param(name: str, v: Any, n: int) -> List[float]:
    a = np.asarray(v, dtype=np.float64)
    if a.ndim == 0:
        a = float(a) * np.eye(n)
    elif a.shape == (n,):
        a = np.diag(a)
    if a.shape != (n, n):
        raise ValueError(f"invalid {name}: shape {a.shape}, expected a number, ({n},) or ({n}, {n})")
    return a.ravel(order="F").tolist()  # nalgebra's order: column-major


def _law_params(law: str, params: Optional[Mapping[str, Any]], n: int) -> str:
    out: Dict[str, Any] = {}
    for k, v in (params or {}).items():
        if k == "omega":
            out[k] = _vector_param(k, v, n)
        elif k == "gamma":
            out[k] = _matrix_param(k, v, n)
        elif isinstance(v, str):
            out[k] = v
        else:
            out[k] = float(v)
        values = out[k] if isinstance(out[k], list) else [out[k]]
        for x in values:
            # JSON has no NaN or infinity: refuse them here, by name (the Rust rules refuse
            # every other bad value with their own message).
            if isinstance(x, float) and not math.isfinite(x):
                raise ValueError(f"invalid {k} = {x}: must be finite")
    return json.dumps(out)


def simulate_plant(
    alpha: Callable[[np.ndarray, float], Any],
    beta: Callable[[np.ndarray, float], Any],
    phi: Callable[[np.ndarray], Any],
    x0: Sequence[float],
    *,
    beta_lo: float,
    law: str = "9",
    params: Optional[Mapping[str, Any]] = None,
    lower: Optional[Sequence[float]] = None,
    upper: Optional[Sequence[float]] = None,
    alpha0: Optional[Callable[[np.ndarray], float]] = None,
    t_end: float = 20.0,
    fs: float = 30.0,
) -> Dict[str, Any]:
    """Simulate ``x' = alpha(x, t) + beta(x, t) phi(x) u`` (eq. (1)) under law ``"9"``, ``"19"``
    or ``"21"``, sampled at ``fs`` Hz (zero-order hold, RK4 with 4 steps per sample).

    The dimension is ``len(x0)``, 1 to 6. ``alpha`` returns ``n`` numbers, ``beta`` one,
    ``phi`` an ``n x n`` array (row-major, numpy's order); each gets ``x`` as a numpy array.
    The controller knows ``phi``, ``alpha0(x)`` (default 0) and ``beta_lo`` (Assumption 1).
    Laws (9) and (21) keep ``lower < x < upper`` (required); law (19) ignores the box, which is
    then only monitored. ``params`` overrides the paper's gains by name (``omega``, ``mu``,
    ``gamma``, ``eta``, ``rho``, ``eps``, ``kbar0`` for (9)/(19); ``omega``, ``mu``, ``iota``,
    ``tc``, ``eps_t``, ``varrho``, ``p_form``, ``policy`` for (21)); ``omega`` may be a number,
    ``gamma`` a number, a diagonal or a matrix.

    Returns the stop (``stop_reason``, ``stop_detail``, ``stopped_at``), ``samples``,
    ``callbacks`` (Python calls made) and numpy arrays ``t``, ``x``, ``u``, ``sigma``, ``e``
    (samples x n) and ``gain``. A callback that raises ends the run and its exception
    propagates; one returning NaN ends it with a typed stop (``stop_reason``).
    """
    x0_list = np.asarray(x0, dtype=np.float64).ravel().tolist()
    n = len(x0_list)
    if not 1 <= n <= 6:
        raise ValueError(f"invalid x0: {n} numbers, expected a dimension of 1 to 6")
    as_list = lambda v: None if v is None else np.asarray(v, dtype=np.float64).ravel().tolist()
    r = _asmc.simulate_plant(
        alpha, beta, phi, x0_list, str(law), _law_params(str(law), params, n),
        as_list(lower), as_list(upper), alpha0, float(beta_lo), float(t_end), float(fs),
    )
    for k in ("x", "u", "sigma", "e"):
        r[k] = np.asarray(r[k], dtype=np.float64).reshape(-1, n)
    for k in ("t", "gain"):
        r[k] = np.asarray(r[k], dtype=np.float64)
    return r


def _law_name(law: str) -> str:
    return str(law).strip("()")


def verify_random(law: str = "9", dim: int = 2, count: int = 4, seed: int = 0, t_end: float = 20.0) -> List[Dict[str, Any]]:
    """Draw ``count`` random admissible cases (box, initial state, plant, gains; seeded) of
    dimension ``dim`` (1 to 3) and check law ``law``'s theorem (Theorem 1 for ``"9"`` and
    ``"19"``, Theorem 2 for ``"21"``) along each trajectory. Returns the reports: plain data
    with ``law``, ``case`` (replays with :func:`verify_case`), ``trajectory`` (each claim's
    outcome and worst margin), ``holds`` and ``failed`` (the claims not established)."""
    return json.loads(_asmc.verify_random(_law_name(law), int(dim), int(count), int(seed), float(t_end)))


def _case_of(case_or_report: Mapping[str, Any]) -> Tuple[Mapping[str, Any], Optional[str]]:
    if "case" in case_or_report:
        return case_or_report["case"], case_or_report.get("law")
    return case_or_report, None


def verify_case(case: Mapping[str, Any], law: Optional[str] = None) -> Dict[str, Any]:
    """Check one case (a report's ``case``, or the report itself) again: the same report,
    bit for bit, as when it was found. ``law`` defaults to the report's."""
    c, reported = _case_of(case)
    law = _law_name(law or reported or "9")
    return json.loads(_asmc.verify_case(law, len(c["s0"]), json.dumps(c)))


def falsify(
    case: Mapping[str, Any],
    claim: str,
    law: Optional[str] = None,
    *,
    budget: int = 100,
    seed: int = 0,
    max_fraction: float = 0.9,
) -> Dict[str, Any]:
    """Search for a counterexample to ``claim`` (e.g. ``"T1.17.printed"``): minimise its worst
    margin over the initial state and the perturbation of the base ``case`` with ``budget``
    closed-loop runs (Nelder-Mead from the base case, then seeded (1+1)-ES restarts from random
    points). Returns ``search`` (best value, runs),
    ``counterexample`` (whether the margin went below 0), ``case`` (the case found, plain data
    that :func:`verify_case` replays) and its ``report``."""
    c, reported = _case_of(case)
    law = _law_name(law or reported or "9")
    return json.loads(
        _asmc.falsify(law, len(c["s0"]), json.dumps(c), str(claim), int(budget), int(seed), float(max_fraction))
    )
