"""The Python bindings against the CLI and against their own promises.

Run from the repository root after `pip install ./crates/python pytest`:
    UAVCOMP_CLI=target/release/uavcomp python -m pytest crates/python/tests
"""

import csv
import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import uavcomp
from conftest import ROOT, cli_binary, cli_eval

THRESHOLDS_DB = [-10.0, -5.0, 0.0, 5.0, 10.0]


def test_analysis_equals_the_cli():
    net = uavcomp.Network(density_per_km2=16, alpha=3.0, m=1.5, k=2)
    j = cli_eval(
        "--alpha", "3", "--lambda", "16", "--m", "1.5", "--scheme", "proposed2",
        "--variant", "exact", "--drops", "4096", "--thresholds-db", ",".join(map(str, THRESHOLDS_DB)),
    )
    ev = net.evaluator("exact")
    p = ev.coverage(THRESHOLDS_DB)
    want = [c["p"] for c in j["analysis"]["coverage"]]
    assert p.tolist() == want  # bit for bit: same code path, exact JSON round trip
    assert ev.ergodic_rate() == j["analysis"]["ergodic_rate_nats"]


def test_simulation_equals_the_cli_byte_for_byte():
    net = uavcomp.Network(density_per_km2=8, alpha=2.8)
    sim = uavcomp.simulate(net, scheme="proposed", thresholds_db=THRESHOLDS_DB, drops=20_000, seed=7, threads=2)
    j = cli_eval(
        "--alpha", "2.8", "--lambda", "8", "--scheme", "proposed", "--drops", "20000",
        "--seed", "7", "--thresholds-db", ",".join(map(str, THRESHOLDS_DB)),
    )["simulation"]
    assert sim["coverage"].tolist() == [c["p"] for c in j["coverage"]]
    assert sim["ci95"].tolist() == [c["ci95"] for c in j["coverage"]]
    assert sim["rate"] == j["ergodic_rate_nats"]
    assert sim["rate_ci95"] == j["ci95"]


def test_simulate_follows_the_networks_k():
    """k exists once, in the network: simulate(Network(k=2)) simulates k = 2 (the bytes of the
    CLI's --k 2), `proposed2` is the same run, and a scheme naming another k is an error naming
    both values (on the old engine the scheme's own k = 4 won silently)."""
    net = uavcomp.Network(k=2)
    th = ",".join(map(str, THRESHOLDS_DB))
    sim = uavcomp.simulate(net, thresholds_db=THRESHOLDS_DB, drops=8192, seed=5)
    j = cli_eval("--k", "2", "--scheme", "proposed", "--drops", "8192", "--seed", "5",
                 "--thresholds-db", th)["simulation"]
    assert sim["coverage"].tolist() == [c["p"] for c in j["coverage"]]
    again = uavcomp.simulate(net, scheme="proposed2", thresholds_db=THRESHOLDS_DB, drops=8192, seed=5)
    assert again["coverage"].tolist() == sim["coverage"].tolist()
    k4 = uavcomp.simulate(uavcomp.Network(k=4), thresholds_db=THRESHOLDS_DB, drops=8192, seed=5)
    assert k4["coverage"].tolist() != sim["coverage"].tolist()
    with pytest.raises(ValueError) as e:
        uavcomp.simulate(net, scheme="proposed4", drops=100)
    assert "proposed4" in str(e.value) and "k = 2" in str(e.value)


def test_simulation_does_not_depend_on_threads():
    net = uavcomp.Network()
    a = uavcomp.simulate(net, drops=10_000, seed=3, threads=1)
    b = uavcomp.simulate(net, drops=10_000, seed=3, threads=2)
    assert a["coverage"].tolist() == b["coverage"].tolist()
    assert a["rate"] == b["rate"]
    assert np.all(a["ci95"] > 0) and np.all(a["ci95"] < 0.05)


@pytest.mark.parametrize(
    "kwargs, word",
    [
        (dict(m=0.3), "Nakagami m"),
        (dict(density_per_km2=0.0), "density"),
        (dict(density_per_km2=float("nan")), "density"),
        (dict(k=0), "k"),
        (dict(k=-3), "k"),
        (dict(omega=-1.0), "spread"),
        (dict(heights=(300.0, 50.0)), "Hmax"),
        (dict(radius_m=-5.0), "radius"),
        (dict(alpha=2.0, radius_m=None), "α"),
    ],
)
def test_bad_keywords_raise_value_error(kwargs, word):
    with pytest.raises(ValueError) as e:
        uavcomp.Network(**kwargs)
    assert word in str(e.value)


def test_bad_call_arguments_raise_value_error():
    net = uavcomp.Network()
    with pytest.raises(TypeError, match="heights"):
        uavcomp.Network(heights="tall")
    with pytest.raises(ValueError, match="analysis"):
        net.evaluator("magic")
    with pytest.raises(ValueError, match="quantity"):
        net.evaluator("conditional-gamma").density("noise", [1.0])
    with pytest.raises(ValueError, match="threshold"):
        net.evaluator("exact").coverage([float("nan")])
    for kw, word in [
        (dict(scheme="best"), "scheme"),
        (dict(drops=0), "drops"),
        (dict(threads=0), "threads"),
        (dict(threads=10**8), "threads"),
        (dict(thresholds_db=[float("inf")]), "threshold"),
    ]:
        with pytest.raises(ValueError, match=word):
            uavcomp.simulate(net, **kw)


def test_any_array_layout_is_accepted():
    ev = uavcomp.Network().evaluator("conditional-gamma")
    base = np.array(THRESHOLDS_DB)
    want = ev.coverage(base)
    fortran = np.asfortranarray(np.stack([base, base], axis=1))[:, 1]
    strided = np.array([x for t in THRESHOLDS_DB for x in (t, 99.0)])[::2]
    reversed_view = base[::-1][::-1]
    ints = np.array([-10, -5, 0, 5, 10], dtype=np.int32)
    for arr in [THRESHOLDS_DB, tuple(THRESHOLDS_DB), fortran, strided, reversed_view, ints, base.astype(np.float32)]:
        got = ev.coverage(arr)
        assert got.dtype == np.float64 and got.shape == (5,)
        assert got.tolist() == want.tolist()
    # coverage decreases in the threshold, as a probability must
    assert np.all(np.diff(want) < 0) and np.all((want > 0) & (want < 1))


def test_case_studies_return_trajectories():
    f = uavcomp.formation_case_study(seed=1, dt_out=10.0)
    n = len(f["t"])
    assert f["x"].shape == (n, 3) and f["v"].shape == (n, 3) and f["uav"].shape == (n,)
    assert set(np.unique(f["uav"]).tolist()) == set(range(f["offsets"].shape[0] + 1))
    assert np.isfinite(f["x"]).all()
    t = uavcomp.tracking_case_study(seed=1, dt_out=0.5)
    assert t["ue_x"].shape == (len(t["ue_t"]), 2)
    assert t["impulses"] > 0
    with pytest.raises(ValueError, match="dt_out"):
        uavcomp.tracking_case_study(dt_out=0.0)


def test_sigint_interrupts_a_long_call_within_a_second():
    # The child gets Python's default Ctrl-C handler explicitly: a child of a shell's background
    # job inherits SIGINT as ignored, and Python then installs no KeyboardInterrupt handler (a
    # CI run started with `… &` failed here by timeout, not by the code under test).
    code = (
        "import signal, time, uavcomp\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "net = uavcomp.Network()\n"
        "print('ready', flush=True)\n"
        "t0 = None\n"
        "try:\n"
        "    uavcomp.simulate(net, drops=10**10, threads=1)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(1.0)  # well inside the call
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    try:
        out, _ = p.communicate(timeout=10)
    finally:
        p.kill()
    elapsed = time.monotonic() - t0
    assert "interrupted" in out
    assert elapsed < 1.0, f"took {elapsed:.2f} s to stop"


def test_study_from_a_dict_equals_the_cli_study(tmp_path):
    plan = {
        "fixed": {"radius": 1500.0, "drops": 4146, "thresholds_db": [-5.0, 0.0, 5.0]},
        "axis": [
            {"name": "alpha", "values": [2.5, 3.5]},
            {"name": "scheme", "values": ["proposed2", "without"]},
        ],
        "outputs": {"analysis": ["paper"]},
    }
    res = uavcomp.study(plan, out=str(tmp_path / "py"), threads=2)
    cli_out = tmp_path / "cli"
    r = subprocess.run(
        [cli_binary(), "study", str(ROOT / "docs" / "studies" / "ci-small.toml"), "--out", str(cli_out)],
        capture_output=True, text=True, timeout=600, check=False,
    )
    assert r.returncode == 0, r.stderr
    # The same points, thresholds and drops: the same tables, byte for byte.
    for table in ("coverage.csv", "rate.csv"):
        assert (tmp_path / "py" / table).read_bytes() == (cli_out / table).read_bytes()
    cov = res["coverage"]
    n = len(cov["threshold_db"])
    assert n == 4 * 3
    assert all(len(v) == n for v in cov.values())
    with pytest.raises(ValueError):
        uavcomp.study({"fixed": {"alpha": -1.0}})


def test_study_exposes_the_density_table_equal_to_its_csv(tmp_path):
    plan = {
        "fixed": {"radius": 1500.0, "drops": 4146, "seed": 3, "thresholds_db": [0.0]},
        "axis": [{"name": "height", "values": [50.0, 200.0]}],
        "outputs": {
            "analysis": ["conditional-gamma", "exact"],
            "plots": False,
            "density": {"bins": 5, "signal": [1e-9, 1e-3], "interference": [1e-10, 1e-3],
                        "sir": [1e-2, 1e3]},
        },
    }
    res = uavcomp.study(plan, out=str(tmp_path / "d"), threads=1)
    d = res["density"]
    n = 2 * 3 * 5  # points × quantities × bins
    assert all(len(v) == n for v in d.values()), {k: len(v) for k, v in d.items()}
    # The same cells as density.csv, read independently by the csv module.
    with open(tmp_path / "d" / "density.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == n
    for col in ("x", "sim_count", "sim_total", "analysis_conditional-gamma_density"):
        want = np.array([float(r[col]) if r[col] else np.nan for r in rows])
        np.testing.assert_array_equal(d[col], want)
    assert list(d["quantity"]) == [r["quantity"] for r in rows]
    assert set(d["quantity"]) == {"signal", "interference", "sir"}
    # The exact route has no density: every cell empty (an all-empty column stays str), and no
    # error is recorded for that (meta.json's density_notes says why).
    assert [str(v) for v in d["analysis_exact_density"]] == [""] * n
    assert list(d["analysis_exact_variant"]) == ["exact"] * n
    assert res["analysis_errors"] == []
    # The height axis: every point at one height (hmin = hmax).
    np.testing.assert_array_equal(res["coverage"]["hmin_m"], res["coverage"]["hmax_m"])
    assert sorted(set(res["coverage"]["hmin_m"].tolist())) == [50.0, 200.0]
    # A study without [outputs.density] has no density table.
    plan["outputs"].pop("density")
    assert "density" not in uavcomp.study(plan, out=str(tmp_path / "nod"), threads=1)


def test_study_exposes_the_recorded_analysis_errors(tmp_path):
    # Point 1 has Hmin = 0.1 m < 1e-3·Hmax: the paper's moment route refuses it, the exact route
    # (k = 1, closed form) answers; the study completes.
    plan = {
        "fixed": {"radius": 1500.0, "drops": 4146, "seed": 3, "scheme": "without",
                  "thresholds_db": [-5.0, 0.0, 5.0]},
        "axis": [{"name": "hmin", "values": [50.0, 0.1]}],
        "outputs": {"analysis": ["paper", "exact"], "plots": False},
    }
    res = uavcomp.study(plan, out=str(tmp_path / "e"), threads=1)
    errs = res["analysis_errors"]
    meta = json.loads((tmp_path / "e" / "meta.json").read_text())
    assert errs == meta["analysis_errors"]
    assert len(errs) == 1
    e = errs[0]
    assert (e["point"], e["analysis"], e["kind"]) == (1, "paper", "unsupported")
    assert "point 1" in e["message"] and "hmin=0.1" in e["message"]
    cov = res["coverage"]
    at1 = cov["point"] == 1
    assert np.isnan(cov["analysis_paper_coverage"][at1]).all()
    assert not np.isnan(cov["analysis_paper_coverage"][~at1]).any()
    assert not np.isnan(cov["analysis_exact_coverage"]).any()
