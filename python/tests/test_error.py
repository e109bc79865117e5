"""The error estimate from Python: compile(error_estimate=True), Solution.error,
value(with_error=True) and error_estimate agree with `hjc eval --json` on the
same file; a Solution without an estimate says so; certify takes e as its
margin unless one is given, as `hjc certify` does."""

import json

import numpy as np
import pytest

import hjc
from conftest import SPECS, run


@pytest.fixture(scope="module")
def drone(tmp_path_factory):
    out = tmp_path_factory.mktemp("drone_error") / "drone.h5"
    sol = hjc.compile(SPECS / "drone.stl", threads=1, output=out, quiet=True, error_estimate=True)
    return sol, out


POINTS = np.array([[3.0, 3.0], [0.0, 0.0], [1.46189, 0.0707849], [-5.3, 2.25]])


def test_error_is_hjc_eval_s(drone, hjc_exe):
    sol, path = drone
    e = sol.error(POINTS)
    v, e2 = sol.value(POINTS, with_error=True)
    assert e.shape == (4,) and np.all(e >= 0)
    np.testing.assert_array_equal(e, e2)
    np.testing.assert_array_equal(v, sol.value(POINTS))
    for p, vi, ei in zip(POINTS, v, e):
        r = run([hjc_exe, "eval", str(path), "--at", f"px={p[0]!r},py={p[1]!r}", "--json"])
        assert r.returncode == 0, r.stderr
        j = json.loads(r.stdout)
        assert j["value"] == pytest.approx(vi, abs=1e-12)
        assert j["error"] == ei
        want = "satisfiable" if vi > ei else "unsatisfiable" if vi < -ei else "uncertain"
        assert j["verdict"] == want
    single = sol.value([3.0, 3.0], with_error=True)
    assert isinstance(single, tuple) and all(isinstance(x, float) for x in single)
    assert sol.error([3.0, 3.0]) == single[1]
    assert sol.error_estimate["order"] == 1.0  # the refinement advice's; e uses the order observed per node
    assert "Richardson" in sol.error_estimate["method"]
    assert "order p observed per node" in sol.error_estimate["method"]


def test_loaded_and_compiled_agree(drone):
    sol, path = drone
    back = hjc.load(path)
    np.testing.assert_array_equal(back.error(POINTS, t=5.1), sol.error(POINTS, t=5.1))
    np.testing.assert_array_equal(back.error(POINTS), sol.error(POINTS))


def test_without_an_estimate_error_raises(tmp_path):
    sol = hjc.compile(SPECS / "drone.stl", threads=1, nodes=41, quiet=True)
    assert sol.error_estimate is None
    with pytest.raises(ValueError, match="no error estimate: compile with error_estimate=True"):
        sol.error([[0.0, 0.0]])
    with pytest.raises(ValueError, match="no error estimate"):
        sol.value([[0.0, 0.0]], with_error=True)
    assert sol.value([0.0, 0.0]) < 0  # value() itself is unchanged


def test_certify_takes_e_as_its_margin(drone):
    sol, _ = drone
    cert = hjc.certify(sol, samples=80, seed=3, random=0, threads=1)
    assert cert.error_margin and cert.margin == 0.0
    assert cert.positive + cert.negative + cert.undecided == 80
    states = np.array([[ce["state"][0], ce["state"][1]] for ce in cert.counterexamples]).reshape(-1, 2)
    for ce, x in zip(cert.counterexamples, states):
        assert ce["margin"] == sol.error(x) and ce["claim"] in ("V > e", "V < -e")
    fixed = hjc.certify(sol, samples=80, seed=3, random=0, threads=1, margin=0.0)
    assert not fixed.error_margin
    assert fixed.positive + fixed.negative + fixed.undecided == 80
    assert fixed.undecided <= cert.undecided
