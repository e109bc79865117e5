"""hjc.compile against `hjc compile`: the same spec, settings and output file,
alternating runs, median wall time of each (a benchmark, not a test).

    PYTHONPATH=build/python python3 python/bench/compile_vs_cli.py build/cli/hjc specs/drone.stl [--runs 7] [--nodes N] [--threads T]

Both write the .h5 (the CLI always does); the Python figure includes the
module's call overhead, the CLI's its process start. Wall and CPU time
(user + system, of the child for the CLI, of this process for Python): on a
shared machine the minimum and the CPU time are the steadier figures.
"""

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import hjc


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("hjc_exe")
    ap.add_argument("spec")
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--nodes", type=int, default=None)
    ap.add_argument("--threads", type=int, default=0)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "v.h5")
        cli_args = [a.hjc_exe, "compile", a.spec, "-o", out, "--quiet"]
        kw = dict(output=out, quiet=True, threads=a.threads)
        if a.threads:
            cli_args += ["--threads", str(a.threads)]
        if a.nodes:
            cli_args += ["--nodes", str(a.nodes)]
            kw["nodes"] = a.nodes
        cli, py, cli_cpu, py_cpu = [], [], [], []

        def cpu(who):
            r = resource.getrusage(who)
            return r.ru_utime + r.ru_stime

        for _ in range(a.runs):
            t0, c0 = time.perf_counter(), cpu(resource.RUSAGE_CHILDREN)
            subprocess.run(cli_args, check=True)
            cli.append(time.perf_counter() - t0)
            cli_cpu.append(cpu(resource.RUSAGE_CHILDREN) - c0)
            t0, c0 = time.perf_counter(), cpu(resource.RUSAGE_SELF)
            hjc.compile(a.spec, **kw)
            py.append(time.perf_counter() - t0)
            py_cpu.append(cpu(resource.RUSAGE_SELF) - c0)
    mc, mp = statistics.median(cli), statistics.median(py)
    print(f"{a.spec} nodes={a.nodes or 'spec'} threads={a.threads or 'all'} runs={a.runs}")
    print(f"  hjc compile (CLI): median {mc:.3f} s  (min {min(cli):.3f}, max {max(cli):.3f})")
    print(f"  hjc.compile (Python): median {mp:.3f} s  (min {min(py):.3f}, max {max(py):.3f})")
    print(f"  CPU (user + system): CLI median {statistics.median(cli_cpu):.3f} s, "
          f"Python median {statistics.median(py_cpu):.3f} s")
    print(f"  Python / CLI, wall: median {mp / mc:.3f}, min {min(py) / min(cli):.3f}; "
          f"CPU: median {statistics.median(py_cpu) / statistics.median(cli_cpu):.3f}")


if __name__ == "__main__":
    sys.exit(main())
