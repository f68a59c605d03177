"""Monte Carlo studies on a Dask cluster, merged exactly.

A study of N samples is split into sample ranges on the engine's reduction blocks of
64 samples (docs/distributed.md). Each range runs as one Dask task on any worker; the
parts come back as plain bytes and strings and are merged by the same block-order
reduction as one run, so the result equals ``vbi.run(scenario, samples=N)`` bit for bit,
whatever the cluster, the chunk size or the order in which the tasks finish.

Both functions make the checks ``vbi.run`` makes (the command's size limits) on the
calling side before submitting any task: a study or a cell that ``vbi.run`` would
refuse raises :class:`vbi.ScenarioError` here, with nothing sent to the cluster.

Dask is optional: ``pip install vbi[dask]`` (or ``dask distributed``).
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Union

from . import Result, Scenario, _result, _scenario, _study_option
from ._vbi import _check, _merge, _run_part

__all__ = ["monte_carlo", "sweep", "BLOCK"]

#: The engine's reduction block: sample ranges start on multiples of it.
BLOCK = 64


def _ranges(samples: int, chunk: int) -> List[tuple]:
    chunk = max(BLOCK, (int(chunk) // BLOCK) * BLOCK)
    return [(a, min(a + chunk, samples)) for a in range(0, samples, chunk)]


def _part(text: str, origin: str, samples: int, start: int, end: int, seed: Optional[int]) -> Dict[str, Any]:
    # Runs on a worker: the scenario travels as its effective text (its overrides
    # applied); a Scenario object holds native state and is rebuilt where it is used.
    return _run_part(Scenario.from_toml(text, origin), samples, start, end, seed)


def monte_carlo(
    scenario: Union[Scenario, str],
    samples: int,
    client: Any,
    chunk: int = 4096,
    seed: Optional[int] = None,
) -> Result:
    """Run an N-sample Monte Carlo study as Dask tasks and merge it exactly.

    Args:
        scenario: a :class:`vbi.Scenario`, or a built-in example's name or a file path.
        samples: N, the samples of the whole study (≥ 2).
        client: a ``dask.distributed.Client``.
        chunk: samples per task, rounded down to a multiple of 64 (at least 64).
        seed: the road's seed, as ``vbi run --seed`` (default: the scenario's).

    Returns:
        The :class:`vbi.Result` that ``vbi.run(scenario, samples=samples, seed=seed)``
        returns, bit for bit.

    Raises :class:`vbi.ScenarioError` before submitting any task for a study that
    ``vbi.run`` refuses (its step plan, samples × steps or memory over the limits).
    """
    scenario = _scenario(scenario)
    if int(samples) < 2:
        raise ValueError(f"a Monte Carlo study needs at least 2 samples, got {samples}")
    samples = _study_option(int(samples), "road.samples")
    seed = _study_option(seed, "road.seed")
    # The whole study's checks, as `vbi run --sample-range` makes them, before any task.
    _check(scenario, samples, seed)
    text, origin = scenario.effective_text, scenario.origin
    futures = [
        client.submit(_part, text, origin, samples, a, b, seed, pure=False)
        for a, b in _ranges(samples, chunk)
    ]
    parts = client.gather(futures)
    return _result(_merge(scenario, samples, parts, seed))


def _cell(text: str, origin: str, overrides: Dict[str, Any]) -> Dict[str, Any]:
    from . import run

    return run(Scenario.from_toml(text, origin).with_overrides(overrides)).summary


def sweep(scenario: Union[Scenario, str], client: Any) -> List[Dict[str, Any]]:
    """Run every cell of the scenario's ``[sweep]`` grid as a Dask task.

    Returns one dict per cell, in the grid's order: ``{"cell": {path: value},
    "summary": summary.json of that cell}`` (each as ``vbi.run`` of the scenario with
    the cell's overrides gives it).

    Raises :class:`vbi.ScenarioError` before submitting any task for a grid of more than
    10 000 cells (``.key == "sweep"``) or a cell that ``vbi.run`` refuses (its step plan,
    samples × steps or memory over the limits). Each cell runs as its own task, so the
    step plans are not held together: the cap on their sum that ``vbi sweep`` adds
    (one process holds them all) does not apply.
    """
    scenario = _scenario(scenario)
    cells = scenario.sweep_cells()
    for cell in cells:
        _check(scenario.with_overrides(cell))
    text, origin = scenario.effective_text, scenario.origin
    futures = [client.submit(_cell, text, origin, cell, pure=False) for cell in cells]
    return [{"cell": cell, "summary": s} for cell, s in zip(cells, client.gather(futures))]
