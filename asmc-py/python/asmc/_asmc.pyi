"""Type stubs of the extension module (use the wrappers in :mod:`asmc`)."""

from typing import Any, Callable, Dict, List, Optional, Tuple

__version__: str

def formation_run(argv: List[str]) -> Tuple[str, Dict[str, List[Any]]]: ...
def table1_rows(argv: List[str], seeds: Optional[List[int]] = None, jobs: int = 1) -> str: ...
def simulate_plant(
    alpha: Callable[..., Any],
    beta: Callable[..., Any],
    phi: Callable[..., Any],
    x0: List[float],
    law: str,
    params: str,
    lower: Optional[List[float]],
    upper: Optional[List[float]],
    alpha0: Optional[Callable[..., Any]],
    beta_lo: float,
    t_end: float,
    fs: float,
) -> Dict[str, Any]: ...
def verify_random(law: str, dim: int, count: int, seed: int, t_end: float) -> str: ...
def verify_case(law: str, dim: int, case: str) -> str: ...
def falsify(law: str, dim: int, case: str, claim: str, budget: int, seed: int, max_fraction: float) -> str: ...
