"""The module's edges: import without numpy fails at once and says why;
shapes in messages read as Python prints them; a Solution loaded without
stages refuses to view them instead of handing out memory it does not
hold; a path with a NUL byte is refused rather than cut short."""

import os
import subprocess
import sys

import numpy as np
import pytest

import hjc
from conftest import SPECS


@pytest.fixture(scope="module")
def drone(tmp_path_factory):
    out = tmp_path_factory.mktemp("edges") / "drone.h5"
    sol = hjc.compile(SPECS / "drone.stl", nodes=21, threads=1, quiet=True)
    sol.save(out)
    return sol, out


def test_import_without_numpy_says_so():
    code = "import sys; sys.modules['numpy'] = None; import hjc"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=dict(os.environ))
    assert r.returncode != 0
    assert "ImportError: hjc needs numpy" in r.stderr, r.stderr
    assert "python3-numpy" in r.stderr
    # with numpy it imports (the same environment)
    ok = subprocess.run([sys.executable, "-c", "import hjc"], capture_output=True, text=True, env=dict(os.environ))
    assert ok.returncode == 0, ok.stderr


def test_shapes_print_as_python_tuples(drone):
    sol, _ = drone
    with pytest.raises(ValueError, match=r"not of shape \(3,\)$"):
        sol.value(np.zeros(3))
    with pytest.raises(ValueError, match=r"not of shape \(4, 3\)$"):
        sol.gradient(np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"not of shape \(\)$"):
        sol.value(1.0)
    with pytest.raises(ValueError, match=r"u must be an \(1, 2\) array .*not of shape \(3,\)"):
        sol.velocity([[0.0, 0.0]], np.zeros(3), np.zeros((1, 2)))
    with pytest.raises(ValueError, match=r"d must be an \(2, 2\) array .*not of shape \(2, 1\)"):
        sol.velocity(np.zeros((2, 2)), np.zeros((2, 2)), np.zeros((2, 1)))


def test_values_of_a_file_loaded_without_stages_raise(drone):
    sol, path = drone
    lean = hjc.load(path, with_stages=False)
    np.testing.assert_array_equal(lean.values(), sol.values())  # V(., 0) is there
    with pytest.raises(ValueError, match=r"stage 0 \(.*\) at t = 0 has no values in memory: .*with_stages=False.*"
                                         r"hjc.load\('.*drone.h5'\) reads them"):
        lean.values(stage=0)
    with pytest.raises(ValueError, match="with_stages=False"):
        lean.values(stage=0, time=float(lean.stages[0]["times"][-1]))
    with pytest.raises(ValueError, match="with_stages=False"):
        lean.values(time=2.5)
    # the stages themselves are views of what is stored
    full = hjc.load(path)
    assert full.values(stage=0).shape == full.shape


def test_the_closed_loop_needs_the_stages_in_memory(drone):
    _, path = drone
    lean = hjc.load(path, with_stages=False)
    for call in [lambda: hjc.PlanController(lean), lambda: hjc.simulate(lean, [3.0, 3.0]),
                 lambda: hjc.certify(lean, samples=2)]:
        with pytest.raises(ValueError, match=r"holds V\(\., 0\) only .*hjc.load\('.*drone.h5'\) reads them"):
            call()
    assert len(hjc.simulate(hjc.load(path), [3.0, 3.0])) > 1


@pytest.mark.parametrize("call", ["save", "load", "check", "parse", "compile", "plan"])
def test_a_path_with_a_nul_byte_is_refused(drone, scratch, call):
    sol, path = drone
    spec = str(SPECS / "drone.stl")
    with pytest.raises(ValueError, match="null byte"):
        if call == "save":
            sol.save(str(scratch / "cut.h5") + "\0.tmp")
        elif call == "load":
            hjc.load(str(path) + "\0junk")
        elif call == "check":
            hjc.check(spec + "\0junk")
        elif call == "parse":
            hjc.parse(spec + "\0.stl")
        elif call == "compile":
            hjc.compile(spec + "\0junk", nodes=21, quiet=True)
        else:
            hjc.plan(spec + "\0junk")
    assert not (scratch / "cut.h5").exists()


def test_nul_bytes_in_behaviour_paths(drone, scratch):
    sol, _ = drone
    with pytest.raises(ValueError, match="null byte"):
        hjc.simulate(sol, [3.0, 3.0], output=str(scratch / "run.csv") + "\0x")
    assert not (scratch / "run.csv").exists()
    sim = hjc.simulate(sol, [3.0, 3.0], output=scratch / "run.csv")
    with pytest.raises(ValueError, match="null byte"):
        sim.to_csv(str(scratch / "again.csv") + "\0x")
    with pytest.raises(ValueError, match="null byte"):
        hjc.monitor(SPECS / "drone.stl", str(scratch / "run.csv") + "\0x")
    with pytest.raises(ValueError, match="null byte"):
        hjc.simulate(sol, [3.0, 3.0], disturbance=str(scratch / "run.csv") + "\0.csv")


def test_two_threads_compiling_to_one_file_both_succeed(tmp_path):
    # each compile writes under its own temporary name (.drone.h5.tmp-PID-N)
    # and HDF5, which is not thread-safe, is used by one thread at a time
    import threading
    out = tmp_path / "drone.h5"
    errors, sols = [], []

    def work():
        try:
            sols.append(hjc.compile(SPECS / "drone.stl", output=out, nodes=31, threads=1, quiet=True))
        except Exception as e:  # noqa: BLE001 - the test reports any failure
            errors.append(repr(e))

    threads = [threading.Thread(target=work) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert len(sols) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["drone.h5"]
    back = hjc.load(out)
    assert back.value([3.0, 3.0]) == sols[0].value([3.0, 3.0])
