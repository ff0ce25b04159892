"""Kepler-62 f's obliquity under the 4th-order secular orbit and the N-body orbit, from
Python (the seed paper's point c), plotted if matplotlib is installed.

    pip install ./python            # from the repository root (builds the Rust code)
    python examples/python/quickstart.py
"""
import os

import milank

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
CASE = os.path.join(ROOT, "validation", "cases", "kepler62_A.toml")

runs = {m: milank.run(CASE, model=m, years=2e4, output_years=20) for m in ("rd4", "nbody")}
for m, r in runs.items():
    f = r.summary["bodies"]["f"]
    print(f"{m:>5}: obliquity {f['obliquity_min_deg']:.4f}-{f['obliquity_max_deg']:.4f} deg")
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("(matplotlib not installed: no figure)")
else:
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for m, r in runs.items():
        f = r.bodies["f"]
        ax.plot(f["time_yr"] / 1e3, f["obliquity_deg"], label=m)
    ax.set_xlabel("time (kyr)")
    ax.set_ylabel("obliquity of f (deg)")
    ax.legend()
    fig.tight_layout()
    fig.savefig("kepler62f_obliquity.png", dpi=150)
    print("wrote kepler62f_obliquity.png")
