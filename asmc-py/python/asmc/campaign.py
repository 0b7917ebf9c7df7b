"""Campaigns on Dask: split seeds, verification cases or parameter sweeps into shards, run the
shards on a ``dask.distributed`` cluster, and merge them into the single-process result.

Every run depends only on its own inputs (seed, case, parameters), so the merged result is
the same, bit for bit, whatever the shard count or the cluster::

    from dask.distributed import Client, LocalCluster
    import asmc.campaign as campaign

    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        records = campaign.table1(seeds=10, client=client)
    # the same code on a remote cluster: Client("tcp://scheduler-host:8786")

Without a client the shards run in this process, one after the other.
"""

from __future__ import annotations

import functools
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, TypeVar

import asmc

T = TypeVar("T")
R = TypeVar("R")

__all__ = ["shards", "run_sharded", "table1", "verify", "sweep"]


def shards(items: Sequence[T], n: int) -> List[List[T]]:
    """``items`` cut into at most ``n`` contiguous shards of near-equal size, in order."""
    if n < 1:
        raise ValueError(f"invalid n = {n}: at least 1 shard")
    items = list(items)
    n = min(n, len(items)) or 1
    q, r = divmod(len(items), n)
    out, start = [], 0
    for k in range(n):
        end = start + q + (1 if k < r else 0)
        out.append(items[start:end])
        start = end
    return out


def _default_shards(client: Any) -> int:
    if client is None:
        return 1
    try:
        return max(1, 2 * len(client.scheduler_info()["workers"]))
    except Exception:  # a client without scheduler info: one shard per item is never wrong
        return 4


def run_sharded(
    fn: Callable[[List[T]], List[R]],
    items: Sequence[T],
    *,
    client: Any = None,
    n_shards: Optional[int] = None,
    timeout: Optional[float] = None,
) -> List[R]:
    """``fn`` maps a shard (a list of items) to a list of results; the shards' results are
    concatenated in the items' order. With a Dask ``client`` each shard is one task (``fn``
    must be picklable: a module-level function or a ``functools.partial`` of one); ``timeout``
    bounds the wait for them (seconds; ``None``: no bound)."""
    parts = shards(items, n_shards or _default_shards(client))
    if client is None:
        results = [fn(p) for p in parts]
    else:
        from dask.distributed import wait

        futures = client.map(fn, parts, pure=False)
        wait(futures, timeout=timeout)
        results = client.gather(futures)
    return [r for part in results for r in part]


def _table1_shard(options: Mapping[str, Any], seeds: List[int]) -> List[Dict[str, Any]]:
    return asmc.table1(seed_list=seeds, **options)


def table1(
    seeds: int = 5,
    *,
    client: Any = None,
    n_shards: Optional[int] = None,
    timeout: Optional[float] = None,
    **options: Any,
) -> List[Dict[str, Any]]:
    """:func:`asmc.table1` split by seed: the same records in the same order (design,
    scenario, seed). ``options`` are :func:`asmc.table1`'s (``actuator``, ``limits``,
    ``scenarios``, ``scenario_files``, ``gains_file``)."""
    if "seed_list" in options:
        seed_list = list(options.pop("seed_list"))
    else:
        seed_list = list(range(1, int(seeds) + 1))
    records = run_sharded(
        functools.partial(_table1_shard, options), seed_list, client=client, n_shards=n_shards,
        timeout=timeout,
    )
    # Each shard is in table order for its seeds: restore (configuration, seed) order.
    order = {}
    for r in records:
        order.setdefault((r["design"], r["scenario"]), len(order))
    rank = {s: k for k, s in enumerate(seed_list)}
    return sorted(records, key=lambda r: (order[(r["design"], r["scenario"])], rank[r["seed"]]))


def _verify_shard(law: str, dim: int, per_seed: int, t_end: float, seeds: List[int]) -> List[Dict[str, Any]]:
    return [r for s in seeds for r in asmc.verify_random(law, dim, per_seed, s, t_end)]


def verify(
    law: str = "9",
    dim: int = 2,
    seeds: Sequence[int] = range(4),
    *,
    per_seed: int = 1,
    t_end: float = 20.0,
    client: Any = None,
    n_shards: Optional[int] = None,
    timeout: Optional[float] = None,
) -> List[Dict[str, Any]]:
    """:func:`asmc.verify_random` over ``seeds`` (``per_seed`` cases each), split by seed: the
    reports in seed order."""
    fn = functools.partial(_verify_shard, str(law), int(dim), int(per_seed), float(t_end))
    return run_sharded(fn, list(seeds), client=client, n_shards=n_shards, timeout=timeout)


def _sweep_shard(fn: Callable[..., R], points: List[Mapping[str, Any]]) -> List[R]:
    return [fn(**p) for p in points]


def sweep(
    fn: Callable[..., R],
    points: Sequence[Mapping[str, Any]],
    *,
    client: Any = None,
    n_shards: Optional[int] = None,
    timeout: Optional[float] = None,
) -> List[R]:
    """``[fn(**p) for p in points]``, sharded: e.g. ``sweep(asmc.run_formation, [{"law": "9",
    "mu": m, "seed": s} for m in (0.75, 1.0) for s in range(1, 6)], client=client)``."""
    return run_sharded(functools.partial(_sweep_shard, fn), list(points), client=client, n_shards=n_shards, timeout=timeout)
