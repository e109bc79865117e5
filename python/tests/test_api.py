"""The objects of parse / check / plan / compile: readable reprs, JSON,
the version, settings as the CLI's, save and load."""

import json
import re

import numpy as np
import pytest

import hjc
from conftest import SPECS, run


def test_version_is_the_cli_version(hjc_exe):
    r = run([hjc_exe, "--version"])
    assert r.returncode == 0
    assert r.stdout.strip().splitlines()[0] == f"hjc {hjc.__version__} (commit {hjc.__commit__})"
    assert re.fullmatch(r"\d+\.\d+\.\d+", hjc.__version__)


def test_parse_path_text_and_repr():
    f = hjc.parse(SPECS / "drone.stl")
    assert repr(f) == (f"<hjc.SpecFile {SPECS / 'drone.stl'}: system drone, 2-D (px, py), 2 predicates, "
                       "1 spec (comm_or_land)>")
    g = hjc.parse(str(SPECS / "drone.stl"))
    assert g.specs == ["comm_or_land"]
    t = hjc.parse(f.text, name="copy.stl")
    assert t.name == "copy.stl" and t.to_source() == f.to_source()
    j = json.loads(f.to_json())
    assert j["system"]["name"] == "drone"
    assert [s["name"] for s in j["system"]["states"]] == ["px", "py"]
    assert j["specs"][0]["formula"] == "in_range U[0, 10] pad | G[0, 10] in_range"


def test_check_and_plan():
    m = hjc.check(SPECS / "line.stl")
    assert m.axes == ["x"] and m.specs == ["gra", "reach", "terminal_only"]
    assert "system line, 1-D (x), 2 predicates, 3 specs (gra, reach, terminal_only)" in repr(m)
    j = json.loads(m.to_json())
    assert j["system"]["states"][0] == {"name": "x", "lo": -6.0, "hi": 6.0, "nodes": 1201, "periodic": False}
    assert j["system"]["controls"][0]["set"] == "box"
    p = hjc.plan(m, "gra")
    assert p.spec == "gra" and p.stages == 1
    assert "stage 1" in repr(p) and repr(p) == str(p)
    pj = json.loads(p.to_json())
    assert pj["spec"] == "gra" and len(pj["stages"]) == 1
    assert "digraph" in p.to_dot()
    # plan takes what check takes
    assert hjc.plan(SPECS / "drone.stl").spec == "comm_or_land"
    assert all(st["exactness"].startswith("exact: ") for st in pj["stages"])


NESTED = """
system line {
  state { x in [-4, 4] nodes 81 }
  control u in [-1, 1]
  dynamics { x' = u }
}
pred A   = 0.25 - abs(x + 2)
pred B   = 0.25 - abs(x - 2)
pred obs = abs(x) - 1
spec s = G[0,8] obs & F[0,4] (A & F[0,4] B)
"""


def test_plan_hand_over_clock():
    coarse, fine = hjc.plan(NESTED, clock_samples=2), hjc.plan(NESTED, clock_samples=8)
    assert json.loads(coarse.to_json())["clock_samples"] == 2
    assert json.loads(hjc.plan(NESTED).to_json())["clock_samples"] == 16
    assert fine.stages > coarse.stages
    assert any("hand-over clock" in n for n in coarse.notes)
    with pytest.raises(ValueError, match="clock_samples"):
        hjc.plan(NESTED, clock_samples=0)


def test_compile_settings_reach_the_solver(scratch):
    sol = hjc.compile(SPECS / "drone.stl", nodes={"px": 31, "py": 21}, scheme="eno3", rk=2, cfl=0.5, every=2.5,
                      store_precision="single", threads=1, quiet=True)
    assert sol.shape == (31, 21)
    s = json.loads(sol.settings_json)
    assert (s["scheme"], s["rk"], s["cfl"], s["threads"]) == ("eno3", 2, 0.5, 1)
    assert list(sol.stages[0]["times"]) == [0.0, 2.5, 5.0, 7.5, 10.0]
    assert sol.path is None
    out = scratch / "d.h5"
    sol.save(out)
    back = hjc.load(out)
    # single precision in the file: float32 of the values in memory
    np.testing.assert_array_equal(back.values(), sol.values().astype(np.float32).astype(np.float64))
    with pytest.raises(hjc.SolveError, match="memory"):
        hjc.compile(SPECS / "drone.stl", max_memory="1K", quiet=True)


def test_precision_reaches_the_settings_and_the_file(scratch):
    sol = hjc.compile(SPECS / "drone.stl", nodes=21, precision="single", threads=1, quiet=True)
    s = json.loads(sol.settings_json)
    # computed in single, nothing said about the file: it stores float32 too
    assert (s["precision"], s["store_precision"]) == ("single", "single")
    out = scratch / "single.h5"
    sol.save(out)
    back = hjc.load(out)
    assert json.loads(back.settings_json)["precision"] == "single"
    np.testing.assert_array_equal(back.values(), sol.values().astype(np.float32).astype(np.float64))
    # an explicit store precision wins over the compute precision's
    d = hjc.compile(SPECS / "drone.stl", nodes=21, precision="single", store_precision="double", threads=1, quiet=True)
    assert json.loads(d.settings_json)["store_precision"] == "double"
    d.save(scratch / "double.h5")
    np.testing.assert_array_equal(hjc.load(scratch / "double.h5").values(), d.values())
    assert json.loads(hjc.compile(SPECS / "drone.stl", nodes=21, threads=1, quiet=True).settings_json)["precision"] == "double"
    with pytest.raises(ValueError, match="precision must be 'single' or 'double', not 'half'"):
        hjc.compile(SPECS / "drone.stl", precision="half", quiet=True)


def test_output_true_writes_where_the_cli_would(scratch):
    spec = scratch / "reach.stl"
    spec.write_text((SPECS / "line.stl").read_text())
    sol = hjc.compile(spec, "reach", output=True, nodes=101, quiet=True)
    assert sol.path == str(scratch / "reach.h5") and (scratch / "reach.h5").exists()


def test_points_shape_and_outside_grid():
    sol = hjc.compile(SPECS / "drone.stl", nodes=21, threads=1, quiet=True)
    with pytest.raises(ValueError, match=r"\(n, 2\) array \(axes px, py\)"):
        sol.value(np.zeros((3, 3)))
    with pytest.raises(hjc.OutsideGrid, match=r"points\[1\]"):
        sol.value([[0.0, 0.0], [30.0, 0.0]])
    assert sol.gradient([[0.0, 0.0], [1.0, 1.0]]).shape == (2, 2)
    assert sol.control([[0.0, 0.0]]).shape == (1, 2)
    assert sol.disturbance([0.0, 0.0]).shape == (2,)
    u = sol.control([[3.0, 3.0]])
    assert np.linalg.norm(u[0]) == pytest.approx(1.0)  # a ball of radius 1: on its boundary
    x = np.array([[3.0, 3.0]])
    np.testing.assert_allclose(sol.velocity(x, u, np.zeros((1, 2))), u)
    assert repr(sol).startswith("<hjc.Solution comm_or_land: px in [-12, 12] nodes 21, py in [-12, 12] nodes 21;")


def test_load_errors(scratch):
    with pytest.raises(hjc.ValueFileError):
        hjc.load(scratch / "missing.h5")
