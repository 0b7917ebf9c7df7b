"""Type stubs of the asmc package (see the module docstrings for the full descriptions)."""

import os
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_PathLike = Union[str, os.PathLike[str]]
_Vector = Union[Sequence[float], npt.NDArray[np.float64]]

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
    """One design on the formation (``formation --format json``): ``{"report": dict,
    "trajectories": dict of numpy arrays}``. Raises ``ValueError`` on a bad option."""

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
    """The rows of ``table1 --format json``."""

def table1_records(rows: List[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """One flat record per run of :func:`table1_rows`' rows."""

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
    """Table 1 as a list of records (one per run), ``pandas.DataFrame``-ready."""

def simulate_plant(
    alpha: Callable[[npt.NDArray[np.float64], float], Any],
    beta: Callable[[npt.NDArray[np.float64], float], Any],
    phi: Callable[[npt.NDArray[np.float64]], Any],
    x0: _Vector,
    *,
    beta_lo: float,
    law: str = "9",
    params: Optional[Mapping[str, Any]] = None,
    lower: Optional[_Vector] = None,
    upper: Optional[_Vector] = None,
    alpha0: Optional[Callable[[npt.NDArray[np.float64]], float]] = None,
    t_end: float = 20.0,
    fs: float = 30.0,
) -> Dict[str, Any]:
    """Law (9), (19) or (21) on the plant ``x' = alpha(x, t) + beta(x, t) phi(x) u``
    (dimension ``len(x0)``, 1 to 6) in the sampled loop: stop and numpy trajectories."""

def verify_random(
    law: str = "9", dim: int = 2, count: int = 4, seed: int = 0, t_end: float = 20.0
) -> List[Dict[str, Any]]:
    """Theorem 1/2 checked on ``count`` seeded random cases: the reports (plain data)."""

def verify_case(case: Mapping[str, Any], law: Optional[str] = None) -> Dict[str, Any]:
    """A case (or a report) checked again: the same report, bit for bit."""

def falsify(
    case: Mapping[str, Any],
    claim: str,
    law: Optional[str] = None,
    *,
    budget: int = 100,
    seed: int = 0,
    max_fraction: float = 0.9,
) -> Dict[str, Any]:
    """A budgeted search minimising ``claim``'s margin from the base case: search, case found
    (replays with :func:`verify_case`) and its report."""
