"""Type stubs of asmc.campaign."""

from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, TypeVar

T = TypeVar("T")
R = TypeVar("R")

def shards(items: Sequence[T], n: int) -> List[List[T]]: ...
def run_sharded(
    fn: Callable[[List[T]], List[R]],
    items: Sequence[T],
    *,
    client: Any = None,
    n_shards: Optional[int] = None,
    timeout: Optional[float] = None,
) -> List[R]: ...
def table1(
    seeds: int = 5,
    *,
    client: Any = None,
    n_shards: Optional[int] = None,
    timeout: Optional[float] = None,
    **options: Any,
) -> List[Dict[str, Any]]: ...
def verify(
    law: str = "9",
    dim: int = 2,
    seeds: Sequence[int] = ...,
    *,
    per_seed: int = 1,
    t_end: float = 20.0,
    client: Any = None,
    n_shards: Optional[int] = None,
    timeout: Optional[float] = None,
) -> List[Dict[str, Any]]: ...
def sweep(
    fn: Callable[..., R],
    points: Sequence[Mapping[str, Any]],
    *,
    client: Any = None,
    n_shards: Optional[int] = None,
    timeout: Optional[float] = None,
) -> List[R]: ...
