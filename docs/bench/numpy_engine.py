#!/usr/bin/env python3
"""The proposed-scheme Monte Carlo model of uavcomp in vectorised numpy, for a side-by-side
speed ratio with the Rust engine (`cargo bench -p uavcomp-montecarlo --bench drops`).

Same model as the engine's fast path (docs/model.md): a disk of radius R with a PPP of density
lambda; the k serving UAVs are the k nearest horizontally, built as u_n = E_1 + ... + E_n with
E_i ~ Exp(1) (u = lambda*pi*r^2); a drop with u_k > lambda*pi*R^2 (fewer than k UAVs) is an
outage; the interferers beyond are Poisson(lambda*pi*R^2 - u_k) points uniform in u on
(u_k, lambda*pi*R^2]; heights U(50, 300) m; d^2 = u/(lambda*pi) + h^2; path gain d^-alpha;
Nakagami-m power gains Gamma(m, Omega/m), independent for serving and interfering links;
S = (sum_i sqrt(path_i * gain_i))^2, I = sum path*gain, coverage = P(S/I > threshold).

Install and run (one thread, from the repository root):
    python3 -m venv .venv-bench && .venv-bench/bin/pip install numpy
    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv-bench/bin/python docs/bench/numpy_engine.py

Prints one JSON object: drops per second (best of the repeats) and the coverage at the
thresholds, so that the numbers can be checked against the engine's before the speeds are
compared.
"""

import json
import sys
import time

import numpy as np

LAMBDA = 16e-6  # per m^2 (16 per km^2)
RADIUS = 3000.0  # m
ALPHA = 2.8
M, OMEGA = 2.0, 1.0
K = 4
HMIN, HMAX = 50.0, 300.0
THRESHOLDS_DB = np.arange(-10, 21, dtype=float)


def batch(rng, drops):
    """Covered counts at every threshold for `drops` drops."""
    lam_pi = LAMBDA * np.pi
    u_max = lam_pi * RADIUS**2
    u = np.cumsum(rng.exponential(size=(drops, K)), axis=1)
    uk = u[:, -1]
    ok = uk <= u_max
    h = rng.uniform(HMIN, HMAX, size=(drops, K))
    path = (u / lam_pi + h * h) ** (-ALPHA / 2)
    amp2 = rng.gamma(M, OMEGA / M, size=(drops, K))
    t = np.sqrt(path * amp2).sum(axis=1)
    s = t * t
    rest = np.where(ok, u_max - uk, 0.0)
    n = rng.poisson(rest)
    owner = np.repeat(np.arange(drops), n)
    v = uk[owner] + rest[owner] * rng.random(owner.size)
    hi = rng.uniform(HMIN, HMAX, size=owner.size)
    contrib = (v / lam_pi + hi * hi) ** (-ALPHA / 2) * rng.gamma(M, OMEGA / M, size=owner.size)
    interference = np.bincount(owner, weights=contrib, minlength=drops)
    with np.errstate(divide="ignore"):
        sir = np.where(interference > 0, s / np.where(interference > 0, interference, 1.0), np.inf)
    sir = np.where(ok, sir, 0.0)  # short drops: outage
    gam = 10.0 ** (THRESHOLDS_DB / 10.0)
    return (sir[:, None] > gam[None, :]).sum(axis=0), int(owner.size)


def main():
    drops, repeats, batches = 4096, 5, 8
    rng = np.random.default_rng(1)
    batch(rng, drops)  # warm-up
    best = 0.0
    covered = np.zeros(THRESHOLDS_DB.size, dtype=np.int64)
    total = 0
    interferers = 0
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(batches):
            c, m = batch(rng, drops)
            covered += c
            total += drops
            interferers += m
        best = max(best, batches * drops / (time.perf_counter() - t0))
    json.dump(
        {
            "numpy": np.__version__,
            "python": sys.version.split()[0],
            "drops_per_second_best": round(best),
            "interferers_per_drop": interferers / total,
            "drops": total,
            "coverage": {f"{g:g} dB": c / total for g, c in zip(THRESHOLDS_DB, covered)},
        },
        sys.stdout,
        indent=1,
    )
    print()


if __name__ == "__main__":
    main()
