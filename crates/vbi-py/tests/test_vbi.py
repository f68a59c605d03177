"""The Python package against the `vbi` command: the same scenarios give the same
summary.json (exactly, as parsed JSON) and the same tables (the Python arrays hold the
engine's float64; formatted as the CSV files print them — `{:.9e}`, and `{:.6}` for
time, position and speed — they give the files' text, character for character).

The CLI is $VBI_CLI (scripts/test.sh sets it), else target/release/vbi.
"""

from __future__ import annotations

import json
import math
import os
import re
import signal
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import vbi

ROOT = Path(__file__).resolve().parents[3]
CLI = os.environ.get("VBI_CLI", str(ROOT / "target" / "release" / "vbi"))
BAD = ROOT / "crates" / "vbi-scenario" / "tests" / "bad"
# Columns printed with {:.6} (fixed, 6 decimals); every other float column is {:.9e}.
FIXED = {"time", "front_axle_position", "speed"}


def cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    if not Path(CLI).exists():
        pytest.fail(f"the vbi command is not built at {CLI} (cargo build --release -p vbi-cli)")
    return subprocess.run([CLI, *args], capture_output=True, text=True, check=check)


def rust_e9(x: float) -> str:
    """Rust's `{:.9e}` as vbi-output prints it (0 as "0")."""
    if x == 0.0:
        return "0"
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    mantissa, exponent = f"{x:.9e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def formatted(name: str, values: np.ndarray, fixed=FIXED) -> list:
    if values.dtype.kind in "US":
        return [str(v) for v in values]
    if values.dtype == np.bool_:
        return [str(int(v)) for v in values]
    if np.issubdtype(values.dtype, np.integer):
        return [str(int(v)) for v in values]
    # Kinematics print with six decimals, as `front_axle_position` does: every vehicle's
    # `position_k` and `speed_k` of a [[vehicles]] run too.
    if name in fixed or re.fullmatch(r"(position|speed)_\d+", name):
        return [f"{v:.6f}" for v in values]
    return [rust_e9(float(v)) for v in values]


def assert_table_matches_csv(table: dict, path: Path, fixed=FIXED) -> None:
    """Same columns in the same order, and every value prints as the file's text."""
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    assert list(table.keys()) == header, f"{path.name}: columns differ"
    rows = [line.split(",") for line in lines[1:]]
    for k, name in enumerate(header):
        column = table[name]
        assert len(column) == len(rows), f"{path.name}:{name}: {len(column)} values, file has {len(rows)} rows"
        expected = [r[k] for r in rows]
        got = formatted(name, np.asarray(column), fixed)
        if got != expected:
            first = next(i for i, (a, b) in enumerate(zip(got, expected)) if a != b)
            pytest.fail(f"{path.name}:{name} row {first + 2}: python {got[first]} against file {expected[first]}")


def normalized(text: str) -> str:
    """A diagnostic with its wrapping undone: without white space and without the
    continuation bars of miette's wrapped lines (it also breaks lines after hyphens)."""
    return "".join(text.replace("│", "").split())


def cli_examples() -> list:
    out = cli("examples").stdout
    return [line.split()[0] for line in out.splitlines() if line and not line.startswith(" ")]


def test_examples_are_the_clis():
    assert vbi.examples() == cli_examples()


@pytest.mark.parametrize("name", vbi.examples())
def test_run_matches_vbi_run_out(name, tmp_path):
    """Every built-in example: summary.json, history.csv, samples.csv and envelope.csv."""
    out = tmp_path / "out"
    cli("run", name, "--out", str(out), "--quiet")
    result = vbi.run(vbi.Scenario.example(name))
    assert result.summary == json.loads((out / "summary.json").read_text())
    assert_table_matches_csv(result.history, out / "history.csv")
    if (out / "samples.csv").exists():
        assert result.analysis == "monte_carlo"
        assert_table_matches_csv(result.samples, out / "samples.csv")
        assert_table_matches_csv(result.envelope, out / "envelope.csv")
        assert result.samples["impact_factor_1"].dtype == np.float64
    else:
        assert result.analysis == "single"
        assert result.samples is None and result.envelope is None


def test_samples_and_seed_are_the_clis_options(tmp_path):
    out = tmp_path / "out"
    cli("run", "example2", "--samples", "70", "--seed", "9", "--out", str(out), "--quiet")
    result = vbi.run(vbi.Scenario.example("example2"), samples=70, seed=9)
    assert result.summary == json.loads((out / "summary.json").read_text())
    assert result.summary["samples"] == 70 and result.summary["seed"] == 9
    assert_table_matches_csv(result.samples, out / "samples.csv")
    assert len(result.samples["sample"]) == 70


def test_from_file_and_from_toml_are_the_same_scenario():
    path = ROOT / "examples" / "example1.toml"
    a = vbi.run(vbi.Scenario.from_file(path), samples=1)
    b = vbi.run(vbi.Scenario.from_toml(path.read_text(), origin="example1.toml"), samples=1)
    assert a.summary == b.summary
    assert vbi.Scenario.from_file(str(path)).name == "example1"


def test_with_overrides_is_the_effective_scenario(tmp_path):
    """The overridden scenario runs as the CLI runs the scenario with the override
    written in (the manifest's effective_scenario)."""
    base = vbi.Scenario.example("example1")
    faster = base.with_overrides({"motion.initial_speed": 15.0, "road.samples": 20})
    assert base.overrides == [] and [k for k, _ in faster.overrides] == ["motion.initial_speed", "road.samples"]
    scenario_file = tmp_path / "example1.toml"
    scenario_file.write_text(faster.effective_text)
    out = tmp_path / "out"
    cli("run", str(scenario_file), "--out", str(out), "--quiet")
    result = vbi.run(faster)
    assert result.summary == json.loads((out / "summary.json").read_text())
    assert result.history["speed"][0] == 15.0
    assert result.summary["samples"] == 20
    # A later override of the same key wins; the original is untouched.
    assert vbi.run(faster.with_overrides({"motion.initial_speed": 12}), samples=1).history["speed"][0] == 12.0
    assert vbi.run(base, samples=1).history["speed"][0] == 10.0


def test_with_overrides_rejects_unknown_keys_and_bad_values():
    base = vbi.Scenario.example("example1")
    with pytest.raises(vbi.ScenarioError) as bad_key:
        base.with_overrides({"motion.initial_sped": 15.0})
    assert "initial_sped" in str(bad_key.value)
    with pytest.raises(vbi.ScenarioError) as bad_value:
        base.with_overrides({"motion.initial_speed": -5.0})
    assert bad_value.value.key == "motion.initial_speed"
    # The diagnostic points at the key the override replaced, in the file.
    line = next(i for i, l in enumerate(base.text.splitlines(), 1) if l.startswith("initial_speed"))
    assert bad_value.value.line == line
    with pytest.raises(vbi.ScenarioError):
        base.with_overrides({"road.class": "Z"})


def bad_corpus():
    files = sorted(BAD.glob("*.toml"))
    assert len(files) >= 40
    return files


@pytest.mark.parametrize("path", bad_corpus(), ids=lambda p: p.stem)
def test_scenario_error_names_the_key_line_and_column_the_cli_shows(path):
    expect = path.read_text().splitlines()[0].removeprefix("# expect: ").strip()
    with pytest.raises(vbi.ScenarioError) as caught:
        vbi.Scenario.from_file(path)
    e = caught.value
    assert isinstance(e, ValueError)
    if expect != "syntax":
        assert e.key == expect
        assert expect in e.message
    assert normalized(e.message) in normalized(str(e))
    cli_run = cli("check", str(path), check=False)
    assert cli_run.returncode == 2
    assert normalized(e.message) in normalized(cli_run.stderr)
    if e.line is not None:
        assert f"{path}:{e.line}:{e.column}" in cli_run.stderr


def test_scenario_error_line_and_column_point_at_the_value():
    text = "[bridge]\nspans = [30.0]\nflexural_rigidity = 9.6e9\nmass_per_length = 1.0e4\n\n[motion]\ninitial_speed = -3.0\n"
    with pytest.raises(vbi.ScenarioError) as caught:
        vbi.Scenario.from_toml(text, origin="inline.toml")
    e = caught.value
    assert (e.key, e.line, e.column) == ("motion.initial_speed", 7, 17)
    assert e.origin == "inline.toml"


def test_missing_file_and_unknown_example_are_scenario_errors(tmp_path):
    with pytest.raises(vbi.ScenarioError, match="cannot read scenario file"):
        vbi.Scenario.from_file(tmp_path / "absent.toml")
    with pytest.raises(vbi.ScenarioError, match="not a built-in example"):
        vbi.Scenario.example("example9")


def test_physical_check_is_a_value_error():
    """A moving force pulling up has no static deflection to divide by: the CLI's
    check (exit code 2) is a PhysicalError, a ValueError."""
    text = (
        "[bridge]\nspans = [30.0]\nflexural_rigidity = 9.6e9\nmass_per_length = 1.0e4\n\n"
        "[vehicle]\nmodel = \"moving-force\"\n[vehicle.parameters]\nload = -1.0e5\n\n"
        "[motion]\ninitial_speed = 10.0\n"
    )
    scenario = vbi.Scenario.from_toml(text, origin="up.toml")
    with pytest.raises(vbi.PhysicalError) as caught:
        vbi.run(scenario)
    assert isinstance(caught.value, ValueError)
    path_free = str(caught.value)
    assert "R_sm" in path_free
    scenario_file = Path(os.environ.get("TMPDIR", "/tmp")) / f"vbi-py-up-{os.getpid()}.toml"
    scenario_file.write_text(text)
    try:
        cli_run = cli("run", str(scenario_file), "--quiet", check=False)
    finally:
        scenario_file.unlink()
    assert cli_run.returncode == 2
    assert normalized(path_free) in normalized(cli_run.stderr)


def test_covariance_matches_vbi_run_covariance(tmp_path):
    out = tmp_path / "out"
    cli("run", "example1", "--covariance", "--out", str(out), "--quiet")
    result = vbi.covariance(vbi.Scenario.example("example1"))
    assert result.analysis == "covariance"
    assert result.summary == json.loads((out / "summary.json").read_text())
    assert_table_matches_csv(result.envelope, out / "envelope.csv")
    assert_table_matches_csv(result.covariance, out / "covariance.csv")
    assert_table_matches_csv(result.history, out / "history.csv")
    steps = result.summary["run"]["steps"]
    assert result.envelope["mean_1"].shape == (steps + 1,) or len(result.envelope["time"]) > steps


def test_covariance_maximum_is_the_clis_maximum_csv(tmp_path):
    """Result.maximum holds maximum.csv's columns (the distribution of the maximum over
    the run): the same names in the same order, every value printing as the file's
    text; a Monte Carlo result has none."""
    out = tmp_path / "out"
    cli("run", "example2", "--covariance", "--out", str(out), "--quiet")
    result = vbi.covariance("example2")
    maximum = result.maximum
    assert_table_matches_csv(maximum, out / "maximum.csv")
    assert maximum["probe"].dtype.kind == "i" or maximum["probe"].dtype.kind == "u"
    assert maximum["level"].dtype == np.float64 and maximum["quantity"].dtype.kind == "U"
    assert set(maximum["quantity"]) == {"deflection", "moment"}
    # P(max ≤ level) is a distribution function of the level for each probe and quantity.
    for probe in np.unique(maximum["probe"]):
        for quantity in ("deflection", "moment"):
            rows = (maximum["probe"] == probe) & (maximum["quantity"] == quantity)
            assert rows.sum() == 101
            p = maximum["probability"][rows]
            assert np.all(np.diff(p) >= 0) and 0 < p[0] < p[-1] < 1
    assert vbi.run("example1", samples=2).maximum is None


def test_modes_match_vbi_modes_json():
    for name in vbi.examples():
        got = vbi.modes(vbi.Scenario.example(name))
        expected = json.loads(cli("modes", name, "--json").stdout)
        assert set(got) == {"angular_frequency", "frequency_hz"}
        assert got["angular_frequency"].tolist() == expected["angular_frequency"]
        assert got["frequency_hz"].tolist() == expected["frequency_hz"]
    # Example 2, the paper's stepped beam: 38.98 rad/s (the paper's 38.9).
    assert abs(vbi.modes(vbi.Scenario.example("example2"))["angular_frequency"][0] - 38.98) < 0.01


def test_road_profile_matches_vbi_road(tmp_path):
    path = tmp_path / "road.csv"
    cli("road", "--class", "C", "--length", "200", "--dx", "0.05", "--seed", "3", "--out", str(path))
    profile = vbi.road_profile("C", length=200.0, dx=0.05, seed=3)
    assert profile["x"].shape == profile["elevation"].shape == (4001,)
    assert_table_matches_csv({"x": profile["x"], "elevation": profile["elevation"]}, path, fixed={"x"})
    assert 0.5 * profile["theoretical_rms"] < profile["rms"] < 2.0 * profile["theoretical_rms"]
    with pytest.raises(ValueError):
        vbi.road_profile("Z")


def test_wheel_inputs_match_vbi_road_wheel_inputs(tmp_path):
    path = tmp_path / "wheels.csv"
    cli("road", "--wheel-inputs", "example1", "--seed", "5", "--out", str(path))
    inputs = vbi.wheel_inputs(vbi.Scenario.example("example1"), seed=5)
    assert list(inputs) == ["time", "wheel_1", "wheel_2"]
    assert len({len(v) for v in inputs.values()}) == 1
    text = path.read_text().splitlines()
    header, rows = text[0].split(","), [r.split(",") for r in text[1:]]
    assert header == list(inputs)
    assert [f"{t:.6f}" for t in inputs["time"]] == [r[0] for r in rows]
    for j, name in enumerate(header[1:], start=1):
        # vbi road prints every elevation with {:.9e}, zero included.
        got = [rust_e9(float(v)) if v != 0 else "0.000000000e0" for v in inputs[name]]
        assert got == [r[j] for r in rows]


def test_result_columns_are_the_engines_values():
    """The tables hold float64 arrays, and summary's R_dm is the history's maximum."""
    result = vbi.run(vbi.Scenario.example("example1_smooth"))
    deflection = result.history["deflection_1"]
    assert deflection.dtype == np.float64
    assert deflection.max() == result.summary["probes"][0]["max_dynamic_deflection"]


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    tables = vbi.run(vbi.Scenario.example("example1"), samples=10).to_pandas()
    assert set(tables) == {"history", "samples", "envelope"}
    assert isinstance(tables["history"], pd.DataFrame)
    assert list(tables["samples"].columns)[:2] == ["sample", "max_dynamic_deflection_1"]


def test_progress_callback_sees_every_sample():
    seen = []
    vbi.run(vbi.Scenario.example("example1"), samples=300, progress=lambda done, total: seen.append((done, total)))
    assert seen and seen[-1] == (300, 300)
    assert all(total == 300 for _, total in seen)


def test_gil_is_released_during_a_run():
    """Another Python thread keeps running while a Monte Carlo run computes."""
    ticks = 0
    stop = threading.Event()

    def count():
        nonlocal ticks
        while not stop.is_set():
            ticks += 1
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    try:
        started = time.perf_counter()
        vbi.run(vbi.Scenario.example("example1"), samples=20000)
        elapsed = time.perf_counter() - started
    finally:
        stop.set()
        counter.join()
    # The counter ticks about once a millisecond whenever it can take the GIL.
    assert ticks > 0.2 * elapsed * 1000, f"{ticks} ticks in {elapsed:.3f} s"


def test_keyboard_interrupt_stops_a_monte_carlo_run():
    """SIGINT during a Monte Carlo run of 2 million samples (about 30 s) raises
    KeyboardInterrupt; the run stops within about half a second (measured: printed)."""
    scenario = vbi.Scenario.example("example1")
    sent = {}

    def interrupt():
        sent["at"] = time.perf_counter()
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(1.0, interrupt)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            vbi.run(scenario, samples=2_000_000)
        stopped = time.perf_counter()
    finally:
        timer.cancel()
    latency = stopped - sent["at"]
    print(f"KeyboardInterrupt {latency * 1e3:.0f} ms after SIGINT")
    # Generous bound for a loaded 2-core machine; the design's bound is 50 ms + one block.
    assert latency < 2.0, f"stopped {latency:.2f} s after SIGINT"
    # The package still works afterwards.
    assert vbi.run(scenario, samples=2).summary["samples"] == 2


def test_scenario_repr_and_name():
    s = vbi.Scenario.example("example3")
    assert s.name == "example3" and s.origin == "example3 (built-in)"
    assert re.match(r"Scenario\(name=\"example3\"", repr(s))


def test_run_takes_a_name_or_a_path_as_the_command_does():
    by_name = vbi.run("example1_smooth").summary
    by_path = vbi.run(ROOT / "examples" / "example1_smooth.toml").summary
    assert by_name == vbi.run(vbi.Scenario.example("example1_smooth")).summary
    # Only the name differs: the file's stem against the example's name (both "example1_smooth").
    assert by_path == by_name


def test_several_vehicles_from_python():
    """[[vehicles]] through the package: an override reaches an entry by its index, the
    history holds every vehicle's position_k, and the convoy's follower starts `spacing`
    behind its leader (docs/traffic.md)."""
    scenario = vbi.Scenario.example("example4").with_overrides({"vehicles[0].convoy.spacing": 20.0})
    result = vbi.run(scenario, samples=1)
    names = [v["name"] for v in result.summary["vehicles"]]
    assert names == ["convoy 1", "convoy 2", "oncoming"]
    assert result.summary["static_reference"] == "all vehicles, every step"
    h = result.history
    assert abs(h["position_1"][0] - h["position_2"][0] - 20.0) < 1e-12
    # The oncoming truck drives in -x from x = 80 m at 10 m/s.
    assert abs(h["position_3"][200] - (80.0 - 10.0 * h["time"][200])) < 1e-9
    with pytest.raises(vbi.ScenarioError, match="no `\\[\\[vehicles\\]\\]` entry 7"):
        vbi.Scenario.example("example4").with_overrides({"vehicles[7].lane": 3})
