"""The paper's Fig. 8 (left panel) from Python: coverage probability vs SIR threshold at
λ = 16 /km² for α = 2.4 and 2.8 — the exact analysis (lines), the paper's Theorem 3 as printed
(dashed) and a Monte Carlo simulation with 95 % intervals (markers).

    pip install ./crates/python matplotlib
    python crates/python/examples/fig8.py            # writes fig8_python.png
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import uavcomp

thresholds_db = np.arange(-10.0, 20.1, 2.0)
drops = int(sys.argv[1]) if len(sys.argv) > 1 else 50_000

fig, ax = plt.subplots(figsize=(6.4, 4.4))
for alpha, colour in [(2.4, "tab:blue"), (2.8, "tab:red")]:
    net = uavcomp.Network(density_per_km2=16, alpha=alpha)
    exact = net.evaluator("exact").coverage(thresholds_db)
    ax.plot(thresholds_db, exact, color=colour, label=f"Anal. (exact) α = {alpha}")
    try:
        paper = net.evaluator("paper").coverage(thresholds_db)
        ax.plot(thresholds_db, paper, color=colour, ls="--", label=f"Theorem 3 as printed α = {alpha}")
    except uavcomp.UnsupportedError as e:
        print(f"paper's analysis not drawn at α = {alpha}: {e}")
    sim = uavcomp.simulate(net, thresholds_db=thresholds_db, drops=drops, seed=20240101, threads=2)
    ax.errorbar(thresholds_db, sim["coverage"], yerr=sim["ci95"], fmt="o", ms=4,
                color=colour, mfc="white", zorder=3, label=f"Sim. α = {alpha} ({drops} drops)")
ax.set_xlabel("SIR threshold γ (dB)")
ax.set_ylabel("coverage probability P(SIR > γ)")
ax.set_ylim(0, 1.02)
ax.grid(alpha=0.3)
ax.legend(fontsize=8, loc="lower left")
fig.tight_layout()
fig.savefig("fig8_python.png", dpi=150)
print("wrote fig8_python.png")
