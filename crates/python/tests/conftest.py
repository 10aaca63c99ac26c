"""Shared helpers of the pytest suite: the CLI binary to compare with."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def cli_binary():
    """The `uavcomp` CLI to compare with: $UAVCOMP_CLI, else the workspace's release build."""
    env = os.environ.get("UAVCOMP_CLI")
    candidates = [pathlib.Path(env)] if env else []
    candidates += [ROOT / "target" / "release" / "uavcomp", ROOT / "target" / "debug" / "uavcomp"]
    for c in candidates:
        if c.is_file():
            return str(c)
    pytest.fail(
        "no uavcomp CLI binary found (set UAVCOMP_CLI or run `cargo build --release -p uavcomp-cli`)"
    )


def cli(*args, check=True):
    """Runs the CLI; returns the completed process (exit code 0 asserted with `check`)."""
    out = subprocess.run(
        [cli_binary(), *args], capture_output=True, text=True, timeout=600, check=False
    )
    if check:
        assert out.returncode == 0, out.stderr
    return out


def cli_eval(*args):
    """`uavcomp eval --json ARGS` as a dict."""
    return json.loads(cli("eval", "--json", *args).stdout)
