"""vbi.distributed on a local Dask cluster (two worker processes, one thread each, on
loopback): the merged study equals vbi.run of the whole study bit for bit, for chunk
sizes that split it evenly, unevenly and not at all; a sweep's cells equal vbi.run of
each cell. Reference: vbi.run itself (and through it the CLI, tests in test_vbi.py)."""

import numpy as np
import pytest

import vbi

distributed = pytest.importorskip("dask.distributed")
import vbi.distributed as vd  # noqa: E402


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    )
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def assert_same(a, b):
    assert a.summary == b.summary
    for table in ("history", "samples", "envelope"):
        x, y = getattr(a, table), getattr(b, table)
        assert x.keys() == y.keys(), table
        for k in x:
            assert np.array_equal(x[k], y[k]), (table, k)


@pytest.mark.parametrize("chunk", [64, 192, 1000, 5000])
def test_monte_carlo_on_dask_equals_one_run(client, chunk):
    whole = vbi.run("example1", samples=700)
    merged = vd.monte_carlo("example1", 700, client, chunk=chunk)
    assert_same(whole, merged)


def test_overrides_and_seed_travel_to_the_workers(client):
    s = vbi.Scenario.example("example2").with_overrides({"motion.initial_speed": 12.0})
    assert_same(vbi.run(s, samples=300, seed=5), vd.monte_carlo(s, 300, client, chunk=128, seed=5))


def test_sweep_cells_on_dask_equal_vbi_run(client):
    text = vbi.Scenario.example("example1").text + "\n[sweep]\nmotion.initial_speed = [8.0, 12.0]\n"
    text = text.replace("samples = 100", "samples = 64")
    s = vbi.Scenario.from_toml(text, "swept.toml")
    cells = vd.sweep(s, client)
    assert [c["cell"] for c in cells] == [{"motion.initial_speed": 8.0}, {"motion.initial_speed": 12.0}]
    for c in cells:
        assert c["summary"] == vbi.run(s.with_overrides(c["cell"])).summary


def test_bad_requests_are_value_errors(client):
    with pytest.raises(ValueError):
        vd.monte_carlo("example1", 1, client)
    with pytest.raises(ValueError):
        vbi._vbi._run_part(vbi.Scenario.example("example1"), 300, 10, 64)
