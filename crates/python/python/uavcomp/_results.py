"""Result objects of :func:`uavcomp.simulate`, :func:`uavcomp.study`, :func:`uavcomp.optimize`
and the case studies.

Each is a read-only mapping (``res["coverage"]`` as before) with attribute access
(``res.coverage``), ``to_dataframe()`` (tidy: one row per observation, pandas optional) and
``to_json()`` / ``to_dict()`` (plain lists and numbers: ``json.dumps(res.to_dict())`` works).
"""

import json
from collections.abc import Mapping

import numpy as np

__all__ = ["SimulationResult", "StudyResult", "CaseStudyResult", "OptimizeResult"]


def _pandas():
    try:
        import pandas as pd
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("to_dataframe needs pandas: pip install pandas") from e
    return pd


def _plain(v):
    """A JSON-ready value: arrays as (nested) lists, numpy scalars as Python numbers; NaN as
    None (JSON has no NaN)."""
    if isinstance(v, np.ndarray):
        return [_plain(x) for x in v.tolist()] if v.dtype.kind not in "iu" else v.tolist()
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, Mapping):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and v != v:
        return None
    return v


class _Result(Mapping):
    """A read-only mapping of named results with attribute access."""

    __slots__ = ("_data",)

    def __init__(self, data):
        object.__setattr__(self, "_data", dict(data))

    def __getitem__(self, key):
        return self._data[key]

    def __iter__(self):
        return iter(self._data)

    def __len__(self):
        return len(self._data)

    def __getattr__(self, name):
        try:
            return self._data[name]
        except KeyError:
            raise AttributeError(f"{type(self).__name__} has no attribute {name!r}") from None

    def __setattr__(self, name, value):
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self._data))

    def __repr__(self):
        return f"<uavcomp.{type(self).__name__} {', '.join(self._data)}>"

    def to_dict(self):
        """The results as plain Python values.

        Returns
        -------
        dict
            Arrays as (nested) lists, numpy scalars as int or float, NaN as None, the network
            (where there is one) as the keywords that rebuild it.
        """
        return _plain(self._data)

    def to_json(self, path=None, **kwargs):
        """The results as JSON text (:meth:`to_dict` through :func:`json.dumps`).

        Parameters
        ----------
        path : str or os.PathLike, optional
            Also write the text to this file (UTF-8).
        **kwargs
            Passed to :func:`json.dumps` (e.g. ``indent=2``).

        Returns
        -------
        str
            The JSON text.
        """
        text = json.dumps(self.to_dict(), **kwargs)
        if path is not None:
            with open(path, "w", encoding="utf-8") as fh:
                fh.write(text)
        return text


def _network_keywords(net):
    state = net.__getstate__()
    state.pop("version", None)
    if "channel" in state:
        state["channel"] = state["channel"].__getstate__()
    return state


class SimulationResult(_Result):
    """The Monte Carlo estimate of one scheme on one network (:func:`uavcomp.simulate`).

    Attributes
    ----------
    network : Network
        The simulated network.
    scheme : str
        The scheme's name (``"proposed"`` for the network's k).
    k : int
        The scheme's CoMP set size.
    seed : int
        The 64-bit seed of the per-chunk random streams (a SeedSequence mapped to it).
    thresholds_db : numpy.ndarray
        SIR thresholds γ in dB.
    coverage, ci95 : numpy.ndarray
        P(SIR > γ) and its Wilson 95 % half-width (dimensionless).
    rate, rate_ci95 : float or None
        Ergodic rate E[ln(1 + SIR)] in nats and its 95 % half-width; None where the rate is
        undefined, with ``rate_note`` saying why.
    rate_note : str or None
        Why the rate is None.
    drops : int
        Monte Carlo drops.
    short_drop_fraction, short_drop_fraction_ci95 : float
        Fraction of drops with fewer than k UAVs in the disk and its Wilson 95 % half-width.
    """

    __slots__ = ()

    def to_dict(self):
        d = super().to_dict()
        d["network"] = _network_keywords(self._data["network"])
        return d

    def to_dataframe(self):
        """The coverage estimate as a tidy table.

        Returns
        -------
        pandas.DataFrame
            One row per threshold: ``variant`` (``"simulation"``), ``scheme``, ``k``,
            ``threshold_db``, ``coverage``, ``ci95``. The rate and the short-drop fraction are
            scalars of the run (attributes), not columns.

        Raises
        ------
        ImportError
            pandas is not installed.
        """
        pd = _pandas()
        n = len(self.thresholds_db)
        return pd.DataFrame(
            {
                "variant": ["simulation"] * n,
                "scheme": [self.scheme] * n,
                "k": np.full(n, self.k, dtype=np.int64),
                "threshold_db": self.thresholds_db,
                "coverage": self.coverage,
                "ci95": self.ci95,
            }
        )


class StudyResult(_Result):
    """The tables of a study (:func:`uavcomp.study`), as columns.

    Attributes
    ----------
    coverage : dict of numpy.ndarray
        ``coverage.csv``: one row per point and threshold.
    rate : dict of numpy.ndarray
        ``rate.csv`` (only if the study wants the rate): one row per point.
    density : dict of numpy.ndarray
        ``density.csv`` (only with ``[outputs.density]``): one row per point, quantity, bin.
    analysis_errors : list of dict
        One ``{"point", "analysis", "variant", "kind", "message"}`` per analysis that failed
        at a point (its cells are NaN).
    out : str
        The study's folder.
    """

    __slots__ = ()

    def to_dataframe(self, table="coverage"):
        """One table of the study as a tidy DataFrame.

        Parameters
        ----------
        table : {"coverage", "rate", "density"}, default "coverage"
            Which table.

        Returns
        -------
        pandas.DataFrame
            The table with the CSV's columns and rows; integer columns (point, k, drops,
            seed, counts) as int64.

        Raises
        ------
        KeyError
            The study has no such table.
        ImportError
            pandas is not installed.
        """
        if table not in ("coverage", "rate", "density") or table not in self._data:
            raise KeyError(f"this study has no table {table!r} (it has: "
                           f"{', '.join(t for t in ('coverage', 'rate', 'density') if t in self._data)})")
        return _pandas().DataFrame(dict(self._data[table]))


_VECTOR_COLUMNS = {"x": ("x", "y", "z"), "v": ("vx", "vy", "vz"),
                   "ex": ("ex_x", "ex_y", "ex_z"), "ev": ("ev_x", "ev_y", "ev_z")}


class CaseStudyResult(_Result):
    """A formation or tracking case study's trajectory (:func:`uavcomp.formation_case_study`,
    :func:`uavcomp.tracking_case_study`).

    Attributes
    ----------
    t : numpy.ndarray
        Sample times in s, one per (time, UAV) row.
    uav : numpy.ndarray
        UAV index of each row (0 is the leader), int64.
    x, v, ex, ev : numpy.ndarray
        Position (m), velocity (m/s) and their formation errors (m, m/s), shape (n, 3).
    offsets : numpy.ndarray
        Follower offsets from the leader in m, shape (followers, 3).
    velocity_settling_s : float
        Time in s after which every velocity error component stays below 0.1 m/s.
    ue_t, ue_x, impulses, turn_settling_s
        Tracking only: UE sample times (s) and positions (m, shape (n, 2)), the number of
        impulses, and the settling time after each UE turn (s).
    """

    __slots__ = ()

    def to_dataframe(self, table="trajectory"):
        """The trajectory (or the UE track) as a tidy DataFrame.

        Parameters
        ----------
        table : {"trajectory", "ue"}, default "trajectory"
            ``"trajectory"``: one row per (time, UAV) with columns t, uav, x, y, z, vx, vy,
            vz, ex_x, ex_y, ex_z, ev_x, ev_y, ev_z (m, m/s). ``"ue"`` (tracking only): one
            row per UE sample with t, x, y (s, m).

        Returns
        -------
        pandas.DataFrame

        Raises
        ------
        KeyError
            ``"ue"`` for a formation study, or an unknown table.
        ImportError
            pandas is not installed.
        """
        pd = _pandas()
        if table == "trajectory":
            cols = {"t": self.t, "uav": self.uav}
            for key, names in _VECTOR_COLUMNS.items():
                for i, name in enumerate(names):
                    cols[name] = self._data[key][:, i]
            return pd.DataFrame(cols)
        if table == "ue" and "ue_t" in self._data:
            return pd.DataFrame({"t": self.ue_t, "x": self.ue_x[:, 0], "y": self.ue_x[:, 1]})
        raise KeyError(f"no table {table!r}: 'trajectory'" + (", 'ue'" if "ue_t" in self._data else ""))


class OptimizeResult(_Result):
    """The answer of a design problem (:func:`uavcomp.optimize`): ``optimum.json`` as a
    read-only mapping, numbers exactly as the CLI wrote them.

    Attributes
    ----------
    feasible : bool
        Whether the best design meets every constraint (False: none inside the bounds does;
        the design is the one with the least shortfall).
    objective : dict
        ``name``, ``sense``, ``label``, ``unit`` and the ``value`` at the best design.
    variables : list of dict
        Each variable's ``name``, ``unit``, ``value`` and bounds ``lo``, ``hi``.
    constraints : list of dict
        Each constraint's ``label``, target ``at_least``, ``value`` and ``met``.
    optimizer, sensitivity, simulation, scenario, files, run
        As in ``optimum.json`` (``docs/design.md``).
    """

    __slots__ = ()

    def to_dataframe(self):
        """The best design's variables as a table.

        Returns
        -------
        pandas.DataFrame
            One row per variable: ``name``, ``unit``, ``value``, ``lo``, ``hi``, ``log``.

        Raises
        ------
        ImportError
            pandas is not installed.
        """
        return _pandas().DataFrame(self._data["variables"])
