"""Unbounded windows [a, inf) from Python: compile with converge settings,
the stages' convergence, V at any later t, and the closed loop for a
duration (docs/convergence.md). The exact values are those of
tests/e2e/test_unbounded.cpp: x' = u + d, |u| <= 1, |d| <= 0.5."""

import math

import pytest

import hjc

SPEC = """
system line {
  state { x in [-3, 3] nodes 121 }
  control u in [-1, 1]
  disturbance d in [-0.5, 0.5]
  dynamics { x' = u + d }
}
pred pad = 0.2 - abs(x - 2)
spec reach = F[0, inf) pad
spec grows = F[0, inf) x
"""


@pytest.fixture(scope="module")
def spec_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("unbounded") / "line.stl"
    path.write_text(SPEC)
    return path


def test_reach_forever_converges_to_the_exact_value(spec_file):
    sol = hjc.compile(spec_file, "reach", threads=1, quiet=True, converge={"tolerance": 1e-5, "window": 0.5})
    assert sol.value([-1.0]) == pytest.approx(0.2, abs=1e-3)
    assert sol.value([-1.0], t=40.0) == sol.value([-1.0])  # time-invariant
    (stage,) = sol.stages
    c = stage["converged"]
    assert math.isinf(stage["t1"]) and c["tolerance"] == 1e-5 and c["window"] == 0.5
    assert c["residual"] <= 1e-5 and c["converged_after"] <= 100
    r = c["residual_at_nodes"]
    assert r.shape == (121,) and r.max() == pytest.approx(c["largest_change"], rel=1e-6)


def test_the_closed_loop_runs_for_the_time_asked(spec_file):
    sol = hjc.compile(spec_file, "reach", threads=1, quiet=True)
    converged_after = sol.stages[0]["converged"]["converged_after"]
    assert hjc.PlanController(sol).horizon == converged_after
    ctl = hjc.PlanController(sol, duration=8.0)
    assert ctl.horizon == 8.0
    sim = hjc.simulate(ctl, [-1.0])
    assert sim.t[-1] == pytest.approx(8.0)
    assert sim.satisfied


def test_a_value_that_keeps_growing_is_refused(spec_file):
    with pytest.raises(hjc.SolveError, match="has not converged within 5"):
        hjc.compile(spec_file, "grows", threads=1, quiet=True, converge={"max_time": 5})
    with pytest.raises(ValueError, match="unknown key 'tol'"):
        hjc.compile(spec_file, "reach", threads=1, quiet=True, converge={"tol": 1e-3})
