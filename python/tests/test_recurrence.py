"""A recurrence, G[0,inf) F[0,T] p, from Python: compiled on its clock
(docs/recurrence.md), its value, the clock's stage, and the closed loop that
restarts the clock at each visit, as the CLI does."""

import json

import pytest

import hjc
from conftest import SPECS, run

# x' = u + d, |u| <= 1, |d| <= 0.5: the controller reaches 0 at 0.5 and stays,
# so only the first window binds: V = min(1, 2 - |x|) (within a cell, 0.05).
LINE = """
system line {
  state { x in [-4, 4] nodes 161 }
  control u in [-1, 1]
  disturbance d in [-0.5, 0.5]
  dynamics { x' = u + d }
}
pred p = 1 - abs(x)
spec visit = G[0, inf) F[0, 2] p
"""


@pytest.fixture
def visit(scratch):
    spec = scratch / "visit.stl"
    spec.write_text(LINE)
    return hjc.compile(spec, clock_samples=32, threads=2, quiet=True), spec


def test_the_value_is_the_first_window(visit):
    sol, _ = visit
    for x in [-3.0, -1.5, 0.0, 0.5, 2.5]:
        assert abs(sol.value([[x]])[0] - min(1.0, 2.0 - abs(x))) <= 0.05, x
    stage = sol.stages[0]
    assert stage["t0"] == 0 and stage["t1"] == 2.0  # the clock c in [0, T]
    assert stage["converged"]["residual"] <= 1e-4


def test_simulate_restarts_the_clock_as_the_cli(visit, scratch, hjc_exe):
    sol, spec = visit
    path = scratch / "visit.h5"
    sol.save(path)
    sim = hjc.simulate(hjc.PlanController(sol, duration=8.0), [1.5])
    r = run([hjc_exe, "simulate", str(path), "--from", "x=1.5", "--duration", "8", "--json"])
    assert r.returncode == 0, r.stderr
    cli = json.loads(r.stdout)
    assert sim.robustness == cli["robustness"] and sim.events == cli["events"]
    assert sim.satisfied and abs(sim.value_at_start - 0.5) <= 0.05
    assert any("the clock restarts" in e["text"] for e in sim.events)
    assert len(sim) == cli["samples"] and abs(sim.t[-1] - 8.0) < 1e-9
