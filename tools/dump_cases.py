"""Writes sweep cases (tools/placement_cases.py) as JSON problems for the place_cases example.

Usage: /work/venv/bin/python tools/dump_cases.py small|large OUT.json
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
import placement_cases as pc  # noqa: E402

small, large = pc.sweep_cases()
cases = small if sys.argv[1] == "small" else large
out = []
for seed, n, m in cases:
    a, b, p = pc.make_case(seed, n, m)
    out.append({"seed": seed, "a": a.tolist(), "b": b.tolist(), "poles": [[z.real, z.imag] for z in p]})
with open(sys.argv[2], "w") as f:
    json.dump(out, f)
