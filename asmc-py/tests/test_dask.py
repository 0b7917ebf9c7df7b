"""Campaigns on Dask: a real scheduler and two worker processes on loopback; the merged result
equals the single-process run."""

import time

import pytest

import asmc
import asmc.campaign as campaign

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
        dashboard_address=None, scheduler_port=0,
    )
    c = distributed.Client(cluster, timeout=60)
    yield c
    c.close()
    cluster.close()


def test_shards_cover_the_items_in_order():
    assert campaign.shards(list(range(7)), 3) == [[0, 1, 2], [3, 4], [5, 6]]
    assert campaign.shards([1], 4) == [[1]]


def test_table1_on_dask_equals_the_single_process_run(client):
    started = time.perf_counter()
    local = asmc.table1(seeds=4)
    t_local = time.perf_counter() - started
    campaign.table1(seeds=2, client=client, n_shards=2, timeout=120)  # warm the workers
    started = time.perf_counter()
    merged = campaign.table1(seeds=4, client=client, n_shards=4, timeout=120)
    t_dask = time.perf_counter() - started
    assert merged == local
    print(f"\nTable 1, 4 seeds ({len(local)} runs): {t_local:.2f} s in one process, "
          f"{t_dask:.2f} s on 2 Dask workers: speed-up {t_local / t_dask:.2f}")


def test_verification_and_sweeps_on_dask(client):
    seeds = list(range(4))
    local = campaign.verify("9", 2, seeds, t_end=3.0)
    assert campaign.verify("9", 2, seeds, t_end=3.0, client=client, timeout=120) == local
    points = [{"law": "9", "mu": m, "seed": s, "t_end": 30.0} for m in (0.75, 1.0) for s in (1, 2)]
    reports = lambda rs: [r["report"] for r in rs]
    assert reports(campaign.sweep(asmc.run_formation, points, client=client, timeout=120)) == reports(
        [asmc.run_formation(**p) for p in points]
    )
