"""vbi — vehicle–bridge interaction under random road roughness, from Python.

The numerics are the vbi Rust library's, called directly (not through the ``vbi``
command): a :class:`Scenario` is read and validated as ``vbi run`` reads it, :func:`run`
runs it (one run, one random sample, or a Monte Carlo study) and returns a
:class:`Result` whose ``summary`` is what ``summary.json`` holds and whose ``history``,
``samples`` and ``envelope`` are the columns of the CSV files as NumPy arrays of the
engine's own float64 values (the files print them rounded to 10 significant digits).

Units are SI throughout: m, kg, N, s, rad; frequencies in rad/s unless a name ends in
``_hz``; deflection positive down, moment sagging positive, elevation positive up.

Before any heavy work the package makes the checks the command makes
(docs/robustness.md, "Size limits"): a scenario whose step plan would need more memory
than ``VBI_MAX_PLAN_BYTES`` (default 4 GB; ``solver.time_step`` too small), a study
above ``VBI_MAX_SAMPLE_STEPS`` sample-steps or above the memory available
(``VBI_MEMORY_AVAILABLE``, else MemAvailable), a ``[sweep]`` grid of more than 10 000
cells, or a scenario file above 16 MiB is refused with :class:`ScenarioError` (the
command's exit code 2; ``.key`` names the key, e.g. ``solver.time_step``, when one key
is to blame).

Computation releases the GIL; Ctrl-C (KeyboardInterrupt) stops a Monte Carlo run
within about 50 ms plus the blocks of 64 samples in flight.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Callable, ClassVar, Dict, Optional, Tuple, Union

import numpy as np

from ._vbi import (
    PhysicalError,
    Scenario,
    ScenarioError,
    SimulationError,
    __version__,
    _check,
    _run,
    examples,
    modes,
    road_profile,
)
from ._vbi import wheel_inputs as _wheel_inputs

__all__ = [
    "PhysicalError",
    "Result",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "__version__",
    "covariance",
    "examples",
    "modes",
    "road_profile",
    "run",
    "wheel_inputs",
]

Progress = Union[bool, None, Callable[[int, int], Any]]

#: The largest ``samples`` or ``seed`` a scenario can hold: its integers are TOML's,
#: signed 64-bit (2**63 - 1).
MAX_STUDY_OPTION = 2**63 - 1


def _study_option(value: Optional[int], key: str) -> Optional[int]:
    """``samples`` or ``seed`` as the engine takes it; anything else raises ScenarioError
    naming ``key`` (``road.samples`` or ``road.seed``), as ``vbi run`` exits 2 (issue 29:
    ``seed=-1`` raised a bare OverflowError, and a seed above 2**63 - 1 was clamped, so two
    different seeds gave the same roads)."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int):
        try:
            import operator

            value = operator.index(value)  # NumPy integers
        except TypeError:
            raise _option_error(key, f"`{key}` must be an integer, got {_short_repr(value)}") from None
    if not 0 <= value <= MAX_STUDY_OPTION:
        shown = str(value) if abs(value) < 10**30 else f"an integer of {value.bit_length()} bits"
        raise _option_error(
            key,
            f"`{key}` = {shown} is out of range: it is an integer from 0 to {MAX_STUDY_OPTION} "
            "(a scenario's integers are signed 64-bit)",
        )
    return value


def _short_repr(value: Any) -> str:
    """The type and the repr of `value` cut to 80 characters; the type alone when the repr
    fails (a structure too deep to repr raises RecursionError)."""
    try:
        text = repr(value)
    except Exception:  # noqa: BLE001 - any failing __repr__
        return f"a {type(value).__name__} too deep to show"
    return f"{type(value).__name__} {text[:80]}{'…' if len(text) > 80 else ''}"


def _option_error(key: str, message: str) -> ScenarioError:
    err = ScenarioError(message)
    err.key, err.line, err.column, err.help, err.kind, err.message = key, None, None, None, None, message
    return err


def wheel_inputs(scenario: Scenario, seed: Optional[int] = None) -> Dict[str, Any]:
    return _wheel_inputs(scenario, _study_option(seed, "road.seed"))


wheel_inputs.__doc__ = _wheel_inputs.__doc__


@dataclass
class Result:
    """What one ``vbi run`` gives.

    Attributes:
        analysis: ``"single"`` (one run or one sample), ``"monte_carlo"`` or
            ``"covariance"``.
        summary: summary.json as a dict (the same JSON, number for number).
        history: history.csv of sample 0: ``time`` (s), ``front_axle_position`` (m),
            ``speed`` (m/s), ``deflection_k`` (m, down), ``moment_k`` (N·m),
            ``contact_force_j`` (N), ``elevation_j`` (m, up), then every DOF (vehicle
            DOFs in m or rad, then ``mode_i``), then ``acceleration_k`` (m/s², down),
            ``shear_k`` (N), ``reaction_s`` (N, up, per support) and
            ``static_deflection_k`` (m, down).
        samples: samples.csv (Monte Carlo only, else None): ``sample``, per probe
            ``max_dynamic_deflection_k`` (m), ``impact_factor_k``,
            ``moment_impact_factor_k``, then ``lifted_off`` (bool).
        envelope: envelope.csv (Monte Carlo and covariance, else None): ``time`` (s),
            ``mean_k``, ``std_k`` (deflection, m, down) per probe,
            ``front_axle_position`` (m).
        covariance: covariance.csv (covariance runs only, else None): ``time``,
            ``front_axle_position``, ``mean_moment_k``/``std_moment_k`` (N·m),
            ``mean_contact_force_j``/``std_contact_force_j`` (N).
        maximum: maximum.csv (covariance runs only, else None): the distribution of
            the maximum over the run, one row per probe, quantity and level —
            ``probe`` (1-based, int), ``position`` (m), ``quantity`` (str:
            ``"deflection"``, m, or ``"moment"``, N·m, each in the sense of its static
            extreme), ``method`` (str: ``"rice-markov"`` or ``"rice-poisson"``,
            ``road.maximum_method``), ``level`` (m or N·m), ``probability``
            (P(max ≤ level)) and ``impact_factor`` (I at that level); 101 levels per
            probe and quantity, P from 1e-4 to 1 − 1e-6.
    """

    analysis: str
    summary: Dict[str, Any]
    history: Dict[str, np.ndarray]
    samples: Optional[Dict[str, np.ndarray]] = None
    envelope: Optional[Dict[str, np.ndarray]] = None
    covariance: Optional[Dict[str, np.ndarray]] = None
    maximum: Optional[Dict[str, np.ndarray]] = None
    TABLES: ClassVar[Tuple[str, ...]] = ("history", "samples", "envelope", "covariance", "maximum")

    def to_pandas(self) -> Dict[str, Any]:
        """The tables as pandas DataFrames (needs pandas): a dict with the keys
        ``history``, ``samples``, ``envelope``, ``covariance``, ``maximum`` for the
        tables this result has, with the CSV files' column names."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Result.to_pandas needs pandas: pip install pandas") from e
        return {
            name: pd.DataFrame(getattr(self, name))
            for name in self.TABLES
            if getattr(self, name) is not None
        }

    def __repr__(self) -> str:
        probes = self.summary.get("probes", [])
        factors = ", ".join(f"{p.get('impact_factor', float('nan')):.4f}" for p in probes)
        return (
            f"Result(analysis={self.analysis!r}, scenario={self.summary.get('scenario')!r}, "
            f"samples={self.summary.get('samples')}, impact_factor=[{factors}])"
        )


def _result(raw: Dict[str, Any]) -> Result:
    maximum = raw.get("maximum")
    if maximum is not None:
        # The text columns come as lists of str: NumPy string arrays, like the others.
        maximum = {name: np.asarray(column) for name, column in maximum.items()}
    return Result(
        analysis=raw["analysis"],
        summary=raw["summary"],
        history=raw["history"],
        samples=raw["samples"],
        envelope=raw["envelope"],
        covariance=raw["covariance"],
        maximum=maximum,
    )


def _scenario(scenario: Union[Scenario, str]) -> Scenario:
    if isinstance(scenario, Scenario):
        return scenario
    # As the command reads its SCENARIO argument: a file of that name wins over a
    # built-in example.
    if isinstance(scenario, str) and not os.path.exists(scenario) and scenario in examples():
        return Scenario.example(scenario)
    return Scenario.from_file(scenario)


def run(
    scenario: Union[Scenario, str, "os.PathLike[str]"],
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    progress: Progress = False,
) -> Result:
    """Run a scenario as ``vbi run SCENARIO [--samples N] [--seed S]`` does.

    Args:
        scenario: a :class:`Scenario`, or a built-in example's name or a file path.
        samples: Monte Carlo samples (``road.samples``; default the scenario's). More
            than 1 on a random road runs a Monte Carlo study.
        seed: seed of the random road (``road.seed``; default the scenario's).
        progress: False (default), True (a ``samples: n/N`` line on stderr), or a
            callable ``f(done, total)`` called on this thread during a Monte Carlo run.

    A scenario with ``road.analysis = "covariance"`` runs covariance propagation, as the
    CLI does. Raises ScenarioError (bad input, including a run refused before any work
    for its size: a step plan above ``VBI_MAX_PLAN_BYTES``, with ``.key ==
    "solver.time_step"``, or more memory than is available), PhysicalError (a physical check, e.g.
    no static deflection at a probe), SimulationError (a failure at run time), and
    KeyboardInterrupt on Ctrl-C.
    """
    samples, seed = _study_option(samples, "road.samples"), _study_option(seed, "road.seed")
    return _result(_run(_scenario(scenario), samples, seed, progress, False))


def covariance(scenario: Union[Scenario, str], seed: Optional[int] = None) -> Result:
    """Exact mean and covariance of the response (``vbi run SCENARIO --covariance``):
    ``summary`` with the characteristic impact factor and the distribution of the
    maximum per probe, ``envelope`` (mean/std of deflection, m), ``covariance``
    (mean/std of moment, N·m, and of contact force, N), ``maximum`` (maximum.csv: the
    law of the maximum over the run per probe and quantity — ``level`` in m or N·m,
    ``probability`` = P(max ≤ level), ``impact_factor`` at that level) and ``history``
    of sample 0. Needs a random road with a time-domain input. Makes the size checks of
    :func:`run` first (ScenarioError)."""
    return _result(_run(_scenario(scenario), None, _study_option(seed, "road.seed"), False, True))
