#!/usr/bin/env python3
"""Time and peak memory of one `luenberger.linearize_urdf` call on a serial chain (issue #16).

Each run is a fresh Python process that imports only `luenberger` (so numpy, scipy or control
loaded by other scripts do not count), loads and linearizes a chain of LINKS revolute joints at
q0 = 0.1, and prints wall time, CPU time (`time.process_time`) and the process's peak RSS
(`resource.getrusage`), with the RSS after the import for reference.

Usage:  python3 tools/linearize_memory.py [--links 1000] [--runs 3]
Needs:  the `luenberger` package importable (pip install ./crates/luenberger-py, or PYTHONPATH).
Writes: nothing (the URDF goes to a temporary directory).
"""
import argparse
import os
import pathlib
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))

# Linux keeps a process's peak RSS across fork and exec, so this parent stays small: the chain is
# written by a child (tools/chain_urdf.py), and the measuring children start from here.
WRITE = r"""
import sys
sys.path.insert(0, sys.argv[1])
from chain_urdf import chain_urdf
open(sys.argv[2], "w").write(chain_urdf(int(sys.argv[3])))
"""
CHILD = r"""
import resource, sys, time
import luenberger
path, links = sys.argv[1], int(sys.argv[2])
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
t0, c0 = time.perf_counter(), time.process_time()
lin = luenberger.linearize_urdf(path, [0.1] * links)
t1, c1 = time.perf_counter(), time.process_time()
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"{links} links (n = {lin.A.shape[0]}): wall {1e3 * (t1 - t0):.0f} ms, "
      f"CPU {1e3 * (c1 - c0):.0f} ms, peak RSS {peak:.0f} MB (after the import {before:.0f} MB)")
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--links", type=int, default=1000)
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp) / f"chain{args.links}.urdf"
        subprocess.run([sys.executable, "-c", WRITE, HERE, str(path), str(args.links)], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        print("load average:", " ".join(f"{x:.2f}" for x in os.getloadavg()))
        for _ in range(args.runs):
            subprocess.run([sys.executable, "-c", CHILD, str(path), str(args.links)], check=True)


if __name__ == "__main__":
    main()
