"""Type stubs of the vbi package (SI units: m, kg, N, s, rad; deflection positive down)."""

import os

from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Progress = Union[bool, None, Callable[[int, int], Any]]
OverrideValue = Union[bool, int, float, str, List[Any], Dict[str, Any]]

class ScenarioError(ValueError):
    """A scenario the CLI refuses with exit code 2; str() is the CLI's diagnostic.

    Also the size limits checked before any work, as the CLI checks them: a step plan
    above ``VBI_MAX_PLAN_BYTES`` (``key == "solver.time_step"``), a road profile of too
    many points (``road.grid_step``), a ``[sweep]`` of more than 10 000 cells
    (``key == "sweep"``), a study above ``VBI_MAX_SAMPLE_STEPS`` or above the memory
    available (``VBI_MEMORY_AVAILABLE``; key None), a scenario file above 16 MiB."""

    key: Optional[str]
    """Dotted key path of the offending value, e.g. ``bridge.spans[1]``."""
    line: Optional[int]
    """1-based line of the value in the scenario text (None for an override)."""
    column: Optional[int]
    """1-based column (characters) of the value."""
    message: str
    """The CLI's one-line message."""
    help: Optional[str]
    kind: Optional[str]
    origin: Optional[str]

class PhysicalError(ValueError):
    """A valid scenario whose model fails a physical check (R_sm too small, a run that never ends, …)."""

class SimulationError(RuntimeError):
    """A failure at run time (non-finite state or results)."""

class Scenario:
    """A validated scenario: its text, its origin and the overrides applied."""

    @staticmethod
    def from_file(path: Union[str, "os.PathLike[str]"]) -> Scenario:
        """Read (a regular file of at most 16 MiB) and validate; ScenarioError otherwise."""
    @staticmethod
    def from_toml(text: str, origin: str = "scenario.toml", base_dir: Optional[str] = None) -> Scenario: ...
    @staticmethod
    def example(name: str) -> Scenario: ...
    def with_overrides(self, overrides: Mapping[str, OverrideValue]) -> Scenario:
        """Dotted keys as the CLI's sweep axes ("motion.initial_speed": m/s, "road.class", …)."""
    def sweep_cells(self) -> List[Dict[str, OverrideValue]]:
        """The [sweep] grid's cells in `vbi sweep`'s order ({dotted path: value}); [] without one.

        ScenarioError (key "sweep") for a grid of more than 10 000 cells."""
    @property
    def name(self) -> str: ...
    @property
    def origin(self) -> str: ...
    @property
    def text(self) -> str: ...
    @property
    def effective_text(self) -> str: ...
    @property
    def overrides(self) -> List[Tuple[str, str]]: ...

class Result:
    analysis: str
    """"single", "monte_carlo" or "covariance"."""
    summary: Dict[str, Any]
    """summary.json as a dict."""
    history: Dict[str, npt.NDArray[np.float64]]
    """history.csv's columns (sample 0): time (s), front_axle_position (m), speed (m/s), deflection_k (m), moment_k (N·m), contact_force_j (N), elevation_j (m), the DOFs, acceleration_k (m/s², down)"""
    samples: Optional[Dict[str, np.ndarray]]
    """samples.csv's columns (Monte Carlo)."""
    envelope: Optional[Dict[str, npt.NDArray[np.float64]]]
    """envelope.csv's columns: time (s), mean_k, std_k (m), front_axle_position (m)."""
    covariance: Optional[Dict[str, npt.NDArray[np.float64]]]
    """covariance.csv's columns (covariance runs)."""
    maximum: Optional[Dict[str, np.ndarray]]
    """maximum.csv's columns (covariance runs): probe (int, 1-based), position (m), quantity (str: "deflection", m, or "moment", N·m), method (str: "rice-markov" or "rice-poisson"), level (m or N·m), probability (P(max over the run ≤ level)), impact_factor (I at that level)."""
    TABLES: Tuple[str, ...]
    def to_pandas(self) -> Dict[str, Any]: ...

def examples() -> List[str]: ...
def run(
    scenario: Union[Scenario, str, "os.PathLike[str]"],
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    progress: Progress = False,
) -> Result: ...
def covariance(scenario: Union[Scenario, str], seed: Optional[int] = None) -> Result: ...
def modes(scenario: Scenario) -> Dict[str, npt.NDArray[np.float64]]:
    """{"angular_frequency": rad/s, "frequency_hz": Hz}."""
def wheel_inputs(scenario: Scenario, seed: Optional[int] = None) -> Dict[str, npt.NDArray[np.float64]]:
    """{"time": s, "wheel_1": m (up), …} of sample 0."""
def road_profile(
    road_class: Optional[str] = None,
    length: float = 1000.0,
    dx: float = 0.05,
    seed: int = 1,
    coefficient: Optional[float] = None,
    convention: str = "iso",
    spectrum: str = "shaped",
) -> Dict[str, Any]:
    """{"x": m, "elevation": m (up), "rms": m, "theoretical_rms": m}."""
