"""vbi.distributed on a local Dask cluster (two worker processes, one thread each, on
loopback): the merged study equals vbi.run of the whole study bit for bit, for chunk
sizes that split it evenly, unevenly and not at all; a sweep's cells equal vbi.run of
each cell, and the numbers of one `vbi sweep` (its sweep.csv, printed as the file
prints them). Reference: vbi.run itself (and through it the CLI, tests in test_vbi.py)
and the `vbi` command ($VBI_CLI, else target/release/vbi)."""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import vbi

ROOT = Path(__file__).resolve().parents[3]
CLI = os.environ.get("VBI_CLI", str(ROOT / "target" / "release" / "vbi"))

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


def rust_e6(x: float) -> str:
    """Rust's `{:.6e}`, as sweep.csv prints its statistics."""
    mantissa, exponent = f"{x:.6e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def cli_sweep_rows(text: str, tmp_path: Path) -> list:
    """sweep.csv of `vbi sweep` on the scenario `text`, as dicts {column: text}."""
    if not Path(CLI).exists():
        pytest.fail(f"the vbi command is not built at {CLI} (cargo build --release -p vbi-cli)")
    scenario = tmp_path / "swept.toml"
    scenario.write_text(text)
    out = tmp_path / "sweep"
    subprocess.run([CLI, "sweep", str(scenario), "--quiet", "--out", str(out)], check=True, capture_output=True)
    lines = (out / "sweep.csv").read_text().splitlines()
    header = lines[0].split(",")
    return [dict(zip(header, line.split(","))) for line in lines[1:]]


SWEPT = vbi.Scenario.example("example1").text + "\n[sweep]\nmotion.initial_speed = [8.0, 12.0, 16.0]\n"


def test_sweep_on_dask_gives_the_numbers_of_vbi_sweep(client, tmp_path):
    """A Monte Carlo sweep: every cell's summary gives its sweep.csv row."""
    text = SWEPT.replace("samples = 100", "samples = 64")
    rows = cli_sweep_rows(text, tmp_path)
    cells = vd.sweep(vbi.Scenario.from_toml(text, "swept.toml"), client)
    assert len(cells) == len(rows) == 3
    for cell, row in zip(cells, rows):
        assert row["motion.initial_speed"] == repr(cell["cell"]["motion.initial_speed"])
        s = cell["summary"]
        assert row["samples"] == str(s["samples"])
        for k, probe in enumerate(s["probes"], start=1):
            i, m = probe["impact_factor_stats"], probe["moment_impact_factor_stats"]
            expected = {
                "impact_factor_mean": i["mean"],
                "impact_factor_sem": i["sem"],
                "impact_factor_std": i["std"],
                "impact_factor_p05": i["p05"],
                "impact_factor_p95": i["p95"],
                "moment_impact_factor_mean": m["mean"],
                "moment_impact_factor_sem": m["sem"],
                "max_dynamic_deflection_mean": probe["max_dynamic_deflection_stats"]["mean"],
                "max_static_deflection": probe["max_static_deflection"],
            }
            for column, value in expected.items():
                assert row[f"{column}_{k}"] == rust_e6(value), (cell["cell"], column)
        assert row["lift_off_samples"] == str(s["lift_off"]["samples_with_lift_off"])
        assert row["valid"] == str(s["valid"]).lower()


def test_covariance_sweep_on_dask_gives_the_numbers_of_vbi_sweep(client, tmp_path):
    """A covariance sweep: every cell's summary gives its sweep.csv row."""
    text = SWEPT.replace("samples = 100", 'analysis = "covariance"')
    rows = cli_sweep_rows(text, tmp_path)
    cells = vd.sweep(vbi.Scenario.from_toml(text, "swept.toml"), client)
    assert len(cells) == len(rows) == 3
    for cell, row in zip(cells, rows):
        s = cell["summary"]
        assert s["analysis"] == "covariance"
        for k, probe in enumerate(s["probes"], start=1):
            expected = {
                "characteristic_impact_factor": probe["characteristic_impact_factor"],
                "mean_response_impact_factor": probe["mean_impact_factor"],
                "characteristic_moment_impact_factor": probe["characteristic_moment_impact_factor"],
                "max_mean_deflection": probe["max_mean_deflection"],
                "max_std_deflection": probe["max_std_deflection"],
                "max_static_deflection": probe["max_static_deflection"],
                "impact_factor_p50": probe["impact_factor_distribution"]["p50"],
                "impact_factor_p95": probe["impact_factor_distribution"]["p95"],
            }
            for column, value in expected.items():
                assert row[f"{column}_{k}"] == rust_e6(value), (cell["cell"], column)
        beta = min(s["contact_force"]["min_reliability_index"])
        assert row["min_contact_reliability_index"] == rust_e6(beta)
        assert row["valid"] == str(s["valid"]).lower()
