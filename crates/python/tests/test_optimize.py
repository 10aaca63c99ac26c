"""uavcomp.optimize against the CLI: the same optimum, bit for bit, from a file and from a dict;
errors as the package's exception types."""

import json
import tomllib

import pytest

import uavcomp
from conftest import cli

# The paper's channel with k = 1, m = 2 (the closed k = 1 form: fast): the largest area
# spectral efficiency over (height, density) whose coverage at 0 dB stays >= 0.35.
PLAN = """
[fixed]
k = 1
drops = 6000
seed = 3

[[variable]]
name = "height"
bounds = [10.0, 300.0]

[[variable]]
name = "lambda"
bounds = [2.0, 40.0]

[objective]
maximise = "area_spectral_efficiency"

[[constraint]]
quantity = "coverage"
threshold_db = 0.0
at_least = 0.35

[optimizer]
max_iterations = 40

[verify]
curve_points = 7
"""


def test_optimize_equals_the_cli_bit_for_bit(tmp_path):
    plan = tmp_path / "plan.toml"
    plan.write_text(PLAN)
    cli("optimize", "--quiet", "--threads", "1", str(plan), "--out", str(tmp_path / "cli"))
    want = json.loads((tmp_path / "cli" / "optimum.json").read_text())
    got = uavcomp.optimize(str(plan), out=tmp_path / "py", threads=2)
    assert isinstance(got, uavcomp.OptimizeResult) and got.feasible
    got = dict(got)
    assert got["run"]["threads"] == 2
    for d in (want, got):
        d.pop("run")
    # Exact float equality everywhere: the same code path and an exact JSON round trip.
    assert got == want
    for f in ("evaluations.csv", "curves.csv", "sensitivity.csv", "optimum.toml"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    # The same problem as a dict: the same report, its id included (the canonical TOML's).
    from_dict = dict(uavcomp.optimize(tomllib.loads(PLAN), out=tmp_path / "dict"))
    from_dict.pop("run")
    assert from_dict == want


def test_optimize_result_is_a_read_only_mapping(tmp_path):
    res = uavcomp.optimize(tomllib.loads(PLAN), out=tmp_path / "r")
    assert res.variables[0]["name"] == "height" and res.objective["unit"] == "bit/s/Hz/km²"
    with pytest.raises(AttributeError):
        res.feasible = False
    assert json.loads(res.to_json())["constraints"][0]["met"] is True


def test_optimize_errors(tmp_path):
    bad = tomllib.loads(PLAN)
    bad["variable"][0]["name"] = "heigth"
    with pytest.raises(ValueError, match="'heigth'"):
        uavcomp.optimize(bad, out=tmp_path / "a")
    inverted = tomllib.loads(PLAN)
    inverted["variable"][0]["bounds"] = [300.0, 10.0]
    with pytest.raises(ValueError, match="lo < hi"):
        uavcomp.optimize(inverted, out=tmp_path / "b")
    meta = tomllib.loads(PLAN)
    meta["objective"] = {"maximise": "reliability", "threshold_db": 0.0, "reliability": 0.9}
    with pytest.raises(uavcomp.UnsupportedError, match="not implemented yet"):
        uavcomp.optimize(meta, out=tmp_path / "c")
    wide = tomllib.loads(PLAN)
    wide["variable"].append({"name": "k", "bounds": [1, 20]})
    wide["fixed"].pop("k")
    with pytest.raises(uavcomp.UnsupportedError, match="analysis 'exact' cannot evaluate"):
        uavcomp.optimize(wide, out=tmp_path / "d")
    with pytest.raises(TypeError, match="problem must be"):
        uavcomp.optimize(42)
    with pytest.raises(FileNotFoundError):
        uavcomp.optimize(str(tmp_path / "missing.toml"))
    assert not (tmp_path / "a").exists()
