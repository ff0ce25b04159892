"""Overhead of the Python API over the command line: the README's main job (Kepler-62 A,
RD4 + f's spin, 1 Myr) run alternately by `milank run` (a process, writing its CSVs) and by
`milank.run` (in this process, arrays in memory), best of N each; CPU and wall time.

    python examples/python/bench_overhead.py [N]     (after `pip install ./python`, `cargo build --release`)
"""
import os
import resource
import subprocess
import sys
import tempfile
import time

import milank

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CASE = os.path.join(ROOT, "validation", "cases", "kepler62_A.toml")
BIN = os.environ.get("MILANK_BIN", os.path.join(ROOT, "target", "release", "milank"))


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def self_cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    cli, py = [], []
    with tempfile.TemporaryDirectory() as d:
        for _ in range(n):
            c0, w0 = children_cpu(), time.perf_counter()
            subprocess.run([BIN, "run", CASE, "--out", os.path.join(d, "o"), "--quiet", "--force"],
                           check=True, stderr=subprocess.DEVNULL)
            cli.append((children_cpu() - c0, time.perf_counter() - w0))
            c0, w0 = self_cpu(), time.perf_counter()
            milank.run(CASE)
            py.append((self_cpu() - c0, time.perf_counter() - w0))
    bc, bp = min(cli), min(py)
    print(f"milank run (CLI):  best CPU {bc[0]:.3f} s, wall {bc[1]:.3f} s over {n}")
    print(f"milank.run (Python): best CPU {bp[0]:.3f} s, wall {bp[1]:.3f} s over {n}")
    print(f"Python / CLI: CPU {bp[0] / bc[0]:.3f}, wall {bp[1] / bc[1]:.3f}")


if __name__ == "__main__":
    main()
