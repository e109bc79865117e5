#!/usr/bin/env python3
"""The calibration of the error estimate (docs/accuracy.md, "Error bars").

Compiles each problem with a known answer with `hjc compile --error-estimate`
and compares the estimate e stored in the file with the true error of V:

  disk      F[0,1] (0.5 - norm(x, y)), x' = u, |u| <= 1: V = min(0.5, 1.5 - |x|)
  line      Counter-Example 1 (specs/line.stl, gra): V = max(min(1, 1 - x), -3 - x)
  di        the double integrator, G[0,5] |x| < 1, x' = v, v' = u, |u| <= 1:
            V = 1 - max(|x|, |x + v|v|/2|)
  air3d     specs/air3d.stl against the same problem on [-26, 40] x [-30, 30]
            with half the spacing (its edges too far away to matter there)
  story     specs/warehouse_story.stl at x0 = (3, 2.5, 9, 2.5): either 0.4,
            b_only -7, and -0.4 with B parked (warehouse_story_b_frozen.stl)

For every grid it prints, as Markdown: the grid and the coarser ones (the
second solve's, and the third's that gives the observed order), the
largest true error and the largest e, the share of the nodes where the true
error is at most e, the median of e / |true error| over the nodes where the
true error is above 1e-3, the share where |V| <= e (the verdict uncertain),
the nodes where |V| > e but the sign is wrong, and the share of random
points between the nodes (hjc eval --points) where the error is at most e.

    /usr/bin/python3 scripts/error_calibration.py                # about 4 minutes on two cores
    /usr/bin/python3 scripts/error_calibration.py --fine         # adds Air3D 51x40x50 and the story at 41 nodes
    /usr/bin/python3 scripts/error_calibration.py disk line      # some problems only

HJC (environment) names the hjc executable (default build/cli/hjc).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HJC = os.environ.get("HJC", os.path.join(ROOT, "build", "cli", "hjc"))

DISK = """system plane {
  state {
    x in [-2, 2] nodes 41
    y in [-2, 2] nodes 41
  }
  control u[2] in ball(0, 1)
  dynamics {
    x' = u[0]
    y' = u[1]
  }
}
pred disk = 0.5 - norm(x, y)
spec reach = F[0,1] disk
"""

DOUBLE_INTEGRATOR = """system di {
  state {
    x in [-2, 2] nodes 81
    v in [-2, 2] nodes 81
  }
  control u in [-1, 1]
  dynamics {
    x' = v
    v' = u
  }
}
pred inside = 1 - abs(x)
spec stay = G[0,5] inside
"""


def run(args, threads):
    out = subprocess.run([HJC] + args + ["--threads", str(threads)], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"error_calibration.py: hjc {' '.join(args)} failed:\n{out.stderr}")
    return out.stdout


def compile_spec(spec, name, nodes, out, threads, estimate=True, horizon=None):
    """V(., 0) only (`--every` the horizon: no snapshots between), with the estimate."""
    args = ["compile", spec, "--spec", name, "--nodes", nodes, "-o", out, "-q"]
    if horizon:
        args += ["--every", str(horizon)]
    if estimate:
        args.append("--error-estimate")
    run(args, threads)
    with h5py.File(out) as f:
        names = [n.decode() for n in f["grid/names"][()]]
        grid = dict(names=names, points=[f["grid/points/" + n][()] for n in names],
                    periodic=[bool(p) for p in f["grid/periodic"][()]], lower=f["grid/lower"][()],
                    upper=f["grid/upper"][()])
        V = f["value"][()]
        e = f["error"][()].astype(float) if estimate else None
    return grid, V, e


def interpolate_to(grid, V, points):
    """V (on `grid`) multilinear at the tensor grid `points` (one 1-D array per axis)."""
    A = V
    for k, xs in enumerate(points):
        x0 = grid["points"][k]
        n = len(x0)
        if grid["periodic"][k]:
            h = (grid["upper"][k] - grid["lower"][k]) / n
            s = (xs - grid["lower"][k]) / h
            i0 = np.floor(s).astype(int)
            w = s - i0
            i0, i1 = i0 % n, (i0 + 1) % n
        else:
            h = (grid["upper"][k] - grid["lower"][k]) / (n - 1)
            s = (xs - grid["lower"][k]) / h
            i0 = np.clip(np.floor(s).astype(int), 0, n - 2)
            w = s - i0
            i1 = i0 + 1
        A = np.moveaxis(A, k, 0)
        shape = (len(xs),) + (1,) * (A.ndim - 1)
        A = A[i0] * (1 - w).reshape(shape) + A[i1] * w.reshape(shape)
        A = np.moveaxis(A, 0, k)
    return A


def off_node(path, grid, exact, workdir, count=2000, seed=1):
    """Random points between the nodes: the share where |V(x) - exact(x)| <= e(x) (hjc eval --points)."""
    rng = np.random.default_rng(seed)
    pts = np.stack([rng.uniform(lo, hi, count) for lo, hi in zip(grid["lower"], grid["upper"])], axis=1)
    csv = os.path.join(workdir, "points.csv")
    with open(csv, "w") as f:
        f.write(",".join(grid["names"]) + "\n")
        for p in pts:
            f.write(",".join(f"{c:.17g}" for c in p) + "\n")
    rows = json.loads(subprocess.run([HJC, "eval", path, "--points", csv, "--json"], capture_output=True, text=True,
                                     check=True).stdout)
    v = np.array([r["value"] for r in rows])
    e = np.array([r["error"] for r in rows])
    return float(np.mean(np.abs(v - exact(pts)) <= e))


def row(label, coarse, V, e, err, covered_off=None):
    a = np.abs(err)
    big = a > 1e-3
    median = float(np.median(e[big] / a[big])) if big.any() else float("nan")
    certain = np.abs(V) > e
    wrong = int(np.sum(certain & (np.sign(V) != np.sign(V - err))))
    off = "-" if covered_off is None else f"{100 * covered_off:.1f}%"
    print(f"| {label} | {coarse} | {a.max():.3g} | {e.max():.3g} | {100 * np.mean(a <= e):.1f}% | "
          f"{median:.2f} ({int(big.sum())}) | {100 * np.mean(~certain):.1f}% | {wrong} | {off} |")


HEADER = ("| grid | coarser grids | max true error | max e | true error <= e (nodes) | median e / true error "
          "(nodes above 1e-3) | uncertain: abs V <= e | wrong sign where abs V > e | true error <= e (random points) |\n"
          "|---|---|---|---|---|---|---|---|---|")


def coarse_text(nodes, periodic):
    """The coarser grid, and the third one where every axis of the coarser can be halved again into at least the
    7 nodes weno5 reads around a node (else there is none: order 1)."""
    coarse = [(n + 1) // 2 for n in nodes]
    text = " x ".join(str(n) for n in coarse)
    if all(n >= (8 if p else 5) and (n + 1) // 2 >= 7 for n, p in zip(coarse, periodic)):
        text += ", " + " x ".join(str((n + 1) // 2) for n in coarse)
    return text


def exact_problem(title, spec_text, spec_file, name, grids, exact, workdir, threads, horizon):
    print(f"\n### {title}\n\n{HEADER}")
    spec = spec_file or os.path.join(workdir, name + ".stl")
    if spec_text:
        with open(spec, "w") as f:
            f.write(spec_text)
    for nodes in grids:
        out = os.path.join(workdir, f"{name}_{nodes}.h5")
        grid, V, e = compile_spec(spec, name, str(nodes), out, threads, horizon=horizon)
        mesh = np.meshgrid(*grid["points"], indexing="ij")
        err = V - exact(np.stack([m.ravel() for m in mesh], axis=1)).reshape(V.shape)
        d = len(grid["names"])
        covered = off_node(out, grid, exact, workdir)
        row(" x ".join([str(nodes)] * d), coarse_text([nodes] * d, [False] * d), V, e, err, covered)


def air3d(workdir, threads, fine):
    print("\n### Air3D against a larger domain with half the spacing\n\n" + HEADER)
    text = open(os.path.join(ROOT, "specs", "air3d.stl")).read()
    big = text.replace("x   in [-6, 20]", "x   in [-26, 40]").replace("y   in [-10, 10]", "y   in [-30, 30]")
    spec, spec_big = os.path.join(workdir, "air3d.stl"), os.path.join(workdir, "air3d_big.stl")
    open(spec, "w").write(text)
    open(spec_big, "w").write(big)
    grids = [(27, 21, 25, 133, 121, 50), (39, 30, 38, 195, 177, 76)]
    if fine:
        grids.append((51, 40, 50, 255, 235, 100))
    for nx, ny, npsi, bx, by, bpsi in grids:
        out = os.path.join(workdir, f"air3d_{nx}.h5")
        grid, V, e = compile_spec(spec, "avoid", f"x={nx},y={ny},psi={npsi}", out, threads, horizon=2.8)
        bgrid, bV, _ = compile_spec(spec_big, "avoid", f"x={bx},y={by},psi={bpsi}", os.path.join(workdir, "big.h5"),
                                    threads, estimate=False, horizon=2.8)
        err = V - interpolate_to(bgrid, bV, grid["points"])
        row(f"{nx} x {ny} x {npsi}", coarse_text([nx, ny, npsi], [False, False, True]), V, e, err)


def story(workdir, threads, fine):
    print("\n### The warehouse story at x0 = (3, 2.5, 9, 2.5)\n")
    print("| grid | coarser grids | spec | exact | V(x0) | e(x0) | true error | true error <= e | verdict |\n"
          "|---|---|---|---|---|---|---|---|---|")
    grids = [(21, 11), (31, 16)] + ([(41, 21)] if fine else [])
    cases = [("warehouse_story.stl", "either", 0.4), ("warehouse_story.stl", "b_only", -7.0),
             ("warehouse_story_b_frozen.stl", "either", -0.4)]
    for nx, ny in grids:
        for file, name, exact in cases:
            out = os.path.join(workdir, "story.h5")
            compile_spec(os.path.join(ROOT, "specs", file), name, f"ax={nx},ay={ny},bx={nx},by={ny}", out,
                         threads, horizon=60)
            r = json.loads(subprocess.run([HJC, "eval", out, "--at", "ax=3,ay=2.5,bx=9,by=2.5", "--json"],
                                          capture_output=True, text=True, check=True).stdout)
            v, e = r["value"], r["error"]
            label = name + (" (B parked)" if "frozen" in file else "")
            print(f"| {nx} x {ny} x {nx} x {ny} | {coarse_text([nx, ny, nx, ny], [False] * 4)} | {label} | {exact:g} | {v:.4f} | {e:.3g} | {abs(v - exact):.4f} | "
                  f"{'yes' if abs(v - exact) <= e else 'no'} | {r['verdict']} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("parts", nargs="*", metavar="PART", help="disk, line, di, air3d, story (default: all)")
    parser.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--fine", action="store_true", help="adds Air3D 51x40x50 and the story at 41 nodes")
    a = parser.parse_args()
    for p in a.parts:
        if p not in ("disk", "line", "di", "air3d", "story"):
            parser.error(f"unknown part '{p}' (disk, line, di, air3d, story)")
    if not os.access(HJC, os.X_OK):
        sys.exit(f"error_calibration.py: no hjc at {HJC} (build it first, or set HJC)")
    want = lambda p: not a.parts or p in a.parts
    print("## Calibration of the error estimate (hjc compile --error-estimate)")
    with tempfile.TemporaryDirectory() as work:
        if want("disk"):
            exact_problem("Reach a disk (exact)", DISK, None, "reach", [41, 81, 161],
                          lambda p: np.minimum(0.5, 1.5 - np.hypot(p[:, 0], p[:, 1])), work, a.threads, 1)
        if want("line"):
            exact_problem("Counter-Example 1 (exact)", None, os.path.join(ROOT, "specs", "line.stl"), "gra",
                          [151, 301, 601, 1201],
                          lambda p: np.maximum(np.minimum(1, 1 - p[:, 0]), -3 - p[:, 0]), work, a.threads, 4)
        if want("di"):
            exact_problem("The double integrator (exact)", DOUBLE_INTEGRATOR, None, "stay", [41, 81, 161],
                          lambda p: 1 - np.maximum(np.abs(p[:, 0]), np.abs(p[:, 0] + p[:, 1] * np.abs(p[:, 1]) / 2)),
                          work, a.threads, 5)
        if want("air3d"):
            air3d(work, a.threads, a.fine)
        if want("story"):
            story(work, a.threads, a.fine)


if __name__ == "__main__":
    main()
