from typing import Any, Mapping

from ._uavcomp import (
    Evaluator as Evaluator,
    Network as Network,
    UnsupportedError as UnsupportedError,
    __version__ as __version__,
    formation_case_study as formation_case_study,
    simulate as simulate,
    tracking_case_study as tracking_case_study,
)

def study(plan: Any, out: Any = None, threads: int = 1) -> dict[str, Any]:
    """Runs a study (TOML path or dict) and returns its tables as numpy columns."""

def to_pandas(columns: Mapping[str, Any]) -> Any:
    """A pandas DataFrame from a dict of equal-length columns (pandas optional)."""
