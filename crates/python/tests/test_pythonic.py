"""The bindings as numpy and scipy users expect them: the whole model (channels), broadcasting,
pickling and value semantics, exception types, strict argument types, the CLI's limits,
runtime numpydoc, tidy results, SeedSequence seeds, the analysis vocabulary.

Independent routes: the installed CLI (`uavcomp eval --json`, its exit codes and help text),
element-wise evaluation against the broadcast one, a pickled copy against the original.
"""

import copy
import inspect
import json
import math
import multiprocessing
import operator
import os
import pickle
import re

import numpy as np
import pytest

import uavcomp
from conftest import cli, cli_eval

THRESHOLDS_DB = [-10.0, -5.0, 0.0, 5.0, 10.0]


# --- the model: every channel option of the CLI ------------------------------------------


def cli_channel_flags():
    """The channel flags of `uavcomp eval --help`, as Python keywords."""
    text = cli("eval", "--help").stdout
    flags = re.findall(r"--([a-z0-9-]+)", text)
    channel = {"environment", "m-los", "m-nlos", "alpha-los", "alpha-nlos", "tx-power-dbm",
               "frequency-ghz", "bandwidth-mhz", "noise-figure-db", "antennas", "association",
               "shadowing", "shadowing-db", "shadowing-nlos-db", "handset-height-m", "combining",
               "interferer-gain"}
    found = [f for f in flags if f in channel]
    assert set(found) == channel, f"the CLI's channel flags changed: {sorted(set(found))}"
    return sorted(f.replace("-", "_") for f in channel)


def test_every_channel_flag_of_the_cli_is_a_channel_keyword():
    params = inspect.signature(uavcomp.Channel).parameters
    assert sorted(params) == cli_channel_flags()


@pytest.mark.parametrize(
    "keywords, flags",
    [
        (dict(environment="urban", antennas=4, association="strongest"),
         ["--environment", "urban", "--antennas", "4", "--association", "strongest"]),
        (dict(environment="suburban", m_los=3.0, m_nlos=1.5, alpha_los=2.1, alpha_nlos=2.9,
              tx_power_dbm=20.0, frequency_ghz=3.5, bandwidth_mhz=20.0, noise_figure_db=5.0),
         ["--environment", "suburban", "--m-los", "3", "--m-nlos", "1.5", "--alpha-los", "2.1",
          "--alpha-nlos", "2.9", "--tx-power-dbm", "20", "--frequency-ghz", "3.5",
          "--bandwidth-mhz", "20", "--noise-figure-db", "5"]),
        (dict(environment="uma-av", shadowing="on", handset_height_m=1.5,
              combining="non-coherent", antennas=2, interferer_gain="projection"),
         ["--environment", "uma-av", "--shadowing", "on", "--handset-height-m", "1.5",
          "--combining", "non-coherent", "--antennas", "2", "--interferer-gain", "projection"]),
        (dict(environment="urban", shadowing_db=3.0, shadowing_nlos_db=7.0),
         ["--environment", "urban", "--shadowing-db", "3", "--shadowing-nlos-db", "7"]),
    ],
)
def test_a_channel_simulates_as_the_cli_does(keywords, flags):
    ch = uavcomp.Channel(**keywords)
    assert not ch.is_paper
    net = uavcomp.Network(density_per_km2=8, k=2, heights=(50, 150), radius_m=1500, channel=ch)
    # A baseline without analysis: `eval` then only simulates (the channel analysis is slow).
    sim = uavcomp.simulate(net, scheme="nearest3d", thresholds_db=[0.0, 5.0], drops=8192, seed=5)
    j = cli_eval("--lambda", "8", "--scheme", "nearest3d2", "--hmin", "50", "--hmax", "150",
                 "--radius", "1500", "--drops", "8192", "--seed", "5", "--thresholds-db", "0,5",
                 *flags)["simulation"]
    assert sim.coverage.tolist() == [c["p"] for c in j["coverage"]]
    # The paper's channel gives other numbers: the channel reached the engine.
    paper = uavcomp.simulate(uavcomp.Network(density_per_km2=8, k=2, heights=(50, 150),
                                             radius_m=1500), scheme="nearest3d",
                             thresholds_db=[0.0, 5.0],
                             drops=8192, seed=5)
    assert paper.coverage.tolist() != sim.coverage.tolist()


def test_a_channel_reaches_the_analysis():
    ch = uavcomp.Channel(environment="urban")
    net = uavcomp.Network(k=1, m=1, channel=ch)
    assert net.channel == ch
    got = net.evaluator("exact").coverage(0.0)
    paper = uavcomp.Network(k=1, m=1).evaluator("exact").coverage(0.0)
    assert 0 < got < 1 and got != paper


@pytest.mark.parametrize(
    "keywords, exc, word",
    [
        (dict(environment="moon"), ValueError, "environment = 'moon': must be one of suburban"),
        (dict(m_los=2.0), ValueError, "environment"),
        (dict(antennas=0), ValueError, "antennas"),
        (dict(antennas=2.0), TypeError, "antennas"),
        (dict(tx_power_dbm=200.0), ValueError, "tx_power_dbm = 200.0 dBm"),
        (dict(frequency_ghz=2e6), ValueError, "frequency_ghz = 2000000.0 GHz"),
        (dict(bandwidth_mhz=-1.0), ValueError, "bandwidth_mhz = -1.0 MHz"),
        (dict(environment="urban", m_nlos=0.1), ValueError, "m_nlos = 0.1"),
        (dict(association="loudest"), ValueError, "association = 'loudest'"),
        (dict(environment=1), TypeError, "environment"),
        (dict(tx_power_dbm=True), TypeError, "tx_power_dbm"),
        (dict(environment="uma"), ValueError, "environment = 'uma': must be one of suburban"),
        (dict(combining="joint"), ValueError, "combining = 'joint'"),
        (dict(interferer_gain="x"), ValueError, "interferer_gain = 'x'"),
        (dict(shadowing="maybe"), ValueError, "shadowing = 'maybe'"),
        (dict(shadowing_db=70.0), ValueError, "shadowing_db = 70.0 dB"),
        (dict(handset_height_m=-1.0), ValueError, "handset_height_m = -1.0 m"),
        (dict(handset_height_m="1.5"), TypeError, "handset_height_m"),
    ],
)
def test_bad_channels_raise_with_the_keyword_named(keywords, exc, word):
    with pytest.raises(exc) as e:
        uavcomp.Channel(**keywords)
    assert word in str(e.value)


# --- broadcasting ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def ev():
    return uavcomp.Network().evaluator("conditional-gamma")


def test_scalar_in_scalar_out(ev):
    want = ev.coverage([0.0])[0]
    for x in [0.0, 0, np.float64(0), np.float32(0), np.int16(0), np.array(0.0)]:
        got = ev.coverage(x)
        assert type(got) is float, type(x)
        assert got == want


def test_any_shape_in_the_same_shape_out(ev):
    grid = np.array([[-10.0, -5.0, 0.0], [5.0, 10.0, 12.5]])
    got = ev.coverage(grid)
    assert got.shape == (2, 3) and got.dtype == np.float64
    np.testing.assert_array_equal(got.ravel(), ev.coverage(grid.ravel()))
    np.testing.assert_array_equal(got[1], [ev.coverage(float(t)) for t in grid[1]])
    assert ev.coverage(np.zeros((0, 4))).shape == (0, 4)
    cube = np.linspace(-5, 5, 8).reshape(2, 2, 2)
    np.testing.assert_array_equal(ev.coverage(cube), ev.coverage(cube.ravel()).reshape(2, 2, 2))
    # a non-contiguous 2-D view reads its own elements
    view = grid.T
    np.testing.assert_array_equal(ev.coverage(view), got.T)
    x = np.array([[1e-9, 1e-8], [1e-7, 1e-6]])
    d = ev.density("signal", x)
    assert d.shape == (2, 2)
    assert ev.density("signal", 1e-8) == d[0, 1]


@pytest.mark.parametrize(
    "bad",
    [True, np.bool_(False), "0", ["0"], [1 + 0j], 1j, np.array([1 + 2j]), [None],
     np.ma.array([0.0, 1.0], mask=[True, False]), np.array(["a"]), [True, False],
     np.array([object()])],
    ids=repr,
)
def test_no_silent_coercion_of_thresholds(ev, bad):
    with pytest.raises(TypeError, match="thresholds_db"):
        ev.coverage(bad)
    with pytest.raises(TypeError, match="thresholds_db"):
        uavcomp.simulate(uavcomp.Network(), thresholds_db=bad, drops=10)


@pytest.mark.parametrize(
    "keyword, bad",
    [("alpha", True), ("density_per_km2", np.bool_(True)), ("m", "2"), ("omega", 1 + 0j),
     ("k", True), ("k", 2.0), ("k", "2"), ("radius_m", [3000.0]), ("heights", "tall"),
     ("heights", (50, "300")), ("alpha", None)],
    ids=repr,
)
def test_no_silent_coercion_of_keywords(keyword, bad):
    with pytest.raises(TypeError) as e:
        uavcomp.Network(**{keyword: bad})
    assert keyword.split("_")[0] in str(e.value)


@pytest.mark.parametrize(
    "keyword, bad",
    [("drops", True), ("drops", 1000.0), ("seed", True), ("seed", 1.5), ("threads", True),
     ("threads", "2"), ("scheme", 4)],
    ids=repr,
)
def test_no_silent_coercion_in_simulate(keyword, bad):
    with pytest.raises(TypeError, match=keyword):
        uavcomp.simulate(uavcomp.Network(), drops=10, **{keyword: bad})


def test_numpy_scalars_are_numbers():
    net = uavcomp.Network(density_per_km2=np.float32(8), alpha=np.float64(3), k=np.int64(2),
                          heights=(np.int32(50), np.float16(100)), radius_m=np.uint16(2000))
    assert (net.density_per_km2, net.alpha, net.k, net.heights, net.radius_m) == (
        8.0, 3.0, 2, (50.0, 100.0), 2000.0)
    sim = uavcomp.simulate(net, drops=np.int64(100), seed=np.uint64(3), threads=np.int8(1))
    assert sim.drops == 100 and sim.seed == 3


# --- pickling, equality, hashing, repr -------------------------------------------------------


NETWORKS = [  # built inside the test, so that each case fails alone where a feature is missing
    lambda: uavcomp.Network(),
    lambda: uavcomp.Network(density_per_km2=0.1 + 0.2, alpha=3.3, m=0.75, omega=2.0, k=3,
                            heights=100.0, radius_m=None),
    lambda: uavcomp.Network(heights=(10, 20), channel=uavcomp.Channel(
        environment="dense-urban", tx_power_dbm=25, antennas=2)),
    lambda: uavcomp.Network(alpha=1e-300, density_per_km2=1e-6, heights=0.0),
]


@pytest.mark.parametrize("make", NETWORKS, ids=["paper", "plane", "channel", "tiny-alpha"])
def test_pickle_deepcopy_and_repr_round_trip(make):
    net = make()
    for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
        back = pickle.loads(pickle.dumps(net, protocol=protocol))
        assert back == net and hash(back) == hash(net) and repr(back) == repr(net)
    assert copy.deepcopy(net) == net and copy.copy(net) == net
    r = repr(net)
    assert "Some(" not in r and "Ellipsis" not in r
    again = eval(r, {"uavcomp": uavcomp})
    assert again == net and repr(again) == r


def test_repr_shows_heights_and_short_floats():
    assert repr(uavcomp.Network(heights=100)) != repr(uavcomp.Network(heights=(10, 20)))
    assert "heights=100.0" in repr(uavcomp.Network(heights=100))
    assert "heights=(10.0, 20.0)" in repr(uavcomp.Network(heights=(10, 20)))
    r = repr(uavcomp.Network(alpha=1e-300))
    assert "alpha=1e-300" in r and len(r) < 200
    assert "radius_m=None" in repr(uavcomp.Network(radius_m=None))


def test_equality_and_hash_are_by_value():
    assert uavcomp.Network() == uavcomp.Network()
    assert uavcomp.Network(k=2) != uavcomp.Network(k=3)
    assert uavcomp.Network() != "Network()"
    assert len({uavcomp.Network(), uavcomp.Network(), uavcomp.Network(k=2)}) == 2
    # 0.0 and -0.0 are equal floats: equal networks, equal hashes
    a, b = uavcomp.Network(heights=0.0), uavcomp.Network(heights=-0.0)
    assert a == b and hash(a) == hash(b)
    assert uavcomp.Channel(environment="urban") == uavcomp.Channel(environment="urban")
    assert hash(uavcomp.Channel()) == hash(uavcomp.Channel())
    ch = uavcomp.Channel(environment="urban", antennas=3)
    assert pickle.loads(pickle.dumps(ch)) == ch and eval(repr(ch), {"uavcomp": uavcomp}) == ch


def test_a_tampered_pickle_is_validated():
    state = uavcomp.Network().__getstate__()
    state["m"] = 0.1
    net = uavcomp.Network()
    with pytest.raises(ValueError, match="Nakagami m"):
        net.__setstate__(state)
    state["m"] = 2.0
    state["version"] = 99
    with pytest.raises(ValueError, match="version"):
        net.__setstate__(state)


def _coverage_at_0_db(net):
    return net.k, net.evaluator("conditional-gamma").coverage(0.0)


def test_a_spawn_pool_over_four_networks():
    nets = [uavcomp.Network(k=k, density_per_km2=8) for k in (1, 2, 3, 4)]
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(2) as pool:
        got = pool.map(_coverage_at_0_db, nets)
    assert got == [_coverage_at_0_db(n) for n in nets]


# --- exception types ------------------------------------------------------------------------


def test_unsupported_error_is_a_value_error():
    assert issubclass(uavcomp.UnsupportedError, ValueError)


@pytest.mark.parametrize(
    "net, analysis, what",
    [
        (uavcomp.Network(alpha=2.0), "paper", "coverage"),
        (uavcomp.Network(alpha=1.5), "paper", "coverage"),
        (uavcomp.Network(alpha=2.0001, radius_m=None), "best", "coverage"),
    ],
    ids=["paper-alpha-2", "paper-alpha-1.5", "best-plane-2.0001"],
)
def test_routes_that_cannot_answer_raise_unsupported_error(net, analysis, what):
    with pytest.raises(uavcomp.UnsupportedError) as e:
        net.evaluator(analysis).coverage(THRESHOLDS_DB)
    assert not re.search(r"\b[A-Z]{2,}(_[A-Z0-9]+)+\b", str(e.value)), str(e.value)


def test_a_rate_the_analysis_cannot_give_is_unsupported():
    # Serving UAVs at height 0: the conditional-Gamma rate integral diverges.
    ev = uavcomp.Network(heights=0.0, k=1).evaluator("conditional-gamma")
    with pytest.raises(uavcomp.UnsupportedError, match="ADR"):
        ev.ergodic_rate()


@pytest.mark.parametrize(
    "call, exc, word",
    [
        (lambda: uavcomp.simulate(uavcomp.Network(), seed=-1, drops=10), ValueError, "seed"),
        (lambda: uavcomp.simulate(uavcomp.Network(), seed=2**63, drops=10), ValueError, "seed"),
        (lambda: uavcomp.simulate(uavcomp.Network(), seed=2**64, drops=10), ValueError, "seed"),
        (lambda: uavcomp.simulate(uavcomp.Network(), drops=2**70), ValueError, "drops"),
        (lambda: uavcomp.simulate(uavcomp.Network(), threads=-1, drops=10), ValueError, "threads"),
        (lambda: uavcomp.Network(k=2**64), ValueError, "k"),
        (lambda: uavcomp.Network(k=-1), ValueError, "k"),
        (lambda: uavcomp.Network(alpha=10**400), ValueError, "alpha"),
        (lambda: uavcomp.tracking_case_study(seed=-5), ValueError, "seed"),
        (lambda: uavcomp.study("/nonexistent/plan.toml"), FileNotFoundError, "plan.toml"),
        (lambda: uavcomp.study(42), TypeError, "study"),
    ],
    ids=["seed-1", "seed2^63", "seed2^64", "drops2^70", "threads-1", "k2^64", "k-1",
         "alpha10^400", "case-seed", "missing-study", "study-type"],
)
def test_errors_are_of_the_documented_kinds_and_name_the_parameter(call, exc, word):
    with pytest.raises(exc) as e:
        call()
    assert type(e.value) is exc or isinstance(e.value, exc)
    assert not isinstance(e.value, OverflowError)
    assert word in str(e.value), str(e.value)


def test_the_largest_seed_is_the_clis():
    assert uavcomp.LIMITS["max_seed"] == 2**63 - 1
    a = uavcomp.simulate(uavcomp.Network(), seed=2**63 - 1, drops=100, thresholds_db=[0.0])
    j = cli_eval("--seed", str(2**63 - 1), "--drops", "100", "--thresholds-db", "0")
    assert a.coverage.tolist() == [c["p"] for c in j["simulation"]["coverage"]]
    r = cli("eval", "--json", "--seed", str(2**63), "--drops", "100", check=False)
    assert r.returncode == 2


# --- one set of limits, shared with the CLI -------------------------------------------------


def test_drops_limit_is_the_clis():
    assert uavcomp.LIMITS["max_drops"] == 10**12
    with pytest.raises(ValueError, match="drops"):
        uavcomp.simulate(uavcomp.Network(), drops=10**13)
    assert cli("eval", "--drops", str(10**13), check=False).returncode == 2


def test_threshold_count_and_range_are_the_same_in_coverage_and_simulate(ev):
    n = uavcomp.LIMITS["max_thresholds"]
    too_many = np.linspace(-10, 10, n + 1)
    for call in (lambda: ev.coverage(too_many),
                 lambda: uavcomp.simulate(uavcomp.Network(), thresholds_db=too_many, drops=10)):
        with pytest.raises(ValueError, match=f"at most {n}"):
            call()
    r = cli("eval", "--drops", "10", "--thresholds-db", ",".join(map(str, too_many)), check=False)
    assert r.returncode == 2
    top = uavcomp.LIMITS["max_threshold_db"]
    for bad in (top + 1, -top - 1, math.inf, math.nan):
        msgs = []
        for call in (lambda: ev.coverage([bad]),
                     lambda: uavcomp.simulate(uavcomp.Network(), thresholds_db=[bad], drops=10)):
            with pytest.raises(ValueError) as e:
                call()
            assert not isinstance(e.value, uavcomp.UnsupportedError)
            msgs.append(str(e.value))
        assert msgs[0] == msgs[1] and "dB" in msgs[0]
    # Inside the common range, beyond the analysis's own: the simulation answers, the analysis
    # says why it cannot (in dB).
    sim = uavcomp.simulate(uavcomp.Network(), thresholds_db=[100.0], drops=100)
    assert sim.coverage.tolist() == [0.0]
    with pytest.raises(uavcomp.UnsupportedError, match=r"100\.0 dB.*\[-50\.0, 60\.0\] dB"):
        ev.coverage(100.0)


def test_threads_above_the_cpus_warn():
    with pytest.warns(RuntimeWarning, match="CPUs"):
        uavcomp.simulate(uavcomp.Network(), drops=10, threads=(os.cpu_count() or 1) + 1)
    with pytest.raises(ValueError, match="threads"):
        uavcomp.simulate(uavcomp.Network(), drops=10, threads=uavcomp.LIMITS["max_threads"] + 1)


def test_messages_are_in_the_users_units_without_constant_names():
    with pytest.raises(ValueError) as e:
        uavcomp.Network(density_per_km2=-1)
    assert "density_per_km2 = -1.0 per km²" in str(e.value) and "per m²" not in str(e.value)
    with pytest.raises(ValueError) as e:
        uavcomp.Network().evaluator().coverage(400)
    assert "400.0 dB" in str(e.value) and "linear" not in str(e.value)
    # The engine's own refusal (too many UAVs in the disk) reads without Rust constant names.
    with pytest.raises(ValueError) as e:
        uavcomp.simulate(uavcomp.Network(density_per_km2=1e4, radius_m=1e5), drops=10)
    assert not re.search(r"\b[A-Z]{2,}(_[A-Z0-9]+)+\b", str(e.value)), str(e.value)


# --- docstrings at runtime ------------------------------------------------------------------


PUBLIC = [
    ("Network", ["Parameters", "Raises", "Examples"]),
    ("Channel", ["Parameters", "Raises", "Examples"]),
    ("Network.evaluator", ["Parameters", "Returns", "Raises"]),
    ("Evaluator.coverage", ["Parameters", "Returns", "Raises"]),
    ("Evaluator.ergodic_rate", ["Returns", "Raises"]),
    ("Evaluator.density", ["Parameters", "Returns", "Raises"]),
    ("simulate", ["Parameters", "Returns", "Raises", "Examples"]),
    ("study", ["Parameters", "Returns", "Raises"]),
    ("formation_case_study", ["Parameters", "Returns", "Raises"]),
    ("tracking_case_study", ["Parameters", "Returns", "Raises"]),
    ("SimulationResult.to_dataframe", ["Returns", "Raises"]),
    ("StudyResult.to_dataframe", ["Parameters", "Returns", "Raises"]),
    ("CaseStudyResult.to_dataframe", ["Parameters", "Returns", "Raises"]),
    ("SimulationResult.to_json", ["Parameters", "Returns"]),
]


@pytest.mark.parametrize("name, sections", PUBLIC, ids=[n for n, _ in PUBLIC])
def test_numpydoc_docstrings_at_runtime(name, sections):
    obj = operator.attrgetter(name)(uavcomp)
    doc = inspect.getdoc(obj)
    assert doc, obj
    for s in sections:
        assert re.search(rf"^{s}\n-{{{len(s)}}}$", doc, re.M), f"{name}: no {s}"
    assert "::" not in doc and "crate" not in doc and "Some(" not in doc
    if "Parameters" in sections:
        sig = inspect.signature(obj)
        assert "Ellipsis" not in str(sig)
        block = doc.split("Parameters\n----------\n", 1)[1].split("\n\n")[0]
        for name in sig.parameters:
            if name not in ("self", "kwargs"):
                assert re.search(rf"(^|, ){name}\b.* : ", block, re.M), f"{name} undocumented"
    # numbers with their ranges: every numeric parameter says "in [" or "default"
    if name in ("Network", "Channel"):
        assert doc.count("in [") + doc.count("in (") >= 6


def test_signature_defaults_are_the_networks_defaults():
    sig = inspect.signature(uavcomp.Network)
    net = uavcomp.Network()
    for name, p in sig.parameters.items():
        want = getattr(net, name) if name != "channel" else None
        assert p.default == want, name
    assert str(sig).startswith("(density_per_km2=16.0, alpha=2.8")


def test_the_doctests_run():
    import doctest

    for mod_or_obj in (uavcomp, uavcomp.Network, uavcomp.Channel, uavcomp.simulate):
        finder = doctest.DocTestFinder(recurse=False)
        runner = doctest.DocTestRunner()
        for t in finder.find(mod_or_obj, globs={"uavcomp": uavcomp}):
            runner.run(t)
        assert runner.failures == 0, mod_or_obj


# --- results ready for pandas and JSON ------------------------------------------------------


def test_simulation_result_is_tidy_and_json_ready():
    pd = pytest.importorskip("pandas")
    sim = uavcomp.simulate(uavcomp.Network(k=3), thresholds_db=THRESHOLDS_DB, drops=4096, seed=2)
    df = sim.to_dataframe()
    assert isinstance(df, pd.DataFrame) and len(df) == len(THRESHOLDS_DB)
    assert list(df["threshold_db"]) == THRESHOLDS_DB
    assert list(df["coverage"]) == sim.coverage.tolist()
    assert set(df["variant"]) == {"simulation"} and set(df["k"]) == {3}
    back = json.loads(json.dumps(sim.to_dict()))
    assert back == json.loads(sim.to_json())
    assert back["coverage"] == sim.coverage.tolist() and back["rate"] == sim.rate
    assert uavcomp.Network(**back["network"]) == sim.network
    assert sim["coverage"] is sim.coverage  # still a mapping
    urban = uavcomp.Network(channel=uavcomp.Channel(environment="urban", antennas=2))
    s2 = uavcomp.simulate(urban, scheme="nearest3d", drops=64)
    assert uavcomp.Network(**json.loads(s2.to_json())["network"]) == urban


def test_case_study_results_are_tidy():
    pytest.importorskip("pandas")
    t = uavcomp.tracking_case_study(dt_out=0.5)
    df = t.to_dataframe()
    assert len(df) == len(t.t)
    np.testing.assert_array_equal(df[["x", "y", "z"]].to_numpy(), t.x)
    np.testing.assert_array_equal(df[["ev_x", "ev_y", "ev_z"]].to_numpy(), t.ev)
    ue = t.to_dataframe("ue")
    np.testing.assert_array_equal(ue[["x", "y"]].to_numpy(), t.ue_x)
    json.loads(t.to_json())
    assert len(uavcomp.to_pandas(t)) == len(t.t)
    f = uavcomp.formation_case_study(dt_out=20.0)
    with pytest.raises(KeyError):
        f.to_dataframe("ue")


def test_study_integer_columns_are_exact_int64(tmp_path):
    pytest.importorskip("pandas")
    seed = 2**60 + 1
    plan = {
        "fixed": {"radius": 1000.0, "drops": 4096, "seed": seed, "scheme": "without",
                  "thresholds_db": [0.0]},
        "axis": [{"name": "alpha", "values": [3.0, 4.0]}],
        "outputs": {"analysis": ["exact"], "plots": False},
    }
    res = uavcomp.study(plan, out=str(tmp_path / "s"))
    cov = res.coverage
    for col in ("point", "k", "drops", "seed"):
        assert cov[col].dtype == np.int64, col
    assert cov["seed"].tolist() == [seed, seed]
    assert cov["alpha"].dtype == np.float64 and cov["threshold_db"].dtype == np.float64
    df = res.to_dataframe()
    assert df["seed"].tolist() == [seed, seed] and len(df) == 2
    assert json.loads(res.to_json())["coverage"]["seed"] == [seed, seed]
    with pytest.raises(KeyError, match="density"):
        res.to_dataframe("density")


# --- seeds from numpy.random.SeedSequence ---------------------------------------------------


def test_seed_sequences_map_to_the_documented_u64_seed():
    ss = np.random.SeedSequence(12345)
    want = int(ss.generate_state(1, np.uint64)[0]) & (2**63 - 1)
    a = uavcomp.simulate(uavcomp.Network(), drops=4096, seed=ss)
    b = uavcomp.simulate(uavcomp.Network(), drops=4096, seed=want)
    assert a.seed == want and a.coverage.tolist() == b.coverage.tolist()
    kids = ss.spawn(2)
    seeds = [uavcomp.simulate(uavcomp.Network(), drops=10, seed=c).seed for c in kids]
    assert seeds[0] != seeds[1]
    assert uavcomp.tracking_case_study(seed=ss, dt_out=1.0).velocity_settling_s >= 0


# --- k lives in the network; the analysis vocabulary ----------------------------------------


def test_simulate_uses_the_networks_k():
    net = uavcomp.Network(density_per_km2=8, k=2)
    sim = uavcomp.simulate(net, thresholds_db=THRESHOLDS_DB, drops=8192, seed=9)
    assert sim.k == 2
    j = cli_eval("--lambda", "8", "--scheme", "proposed2", "--drops", "8192", "--seed", "9",
                 "--thresholds-db", ",".join(map(str, THRESHOLDS_DB)))["simulation"]
    assert sim.coverage.tolist() == [c["p"] for c in j["coverage"]]
    assert uavcomp.simulate(net, scheme="proposed2", drops=10).k == 2
    with pytest.raises(ValueError, match=r"k = 3.*k = 2"):
        uavcomp.simulate(net, scheme="proposed3", drops=10)
    assert uavcomp.simulate(net, scheme="conventional", drops=10).scheme == "conventional2"


def test_the_keyword_is_analysis():
    net = uavcomp.Network()
    assert net.evaluator(analysis="exact").analysis == "exact"
    assert net.evaluator("exact").analysis == "exact"  # positional, as before
    assert net.evaluator().analysis == net.evaluator("best").analysis
    with pytest.raises(ValueError, match="invalid analysis = 'magic'"):
        net.evaluator(analysis="magic")
    assert "analysis" in inspect.signature(uavcomp.Network.evaluator).parameters


# --- case studies do not depend on the output step (the control helper's fix) --------------


def test_settling_does_not_depend_on_the_output_step():
    """Settling is located on the integrator's own steps (control::Settling), so the output
    step only decides what is recorded: main read it off the samples (0.96 / 0.9 / 0.5 s)."""
    s = [uavcomp.tracking_case_study(dt_out=dt).velocity_settling_s for dt in (0.02, 0.1, 0.5)]
    assert max(s) - min(s) <= 0.02, s
    f = [uavcomp.formation_case_study(dt_out=dt).velocity_settling_s for dt in (1.0, 10.0)]
    assert abs(f[0] - f[1]) <= 1.0, f
