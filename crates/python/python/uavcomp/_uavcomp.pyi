"""Type stubs of the extension module uavcomp._uavcomp (units in every docstring)."""

from typing import Any, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

ArrayLike = Union[npt.ArrayLike, Sequence[float]]
__version__: str

class UnsupportedError(Exception):
    """An analysis route cannot evaluate this network; the message says why."""

class Network:
    """A validated UAV network: a marked PPP of UAV base stations around the typical user.

    density_per_km2: UAV density λ (per km², > 0); alpha: path-loss exponent α (> 2 on the plane);
    m, omega: Nakagami shape (≥ 0.5) and spread Ω (> 0); k: CoMP set size (≥ 1);
    heights: (Hmin, Hmax) in m (uniform law) or one float (fixed height, m);
    radius_m: disk radius R (m), or None for the infinite plane.
    Raises ValueError naming the parameter, value and valid range.
    """

    def __init__(
        self,
        density_per_km2: float = 16.0,
        alpha: float = 2.8,
        m: float = 2.0,
        omega: float = 1.0,
        k: int = 4,
        heights: Optional[Union[float, Tuple[float, float]]] = None,
        radius_m: Optional[float] = 3000.0,
    ) -> None: ...
    @property
    def density_per_km2(self) -> float:
        """UAV density λ (per km²)."""
    @property
    def alpha(self) -> float:
        """Path-loss exponent α."""
    @property
    def m(self) -> float:
        """Nakagami shape m."""
    @property
    def omega(self) -> float:
        """Nakagami spread Ω."""
    @property
    def k(self) -> int:
        """CoMP set size k."""
    @property
    def radius_m(self) -> Optional[float]:
        """Disk radius R (m); None on the plane."""
    def evaluator(self, route: str = "best") -> "Evaluator":
        """The prepared evaluator of one route: best, exact, conditional-gamma, paper, gamma-<s>-<i>."""

class Evaluator:
    """One analysis route prepared for one network."""

    @property
    def route(self) -> str:
        """The route's name, e.g. 'exact'."""
    def coverage(self, thresholds_db: ArrayLike) -> npt.NDArray[np.float64]:
        """P(SIR > γ) at each threshold γ (dB) — `Eq: CP`."""
    def ergodic_rate(self) -> float:
        """Ergodic rate E[ln(1 + SIR)] (nats) — `Eq: ADR`."""
    def density(self, quantity: str, x: ArrayLike) -> npt.NDArray[np.float64]:
        """Density of 'signal', 'interference' (values in m^-α) or 'sir' (linear) at each x."""

class SimulationResult(TypedDict):
    thresholds_db: npt.NDArray[np.float64]
    coverage: npt.NDArray[np.float64]
    ci95: npt.NDArray[np.float64]
    rate: Optional[float]
    rate_ci95: Optional[float]
    rate_note: Optional[str]
    drops: int
    short_drop_fraction: float
    short_drop_fraction_ci95: float

def simulate(
    net: Network,
    scheme: str = "proposed",
    thresholds_db: Optional[ArrayLike] = None,
    drops: int = 200_000,
    seed: int = 1,
    threads: int = 1,
) -> SimulationResult:
    """Monte Carlo of one scheme on `net`: coverage with Wilson 95 % half-widths, rate (nats)
    with its 95 % half-width, the short-drop fraction. `proposed` uses the network's k
    (`proposed<K>` only where K equals it, else ValueError); bare `conventional` / `nearest3d`
    select the network's k UAVs. Independent of `threads`; equal to the CLI's JSON for the same
    inputs and seed. Ctrl-C stops it within a second."""

def study(study: Any, out: Any = None, threads: int = 1) -> dict[str, Any]:
    """Runs a study (TOML path or dict) as `uavcomp study` does; returns coverage / rate /
    density tables (columns as arrays or lists of str), analysis_errors (list of dicts) and
    out. Use `uavcomp.study`, which turns the str columns into numpy arrays."""

def formation_case_study(seed: int = 1, dt_out: float = 1.0) -> dict[str, Any]:
    """Section III-C over 800 s: t (s), uav, x (m), v (m/s), ex (m), ev (m/s) as long-format
    arrays ((n, 3) for vectors), offsets (m), velocity_settling_s (s)."""

def tracking_case_study(seed: int = 1, dt_out: float = 0.02) -> dict[str, Any]:
    """Section IV-C over 40 s: the trajectory as for formation_case_study, ue_t (s), ue_x (m),
    impulses, velocity_settling_s (s), turn_settling_s (s)."""

def _busy_wait(seconds: float) -> None:
    """Test helper: a GIL-free busy wait of `seconds` s that Ctrl-C interrupts."""
