"""The seed paper's Fig. 5 in miniature from Python: Kepler-62 f's obliquity amplitude over
rotation period and initial obliquity (RD4 orbit computed once), as a numpy array.

    python examples/python/obliquity_map.py
"""
import os

import numpy as np

import milank

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
CASE = os.path.join(ROOT, "validation", "cases", "kepler62_A.toml")

periods = np.geomspace(0.3, 3.0, 12)
obliquities = np.linspace(0.0, 45.0, 7)
amp = milank.obliquity_map(CASE, "f", periods, obliquities, years=3e5)
print("amplitude (deg), rows: initial obliquity, columns: rotation period (d)")
print("        " + " ".join(f"{p:6.2f}" for p in periods))
for o, row in zip(obliquities, amp):
    print(f"{o:6.1f}: " + " ".join(f"{a:6.2f}" for a in row))
i, j = np.unravel_index(np.argmax(amp), amp.shape)
print(f"largest: {amp[i, j]:.2f} deg at P = {periods[j]:.3f} d, eps0 = {obliquities[i]} deg")
