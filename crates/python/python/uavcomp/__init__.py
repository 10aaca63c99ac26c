"""uavcomp — UAV swarms as CoMP base stations, from Python.

The Rust library itself (not a re-implementation): the network model of Fan, Wu & Xia (IEEE TWC),
its coverage/rate analysis (every route, with the paper's printed Theorem 3 as ``"paper"``), the
Monte Carlo engine (byte-identical to the ``uavcomp`` CLI for the same seed), and the formation
and tracking case studies.

Units: metres, seconds, m/s; densities per km² (``density_per_km2``); thresholds in dB; rates in
nats. Invalid keywords raise ``ValueError`` naming the parameter, its value and the valid range;
a route that cannot handle a network raises :class:`UnsupportedError`. Long calls release the GIL
and stop within a second on Ctrl-C.

>>> import uavcomp
>>> net = uavcomp.Network(density_per_km2=16, alpha=2.8)
>>> p = net.evaluator("exact").coverage([0.0])
>>> 0.8 < p[0] < 1.0
True
"""

from ._uavcomp import (
    Evaluator,
    Network,
    UnsupportedError,
    __version__,
    formation_case_study,
    simulate,
    tracking_case_study,
)

__all__ = [
    "Evaluator",
    "Network",
    "UnsupportedError",
    "__version__",
    "formation_case_study",
    "simulate",
    "tracking_case_study",
    "to_pandas",
]


def to_pandas(columns):
    """A pandas DataFrame from a dict of equal-length columns (e.g. a study's result).

    pandas is optional: this raises ``ImportError`` with a hint if it is not installed.
    """
    try:
        import pandas as pd
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("to_pandas needs pandas: pip install pandas") from e
    return pd.DataFrame({k: v for k, v in columns.items()})
