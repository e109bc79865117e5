"""The drone (specs/drone.stl, Example 1 of the paper, at its own 121 x 121
grid) compiled from Python agrees with `hjc eval` on the .h5 it wrote: the
same value and gradient to 1e-12, at t = 0 and between snapshots; and
hjc.load of that file gives the same values as the solution in memory."""

import json

import numpy as np
import pytest

import hjc
from conftest import SPECS, run

POINTS = [(3.0, 3.0), (0.0, 0.0), (-5.0, 0.0), (5.5, 5.5), (-11.7, 11.2), (2.25, -7.125)]


@pytest.fixture(scope="module")
def drone(tmp_path_factory):
    out = tmp_path_factory.mktemp("drone") / "drone.h5"
    sol = hjc.compile(SPECS / "drone.stl", output=out, threads=2, quiet=True)
    assert sol.path == str(out) and out.exists()
    return sol, out


def cli_eval(exe, path, t):
    args = [exe, "eval", str(path), "--json", "--time", repr(t)]
    for x, y in POINTS:
        args += ["--at", f"px={x!r},py={y!r}"]
    r = run(args)
    assert r.returncode == 0, r.stderr
    rows = json.loads(r.stdout)
    assert len(rows) == len(POINTS)
    return rows


@pytest.mark.parametrize("t", [0.0, 5.1, 9.9])
def test_value_and_gradient_agree_with_hjc_eval(drone, hjc_exe, t):
    sol, path = drone
    rows = cli_eval(hjc_exe, path, t)
    pts = np.array(POINTS)
    values = sol.value(pts, t)
    grads = sol.gradient(pts, t)
    for k, row in enumerate(rows):
        assert values[k] == pytest.approx(row["value"], abs=1e-12, rel=0)
        assert grads[k, 0] == pytest.approx(row["gradient"]["px"], abs=1e-12, rel=0)
        assert grads[k, 1] == pytest.approx(row["gradient"]["py"], abs=1e-12, rel=0)


def test_signs_as_the_readme_says(drone):
    sol, _ = drone
    v = sol.value([[3.0, 3.0], [0.0, 0.0]])
    assert v[0] > 0 > v[1]


def test_loaded_file_equals_the_solution_in_memory(drone):
    sol, path = drone
    back = hjc.load(path)
    assert back.path == str(path)
    assert back.axes == sol.axes == ["px", "py"]
    np.testing.assert_array_equal(back.times, sol.times)
    np.testing.assert_array_equal(back.values(), sol.values())
    pts = np.array(POINTS)
    np.testing.assert_array_equal(back.value(pts, 5.1), sol.value(pts, 5.1))
    np.testing.assert_array_equal(back.control(pts, 2.0), sol.control(pts, 2.0))


def test_save_writes_what_the_cli_reads(drone, hjc_exe, scratch):
    sol, _ = drone
    again = scratch / "again.h5"
    sol.save(again)
    rows = cli_eval(hjc_exe, again, 0.0)
    assert [r["value"] for r in rows] == pytest.approx(list(sol.value(np.array(POINTS))), abs=1e-12, rel=0)
