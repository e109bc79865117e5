"""Solution.value(points, memory=...): V of a memory state of a conjunction
of reach tasks (docs/memory.md), as `hjc eval --memory` gives it: the 1-D
visit-both spec (V(0) = 1/6; with a achieved, V_{a}(0) = 0.3), the CLI's
numbers on the same file, +inf once nothing remains, and the errors."""

import json
import math

import numpy as np
import pytest

import hjc
from conftest import SPECS, run

BOTH = """
system line {
  state { x in [-4, 4] nodes 161 }
  control     u in [-1, 1]
  disturbance d in [-0.2, 0.2]
  dynamics { x' = u + d }
}
pred a = 0.3 - abs(x - 2)
pred b = 0.3 - abs(x + 2)
spec both = F[0,7] a & F[0,7] b
"""

POINTS = np.array([[0.0], [1.0], [-2.5], [3.2]])


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    d = tmp_path_factory.mktemp("memory")
    (d / "both.stl").write_text(BOTH)
    sol = hjc.compile(d / "both.stl", threads=1, quiet=True)
    sol.save(d / "both.h5")
    return sol, d / "both.h5"


def cli_eval(exe, path, memory, t=0.0):
    args = [exe, "eval", str(path), "--json", "--memory", memory, "--time", repr(t)]
    for (x,) in POINTS:
        args += ["--at", f"x={x!r}"]
    r = run(args)
    assert r.returncode == 0, r.stderr
    return [row["value"] for row in json.loads(r.stdout)]


@pytest.mark.parametrize("memory,cli,t", [("a", "a", 0.0), (["b"], "b", 0.0), ("", "", 0.0), ([], "", 0.0),
                                          ("a", "a", 5.0), (("b", "a"), "a,b", 0.0)])
def test_memory_values_are_hjc_eval_memory(both, hjc_exe, memory, cli, t):
    sol, path = both
    want = cli_eval(hjc_exe, path, cli, t)
    got = sol.value(POINTS, t, memory=memory)
    assert got.shape == (len(POINTS),)
    for g, w in zip(got, want):
        assert (w is None and math.isinf(g)) or g == w  # JSON has no infinity: null
    loaded = hjc.load(path)
    np.testing.assert_array_equal(loaded.value(POINTS, t, memory=memory), got)


def test_memory_states_mean_what_they_say(both):
    sol, _ = both
    assert sol.value([0.0], memory=[]) == pytest.approx(1 / 6, abs=0.03)  # both remain
    assert sol.value([0.0], memory="a") == pytest.approx(0.3, abs=0.03)   # only b remains
    assert sol.value([0.0], memory="a, b") == math.inf                     # nothing remains
    assert sol.value([0.0]) == sol.value([0.0], memory=None)
    g = sol.gradient(POINTS, memory="a")
    assert g.shape == (len(POINTS), 1)
    np.testing.assert_array_equal(sol.gradient(POINTS, memory="a,b"), np.zeros((len(POINTS), 1)))


def test_memory_errors(both):
    sol, _ = both
    with pytest.raises(ValueError, match="'c' is not a task of the memory; its tasks are a, b"):
        sol.value([0.0], memory="c")
    with pytest.raises(TypeError, match="memory must be"):
        sol.value([0.0], memory=3)
    drone = hjc.compile(SPECS / "drone.stl", nodes=21, threads=1, quiet=True)
    with pytest.raises(ValueError, match="no memory"):
        drone.value([0.0, 0.0], memory="a")
