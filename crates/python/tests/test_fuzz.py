"""Random keyword values and types (hypothesis): every call returns a result or raises one of
the documented exceptions — never OverflowError, RuntimeError, SystemError or a panic — and a
result is finite where it is a number."""

import math

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import uavcomp  # noqa: E402

DOCUMENTED = (ValueError, TypeError)  # UnsupportedError is a ValueError

reals = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-10, max_value=1e4),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.integers(min_value=0, max_value=5000),
)
anything = st.one_of(
    reals,
    st.booleans(),
    st.none(),
    st.text(max_size=3),
    st.complex_numbers(max_magnitude=10),
    st.lists(st.floats(-10, 10), max_size=3),
    st.sampled_from([np.float32(3.5), np.int64(3), np.bool_(True), np.array(2.5),
                     np.array([1.0, 2.0]), np.ma.array([1.0]), b"3", object()]),
)
keyword_values = {
    "density_per_km2": st.one_of(st.floats(1e-6, 1e4), anything),
    "alpha": st.one_of(st.floats(0.1, 10), anything),
    "m": st.one_of(st.floats(0.5, 100), anything),
    "omega": st.one_of(st.floats(1e-6, 1e6), anything),
    "k": st.one_of(st.integers(1, 20), anything),
    "heights": st.one_of(st.floats(0, 1e3), st.tuples(st.floats(0, 400), st.floats(0, 400)),
                         anything),
    "radius_m": st.one_of(st.floats(1, 5e3), st.none(), anything),
}
thresholds = st.one_of(
    st.floats(-60, 70),
    st.lists(st.floats(-250, 250, allow_nan=False), min_size=1, max_size=4),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=3),
    anything,
)
analyses = st.sampled_from(["best", "paper", "conditional-gamma", "gamma-corrected-campbell",
                            "exact", "nope"])


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(kw=st.fixed_dictionaries({}, optional=keyword_values), analysis=analyses,
       t=thresholds)
def test_random_keywords_give_results_or_documented_errors(kw, analysis, t):
    try:
        net = uavcomp.Network(**kw)
    except DOCUMENTED:
        return
    assert isinstance(net, uavcomp.Network)
    assert eval(repr(net), {"uavcomp": uavcomp}) == net
    if net.k > 4 and analysis in ("best", "exact"):
        analysis = "conditional-gamma"  # keep the suite fast: the exact route at large k
    try:
        ev = net.evaluator(analysis)
        p = ev.coverage(t)
    except DOCUMENTED:
        return
    values = np.atleast_1d(p)
    assert np.all(np.isfinite(values)) and np.all((values >= 0) & (values <= 1))


@pytest.mark.filterwarnings("ignore:threads = .* CPUs:RuntimeWarning")
@settings(max_examples=60, deadline=None)
@given(
    kw=st.fixed_dictionaries(
        {},
        optional={
            "scheme": st.one_of(st.sampled_from(["proposed", "proposed2", "without", "delaunay",
                                                 "conventional", "nearest3d3", "x"]), anything),
            "thresholds_db": thresholds,
            "drops": st.one_of(st.integers(-5, 300), anything),
            "seed": st.one_of(st.integers(-(2**64), 2**64), anything),
            "threads": st.one_of(st.integers(-1, 2), anything),
        },
    ),
    k=st.integers(1, 4),
)
def test_random_simulation_arguments_give_results_or_documented_errors(kw, k):
    kw.setdefault("drops", 64)
    try:
        sim = uavcomp.simulate(uavcomp.Network(k=k, radius_m=1000), **kw)
    except DOCUMENTED:
        return
    assert np.all((sim.coverage >= 0) & (sim.coverage <= 1))
    assert sim.rate is None or math.isfinite(sim.rate)
