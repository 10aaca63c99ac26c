import os
from collections.abc import Mapping
from typing import Any, Optional, Union

import numpy as np
import numpy.typing as npt

from ._uavcomp import (
    LIMITS as LIMITS,
    Channel as Channel,
    Evaluator as Evaluator,
    Network as Network,
    UnsupportedError as UnsupportedError,
    __version__ as __version__,
)

Seed = Union[int, np.integer[Any], np.random.SeedSequence]

class _Result(Mapping[str, Any]):
    def __getitem__(self, key: str) -> Any: ...
    def __getattr__(self, name: str) -> Any: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self, path: Optional[Union[str, os.PathLike[str]]] = None, **kwargs: Any) -> str: ...

class SimulationResult(_Result):
    network: Network
    scheme: str
    k: int
    seed: int
    thresholds_db: npt.NDArray[np.float64]
    coverage: npt.NDArray[np.float64]
    ci95: npt.NDArray[np.float64]
    rate: Optional[float]
    rate_ci95: Optional[float]
    rate_note: Optional[str]
    drops: int
    short_drop_fraction: float
    short_drop_fraction_ci95: float
    def to_dataframe(self) -> Any: ...

class StudyResult(_Result):
    coverage: dict[str, npt.NDArray[Any]]
    rate: dict[str, npt.NDArray[Any]]
    density: dict[str, npt.NDArray[Any]]
    analysis_errors: list[dict[str, Any]]
    out: str
    def to_dataframe(self, table: str = "coverage") -> Any: ...

class OptimizeResult(_Result):
    feasible: bool
    objective: dict[str, Any]
    variables: list[dict[str, Any]]
    constraints: list[dict[str, Any]]
    def to_dataframe(self) -> Any: ...

class CaseStudyResult(_Result):
    t: npt.NDArray[np.float64]
    uav: npt.NDArray[np.int64]
    x: npt.NDArray[np.float64]
    v: npt.NDArray[np.float64]
    ex: npt.NDArray[np.float64]
    ev: npt.NDArray[np.float64]
    offsets: npt.NDArray[np.float64]
    velocity_settling_s: float
    def to_dataframe(self, table: str = "trajectory") -> Any: ...

def simulate(
    net: Network,
    scheme: str = "proposed",
    thresholds_db: Optional[npt.ArrayLike] = None,
    drops: int = 200_000,
    seed: Seed = 1,
    threads: int = 1,
) -> SimulationResult: ...
def study(plan: Any, out: Optional[Union[str, os.PathLike[str]]] = None, threads: int = 1) -> StudyResult: ...
def optimize(problem: Any, out: Optional[Union[str, os.PathLike[str]]] = None, threads: int = 1) -> OptimizeResult: ...
def formation_case_study(seed: Seed = 1, dt_out: float = 1.0) -> CaseStudyResult: ...
def tracking_case_study(seed: Seed = 1, dt_out: float = 0.02) -> CaseStudyResult: ...
def to_pandas(columns: Any) -> Any: ...
