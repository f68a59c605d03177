"""The size limits (docs/robustness.md, "Size limits"): the Python package refuses,
before any heavy work, what the `vbi` command refuses — with vbi.ScenarioError, the
command's message, and the same environment variables (VBI_MAX_PLAN_BYTES,
VBI_MEMORY_AVAILABLE). The command is $VBI_CLI (scripts/test.sh sets it), else
target/release/vbi.
"""

from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path

import pytest

import vbi

ROOT = Path(__file__).resolve().parents[3]
CLI = os.environ.get("VBI_CLI", str(ROOT / "target" / "release" / "vbi"))
EXAMPLE1 = ROOT / "examples" / "example1.toml"


def cli(*args: str, env=None) -> subprocess.CompletedProcess:
    if not Path(CLI).exists():
        pytest.fail(f"the vbi command is not built at {CLI} (cargo build --release -p vbi-cli)")
    return subprocess.run([CLI, *args], capture_output=True, text=True, env=env)


def tiny_step_file(tmp_path: Path) -> Path:
    """Example 1 with `solver.time_step = 1e-9` s: about 3e9 steps, a step plan of
    hundreds of GB."""
    text = EXAMPLE1.read_text().replace("time_step = 0.005 ", "time_step = 1e-9  ")
    assert "time_step = 1e-9" in text
    path = tmp_path / "tiny_step.toml"
    path.write_text(text)
    return path


def flat(text: str) -> str:
    """A diagnostic's words on one line: the command wraps its message (with `│` at the
    start of continued lines)."""
    lines = [line.strip() for line in text.splitlines()]
    return " ".join(" ".join(line[1:] if line[:1] in ("×", "│") else line for line in lines).split())


def line_of(path: Path, needle: str) -> int:
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if needle in line)


def test_tiny_time_step_is_refused_before_computing(tmp_path):
    """A tiny `solver.time_step` makes vbi.run (and vbi.covariance) raise ScenarioError
    at once — well under a second, no step plan built — with the key, its line and
    column in the file, the value and the cap in the message; the command refuses the
    same scenario (exit code 2) with the same message."""
    path = tiny_step_file(tmp_path)
    scenario = vbi.Scenario.from_file(path)
    for call in (lambda: vbi.run(scenario), lambda: vbi.run(scenario, samples=1), lambda: vbi.covariance(scenario)):
        start = time.perf_counter()
        with pytest.raises(vbi.ScenarioError) as caught:
            call()
        elapsed = time.perf_counter() - start
        assert elapsed < 0.5, f"refused after {elapsed:.2f} s"
        e = caught.value
        assert e.key == "solver.time_step"
        assert e.line == line_of(path, "time_step = 1e-9")
        # The span is the key = value pair, as the command underlines it.
        assert e.column == path.read_text().splitlines()[e.line - 1].index("time_step") + 1
        assert "`solver.time_step` = 1e-9 s gives" in e.message
        assert "above the cap of 4.00 GB" in e.message
        assert "VBI_MAX_PLAN_BYTES" in e.help
    result = cli("check", str(path))
    assert result.returncode == 2, result.stderr
    assert e.message in flat(result.stderr), result.stderr


def test_tiny_time_step_as_an_override_is_refused():
    """The same check for a value set by an override: key `solver.time_step`, no line."""
    scenario = vbi.Scenario.example("example1").with_overrides({"solver.time_step": 1e-9})
    with pytest.raises(vbi.ScenarioError) as caught:
        vbi.run(scenario)
    assert caught.value.key == "solver.time_step"
    assert "above the cap of" in caught.value.message


def test_max_plan_bytes_lowers_the_cap(monkeypatch):
    """VBI_MAX_PLAN_BYTES replaces the 4 GB cap, as for the command: 1000 bytes makes
    Example 1 (as given, time_step = 0.005 s) refuse in vbi.run, vbi.covariance and
    vbi.wheel_inputs; without it Example 1 passes the check."""
    scenario = vbi.Scenario.example("example1")
    monkeypatch.setenv("VBI_MAX_PLAN_BYTES", "1000")
    for call in (
        lambda: vbi.run(scenario, samples=1),
        lambda: vbi.covariance(scenario),
        lambda: vbi.wheel_inputs(scenario),
    ):
        with pytest.raises(vbi.ScenarioError) as caught:
            call()
        assert caught.value.key == "solver.time_step"
        assert "`solver.time_step` = 0.005 s gives" in caught.value.message
        assert "above the cap of 0.0 MB" in caught.value.message
    result = cli("check", "example1", env={**os.environ, "VBI_MAX_PLAN_BYTES": "1000"})
    assert result.returncode == 2
    assert caught.value.message in flat(result.stderr), result.stderr
    monkeypatch.delenv("VBI_MAX_PLAN_BYTES")
    assert vbi.run(scenario, samples=1).analysis == "single"


def test_memory_available_refuses_a_study(monkeypatch):
    """VBI_MEMORY_AVAILABLE stands for a small machine, as for the command: with 2 MB
    "available", a Monte Carlo study of Example 1 whose per-sample records need more is
    refused before running, with the figures in the message (ScenarioError, no key:
    several keys can lower it), as `vbi run --samples 100000` refuses it; one run, which
    fits, still runs."""
    monkeypatch.setenv("VBI_MEMORY_AVAILABLE", "2e6")
    start = time.perf_counter()
    with pytest.raises(vbi.ScenarioError) as caught:
        vbi.run("example1", samples=100_000)
    assert time.perf_counter() - start < 0.5
    e = caught.value
    assert e.key is None
    assert "the run would need about" in e.message
    assert "100000 samples at" in e.message
    assert "but only 2.0 MB is available" in e.message
    assert "lower `road.samples`" in e.message
    result = cli("run", "example1", "--samples", "100000", env={**os.environ, "VBI_MEMORY_AVAILABLE": "2e6"})
    assert result.returncode == 2
    assert "100000 samples at" in flat(result.stderr) and "but only 2.0 MB is available" in flat(result.stderr)
    assert vbi.run("example1", samples=1).analysis == "single"


def test_road_profile_memory_is_checked(monkeypatch):
    """vbi.road_profile bounds its memory as `vbi road` does: a profile whose elevations
    and positions need more than VBI_MEMORY_AVAILABLE is refused (ValueError, as for its
    other arguments) before it is generated."""
    monkeypatch.setenv("VBI_MEMORY_AVAILABLE", "1e6")
    with pytest.raises(ValueError, match="but only 1.0 MB is available.*lower length or raise dx"):
        vbi.road_profile("A", length=10_000.0, dx=0.05)
    monkeypatch.delenv("VBI_MEMORY_AVAILABLE")
    assert len(vbi.road_profile("A", length=100.0, dx=0.05)["x"]) == 2001


def test_too_large_scenario_file_is_refused_unread(tmp_path):
    """A scenario file above the 16 MiB limit is refused by Scenario.from_file (and
    vbi.run of its path) from its length, before it is read (a sparse file of 17 MiB:
    nothing is written or read), as the command refuses it."""
    path = tmp_path / "huge.toml"
    with open(path, "wb") as f:
        f.truncate(17 << 20)
    for call in (lambda: vbi.Scenario.from_file(path), lambda: vbi.run(str(path))):
        start = time.perf_counter()
        with pytest.raises(vbi.ScenarioError) as caught:
            call()
        assert time.perf_counter() - start < 0.5
        assert "cannot read scenario file" in caught.value.message
        assert "17.0 MiB long, above the limit of 16.0 MiB" in caught.value.message
        assert caught.value.key is None
    result = cli("check", str(path))
    assert result.returncode == 2
    assert "17.0 MiB long, above the limit of 16.0 MiB" in flat(result.stderr)


def over_limit_sweep(tmp_path: Path) -> Path:
    """Example 1 with a [sweep] of 101 × 100 = 10 100 cells (the limit is 10 000)."""
    speeds = ", ".join(f"{5 + 0.1 * i:.1f}" for i in range(101))
    accelerations = ", ".join(f"{0.01 * (i + 1):.2f}" for i in range(100))
    text = EXAMPLE1.read_text() + (
        f"\n[sweep]\nmotion.initial_speed = [{speeds}]\nmotion.acceleration = [{accelerations}]\n"
    )
    path = tmp_path / "big_sweep.toml"
    path.write_text(text)
    return path


def test_sweep_over_the_cell_limit_is_refused(tmp_path):
    """A [sweep] over the 10 000-cell limit is refused before its cells are listed or
    any cell is built: Scenario.from_file raises ScenarioError with key "sweep", the
    line of the [sweep] table and the command's message (`vbi sweep` refuses it, exit
    code 2, the same words, and writes nothing)."""
    path = over_limit_sweep(tmp_path)
    start = time.perf_counter()
    with pytest.raises(vbi.ScenarioError) as caught:
        vbi.Scenario.from_file(path)
    assert time.perf_counter() - start < 0.5
    e = caught.value
    assert e.key == "sweep"
    assert e.line == line_of(path, "[sweep]")
    assert e.message.startswith("[sweep] has 10100 cells (101 × `motion.initial_speed`, 100 × `motion.acceleration`)")
    assert "above the limit of 10000" in e.message
    result = cli("sweep", str(path), "--out", str(tmp_path / "out"))
    assert result.returncode == 2
    assert e.message in flat(result.stderr), result.stderr
    assert not (tmp_path / "out").exists()


def test_distributed_refuses_before_submitting(tmp_path):
    """vbi.distributed.monte_carlo and vbi.distributed.sweep make vbi.run's checks on the
    calling side: a refused study or grid raises ScenarioError without the client ever
    being asked to run anything (a client that fails on any use stands for the
    cluster)."""
    import vbi.distributed as vd

    class NoCluster:
        def __getattr__(self, name):
            raise AssertionError(f"the client was used ({name}) for a refused study")

    tiny = vbi.Scenario.from_file(tiny_step_file(tmp_path))
    with pytest.raises(vbi.ScenarioError) as caught:
        vd.monte_carlo(tiny, 128, NoCluster())
    assert caught.value.key == "solver.time_step"
    # A small grid whose cells' step plans are over the cap.
    grid = tiny.text + "\n[sweep]\nmotion.initial_speed = [10.0, 12.0]\n"
    with pytest.raises(vbi.ScenarioError) as caught:
        vd.sweep(vbi.Scenario.from_toml(grid), NoCluster())
    assert caught.value.key == "solver.time_step"


def test_issue_29_hostile_override_values_raise_scenario_error_not_a_crash():
    """Issue 29: a self-referential list, a list 8 000 deep or a dict 100 000 deep as an
    override value killed the interpreter (SIGSEGV in the conversion to TOML); a huge
    integer raised a bare OverflowError. Each now raises ScenarioError naming its key."""
    scenario = vbi.Scenario.example("example1")
    looped = [1.0]
    looped.append(looped)
    deep_list: list = [1.0]
    for _ in range(8_000):
        deep_list = [deep_list]
    deep_dict: dict = {"x": 1.0}
    for _ in range(100_000):
        deep_dict = {"x": deep_dict}
    for value in [looped, deep_list, deep_dict, 2**70]:
        with pytest.raises(vbi.ScenarioError) as info:
            scenario.with_overrides({"output.probes": value})
        assert info.value.key == "output.probes", info.value
        assert isinstance(info.value, ValueError)


def test_issue_29_from_toml_has_the_cli_size_limit():
    """Issue 29: Scenario.from_toml had no size cap (a 300 MB name peaked at 5 GB RSS with a
    1 GB exception message); the CLI caps scenario files at 16 MiB. Refused unparsed,
    with a short message."""
    text = EXAMPLE1.read_text().replace('name = "example1"', 'name = "' + "x" * (17 << 20) + '"')
    with pytest.raises(vbi.ScenarioError) as info:
        vbi.Scenario.from_toml(text)
    assert "limit" in str(info.value) and len(str(info.value)) < 1000


def test_issue_29_seed_and_samples_out_of_range_raise_scenario_error():
    """Issue 29, item 12: a seed above 2**63 - 1 was clamped to it, so ``seed=2**63`` and
    ``seed=2**63 + 5`` gave the same roads; ``seed=-1`` raised a bare OverflowError. Each
    is refused with ScenarioError naming ``road.seed`` (the CLI's exit 2), before any work;
    the largest seed a scenario holds, 2**63 - 1, still runs."""
    scenario = vbi.Scenario.example("example1")
    for seed in [2**63, 2**63 + 5, 2**64, 2**200, -1, 1.5, "7"]:
        with pytest.raises(vbi.ScenarioError) as info:
            vbi.run(scenario, seed=seed)
        assert info.value.key == "road.seed", (seed, info.value)
        assert "road.seed" in str(info.value) and len(str(info.value)) < 300
    with pytest.raises(vbi.ScenarioError) as info:
        vbi.wheel_inputs(scenario, seed=2**63)
    assert info.value.key == "road.seed"
    with pytest.raises(vbi.ScenarioError) as info:
        vbi.run(scenario, samples=2**64)
    assert info.value.key == "road.samples"
    assert vbi.wheel_inputs(scenario, seed=2**63 - 1)["time"].size > 0


def test_issue_29_fuzzed_override_keys_and_values_raise_scenario_error():
    """Issue 29 (fuzz/with_overrides.py, its first run: 3 502 findings in 20 112 inputs):
    a non-str key (``{5: 1.0}``), a non-str key of a table value, a string with a lone
    surrogate raised TypeError or UnicodeEncodeError; ``samples=`` a list 12 000 deep
    raised RecursionError while its repr was written; a 100 000-character key or value
    gave a 100 kB message. Each now raises ScenarioError, with a message under 2 000
    characters."""
    scenario = vbi.Scenario.example("example1")
    deep: list = [1]
    for _ in range(12_000):
        deep = [deep]
    cases = [
        lambda: scenario.with_overrides({5: 1.0}),
        lambda: scenario.with_overrides({"road.class": {1: "C"}}),
        lambda: scenario.with_overrides({"road.class": "\ud800"}),
        lambda: scenario.with_overrides({"a" * 100_000: 1.0}),
        lambda: scenario.with_overrides({"bridge.I": "x" * 100_000}),
        lambda: vbi.run(scenario, samples=deep),
        lambda: vbi.wheel_inputs(scenario, seed=deep),
    ]
    for i, case in enumerate(cases):
        with pytest.raises(vbi.ScenarioError) as info:
            case()
        assert len(str(info.value)) < 2000, (i, len(str(info.value)))
