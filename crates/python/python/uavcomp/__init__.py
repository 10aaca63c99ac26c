"""uavcomp — UAV swarms as CoMP base stations, from Python.

The Rust library itself (not a re-implementation): the network model of Fan, Wu & Xia (IEEE TWC)
with its air-to-ground channels (:class:`Channel`), its coverage/rate analysis (every analysis,
with the paper's printed Theorem 3 as ``"paper"``), the Monte Carlo engine (byte-identical to the
``uavcomp`` CLI for the same seed), studies, and the formation and tracking case studies.

Units: metres, seconds, m/s; densities per km² (``density_per_km2``); thresholds in dB; rates in
nats. Evaluations broadcast like numpy ufuncs (scalar in, scalar out; any shape in, the same
shape out). A value outside its range raises ``ValueError`` naming the parameter, its value and
the valid range; a value of the wrong type (bool, str, complex, a masked array) ``TypeError``;
an analysis that cannot evaluate a network :class:`UnsupportedError` (a ``ValueError``); a
missing study file ``FileNotFoundError``. Long calls release the GIL and stop within a second
on Ctrl-C. :class:`Network` and :class:`Channel` pickle, compare and hash by value.

>>> import uavcomp
>>> net = uavcomp.Network(density_per_km2=16, alpha=2.8)
>>> p = net.evaluator("exact").coverage(0.0)
>>> 0.8 < p < 1.0
True
"""

import numpy as _np

import json as _json

from ._results import CaseStudyResult, OptimizeResult, SimulationResult, StudyResult
from ._uavcomp import (
    LIMITS,
    Channel,
    Evaluator,
    Network,
    UnsupportedError,
    __version__,
)
from . import _uavcomp

__all__ = [
    "CaseStudyResult",
    "Channel",
    "Evaluator",
    "LIMITS",
    "Network",
    "OptimizeResult",
    "SimulationResult",
    "StudyResult",
    "UnsupportedError",
    "__version__",
    "formation_case_study",
    "optimize",
    "simulate",
    "study",
    "to_pandas",
    "tracking_case_study",
]


def simulate(net, scheme="proposed", thresholds_db=None, drops=200_000, seed=1, threads=1):
    """Monte Carlo simulation of one CoMP scheme on a network.

    The engine of the ``uavcomp`` CLI (``uavcomp eval``): the same numbers, bit for bit, for the
    same inputs and seed, whatever ``threads``.

    Parameters
    ----------
    net : Network
        The network (its k is the CoMP set size of the proposed scheme).
    scheme : str, default "proposed"
        ``"proposed"`` (the k nearest UAVs, k the network's), ``"without"`` (k = 1),
        ``"delaunay"`` (the 3 UAVs of the Delaunay triangle), or the baselines
        ``"conventional"`` / ``"nearest3d"`` (n = the network's k) and
        ``"conventional<n>"`` / ``"nearest3d<n>"``. ``"proposed<k>"`` is accepted only if k
        equals the network's k.
    thresholds_db : array_like of float, optional
        SIR thresholds in dB: a scalar or a 1-d sequence of 1 to 1000 values, each within
        ±200 dB (the CLI's limits). Default [-10, -5, 0, 5, 10].
    drops : int, default 200000
        Monte Carlo drops, in [1, 10**12].
    seed : int or numpy.random.SeedSequence, default 1
        Seed of the per-chunk random streams, in [0, 2**63 - 1] (the CLI's range). A
        SeedSequence ``ss`` is mapped to ``int(ss.generate_state(1, numpy.uint64)[0]) &
        (2**63 - 1)`` (``SimulationResult.seed`` reports it), so spawned children give
        independent, reproducible runs.
    threads : int, default 1
        Worker threads, in [1, 1024]; the result does not depend on it. More than the
        machine's CPUs warns (``RuntimeWarning``): it only slows the run.

    Returns
    -------
    SimulationResult
        coverage and ci95 (Wilson 95 % half-widths) per threshold, rate and rate_ci95 (nats;
        None with ``rate_note`` where the rate is undefined), the short-drop fraction, drops,
        scheme, k, seed; ``to_dataframe()`` and ``to_json()``.

    Raises
    ------
    ValueError
        A value outside its range (drops, seed, threads, thresholds), an unknown scheme, or
        ``proposed<k>`` with a k other than the network's.
    TypeError
        A value of the wrong type (bool, float for an integer, str for a number, a masked
        array).
    KeyboardInterrupt
        Ctrl-C (within a second).

    Examples
    --------
    >>> import uavcomp
    >>> sim = uavcomp.simulate(uavcomp.Network(k=2), drops=4096, seed=1)
    >>> sim.k, sim.coverage.shape
    (2, (5,))
    """
    data = _uavcomp._simulate(net, scheme, thresholds_db, drops, seed, threads)
    data["network"] = net
    return SimulationResult(data)


def study(plan, out=None, threads=1):
    """Runs a study: a sweep over any parameters, as ``uavcomp study`` does.

    Parameters
    ----------
    plan : str, os.PathLike or dict
        A TOML study file's path, or the same structure as a dict (``docs/studies.md``).
    out : str or os.PathLike, optional
        The study's folder; default a folder named after the study's id in the temporary
        directory, so that a rerun resumes.
    threads : int, default 1
        Worker threads, in [1, 1024]; the results do not depend on it.

    Returns
    -------
    StudyResult
        ``coverage`` (one row per point and threshold), ``rate`` (if the study wants the
        rate), ``density`` (with ``[outputs.density]``) as dicts of numpy columns — integer
        columns (point, k, drops, seed, counts) int64, other numbers float64 (an empty cell,
        no analysis for that point, NaN), text columns str arrays —, ``analysis_errors`` and
        ``out``; ``to_dataframe(table)`` and ``to_json()``.

    Raises
    ------
    FileNotFoundError
        ``plan`` names a file that does not exist.
    ValueError
        An invalid study (unknown key, value out of range, a folder holding another study).
    TypeError
        ``plan`` is neither a path nor a dict.
    KeyboardInterrupt
        Ctrl-C: the parts already written stay; a rerun computes only what is missing.
    """
    res = _uavcomp._study(plan, out, threads)
    for table in ("coverage", "rate", "density"):
        if table in res:
            res[table] = {
                k: (v if isinstance(v, _np.ndarray) else _np.asarray(v, dtype=str))
                for k, v in res[table].items()
            }
    return StudyResult(res)


def optimize(problem, out=None, threads=1):
    """Finds the network design that optimises an objective under constraints, as
    ``uavcomp optimize`` does (the same code path: the same optimum, bit for bit).

    Parameters
    ----------
    problem : str, os.PathLike or dict
        A TOML problem file's path, or the same structure as a dict (``docs/design.md``):
        ``fixed`` (scenario keys), ``variable`` (a list of ``{"name", "bounds": [lo, hi]}``),
        ``objective`` (``{"maximise": "coverage", "threshold_db": 0}``, ...), ``constraint``
        (a list of ``{"quantity": "coverage", "threshold_db", "at_least"}`` or
        ``{"quantity": "rate", "at_least"}`` in nats), ``optimizer``, ``verify``.
    out : str or os.PathLike, optional
        The run's folder (optimum.json, CSVs, plots, REPORT.md); default a folder named after
        the problem's hash in the temporary directory.
    threads : int, default 1
        Worker threads, in [1, 1024]; the results do not depend on it.

    Returns
    -------
    OptimizeResult
        ``optimum.json`` as a read-only mapping: ``feasible``, ``objective`` (name, sense,
        label, unit, value), ``variables`` (name, unit, value, lo, hi, log), ``constraints``,
        ``optimizer`` (method, evaluations, iterations), ``sensitivity``, ``simulation`` (the
        Monte Carlo check with its 95 % intervals), ``scenario``, ``files``, ``run``.
        An infeasible problem is an answer (``feasible`` False, the least shortfall), not an
        error.

    Raises
    ------
    FileNotFoundError
        ``problem`` names a file that does not exist.
    ValueError
        An invalid problem (unknown variable, empty or inverted bounds, a value out of range).
    UnsupportedError
        The analysis cannot evaluate the objective somewhere in the bounds, or an objective
        not implemented yet (the meta distribution's reliability).
    TypeError
        ``problem`` is neither a path nor a dict.
    """
    return OptimizeResult(_json.loads(_uavcomp._optimize(problem, out, threads)))


def formation_case_study(seed=1, dt_out=1.0):
    """The formation case study of Section III-C over 800 s.

    Parameters
    ----------
    seed : int or numpy.random.SeedSequence, default 1
        Seed of the drawn formation and the initial state, in [0, 2**63 - 1].
    dt_out : float, default 1.0
        Output step in s, > 0.

    Returns
    -------
    CaseStudyResult
        The long-format trajectory (t s, uav, x m, v m/s, ex m, ev m/s as (n, 3) arrays), the
        follower offsets (m) and the velocity settling time (s); ``to_dataframe()``.

    Raises
    ------
    ValueError
        ``seed`` or ``dt_out`` out of range.
    TypeError
        A value of the wrong type.
    """
    return CaseStudyResult(_uavcomp._formation_case_study(seed, dt_out))


def tracking_case_study(seed=1, dt_out=0.02):
    """The tracking case study of Section IV-C over 40 s (a zigzag UE, impulsive tracking).

    Parameters
    ----------
    seed : int or numpy.random.SeedSequence, default 1
        Seed of the drawn formation and the initial state, in [0, 2**63 - 1].
    dt_out : float, default 0.02
        Output step in s, > 0.

    Returns
    -------
    CaseStudyResult
        The trajectory as for :func:`formation_case_study`, the UE track (ue_t s, ue_x m as
        (n, 2)), the impulse count, the settling time (s) and the settling time after each
        turn (s); ``to_dataframe()``, ``to_dataframe("ue")``.

    Raises
    ------
    ValueError
        ``seed`` or ``dt_out`` out of range.
    TypeError
        A value of the wrong type.
    """
    return CaseStudyResult(_uavcomp._tracking_case_study(seed, dt_out))


def to_pandas(columns):
    """A pandas DataFrame from a dict of columns or a result object.

    Parameters
    ----------
    columns : mapping or StudyResult or SimulationResult or CaseStudyResult
        Equal-length columns, or a result (then its ``to_dataframe()``).

    Returns
    -------
    pandas.DataFrame

    Raises
    ------
    ImportError
        pandas is not installed.
    """
    if hasattr(columns, "to_dataframe"):
        return columns.to_dataframe()
    from ._results import _pandas

    return _pandas().DataFrame(dict(columns))

