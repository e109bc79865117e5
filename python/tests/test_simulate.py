"""hjc.simulate and hjc.PlanController: the closed loop of `hjc simulate`
from Python. The same file gives the same trace (CSV byte for byte), events
and robustness as the CLI; the arrays are the CSV's columns; a recorded
disturbance (arrays or a CSV) replays a run; a loop written with
PlanController.control reproduces simulate's controls step by step."""

import json

import numpy as np
import pytest

import hjc
from conftest import SPECS, run


@pytest.fixture(scope="module")
def drone(tmp_path_factory):
    out = tmp_path_factory.mktemp("drone_sim") / "drone.h5"
    hjc.compile(SPECS / "drone.stl", nodes=41, threads=1, output=out, quiet=True)
    return hjc.load(out), out


def cli_simulate(exe, path, args, csv):
    r = run([exe, "simulate", str(path), *args, "--json", "-o", str(csv)])
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


@pytest.mark.parametrize("disturbance,dt", [("worst", None), ("random:7", 0.05), ("zero", None)])
def test_simulate_is_the_cli_simulate(drone, hjc_exe, scratch, disturbance, dt):
    sol, path = drone
    args = ["--from", "px=3,py=3", "--disturbance", disturbance] + (["--dt", repr(dt)] if dt else [])
    cli = cli_simulate(hjc_exe, path, args, scratch / "cli.csv")
    sim = hjc.simulate(sol, [3.0, 3.0], disturbance=disturbance, dt=dt, output=scratch / "py.csv")
    assert isinstance(sim, hjc.Simulation)
    assert sim.robustness == cli["robustness"] and sim.satisfied == cli["satisfied"]
    assert sim.value_at_start == cli["value_at_start"] and sim.dt == cli["dt"]
    assert len(sim) == cli["samples"] and sim.disturbance == cli["disturbance"] == disturbance
    assert sim.left_grid == cli["left_grid"] and (sim.choice or "") == cli["choice"]
    assert sim.events == cli["events"]
    assert all(set(e) == {"t", "text"} for e in sim.events)
    # the same trace, written by the same writer
    assert (scratch / "py.csv").read_text() == (scratch / "cli.csv").read_text()
    assert sim.to_csv() == (scratch / "cli.csv").read_text()


def test_the_arrays_are_the_trace_columns(drone):
    sol, _ = drone
    sim = hjc.simulate(sol, {"px": 3.0, "py": 3.0})
    n = len(sim)
    assert sim.t.shape == (n,) and sim.x.shape == (n, 2) and sim.u.shape == (n, 2) and sim.d.shape == (n, 2)
    assert sim.value.shape == (n,) and sim.stage.shape == (n,) and sim.stage.dtype.kind == "i"
    assert sim.columns == ["t", "px", "py", "u[0]", "u[1]", "d[0]", "d[1]", "V", "stage"]
    tr = sim.trace
    np.testing.assert_array_equal(tr["t"], sim.t)
    np.testing.assert_array_equal(np.column_stack([tr["px"], tr["py"]]), sim.x)
    np.testing.assert_array_equal(np.column_stack([tr["u[0]"], tr["u[1]"]]), sim.u)
    np.testing.assert_array_equal(np.column_stack([tr["d[0]"], tr["d[1]"]]), sim.d)
    np.testing.assert_array_equal(tr["V"], sim.value)
    np.testing.assert_array_equal(tr["stage"], sim.stage)
    csv = np.genfromtxt(sim.to_csv().splitlines(), delimiter=",", names=True)
    np.testing.assert_array_equal(csv["px"], sim.x[:, 0])
    assert sim.t[0] == 0.0 and sim.t[-1] == pytest.approx(10.0)
    np.testing.assert_array_equal(sim.x[0], [3.0, 3.0])
    assert sim.value_at_start == pytest.approx(sol.value([3.0, 3.0]))
    assert np.all(np.linalg.norm(sim.u, axis=1) <= 1 + 1e-12)  # U: the unit ball
    with pytest.raises(ValueError):
        sim.x[0, 0] = 1.0  # results are read-only
    assert repr(sim).startswith("<hjc.Simulation comm_or_land from px = 3, py = 3: ")


def test_a_recorded_disturbance_replays_the_run(drone, scratch, hjc_exe):
    sol, path = drone
    rnd = hjc.simulate(sol, [1.0, -2.0], disturbance="random:3", dt=0.1)
    # (t, D), a dict of columns and a CSV file: the disturbance held from each sample, as drawn
    for d in [(rnd.t, rnd.d), {"t": rnd.t, "d[0]": rnd.d[:, 0], "d[1]": rnd.d[:, 1]}]:
        again = hjc.simulate(sol, [1.0, -2.0], disturbance=d, dt=0.1)
        np.testing.assert_array_equal(again.x, rnd.x)
        np.testing.assert_array_equal(again.d, rnd.d)
        assert again.robustness == rnd.robustness and again.disturbance == "disturbance"
    rnd.to_csv(scratch / "rnd.csv")
    from_file = hjc.simulate(sol, [1.0, -2.0], disturbance=scratch / "rnd.csv", dt=0.1)  # os.PathLike
    np.testing.assert_array_equal(from_file.x, rnd.x)
    cli = cli_simulate(hjc_exe, path, ["--from", "px=1,py=-2", "--disturbance", str(scratch / "rnd.csv"), "--dt",
                                       "0.1"], scratch / "cli.csv")
    assert cli["robustness"] == rnd.robustness
    # a recorded disturbance outside D, or without its columns, is a TraceError
    with pytest.raises(hjc.TraceError, match="outside"):
        hjc.simulate(sol, [1.0, -2.0], disturbance=(rnd.t, rnd.d + 5.0), dt=0.1)
    with pytest.raises(hjc.TraceError, match=r"d\[1\]"):
        hjc.simulate(sol, [1.0, -2.0], disturbance={"t": rnd.t, "d[0]": rnd.d[:, 0]})
    with pytest.raises(hjc.TraceError, match=r"\(n, 2\) array"):
        hjc.simulate(sol, [1.0, -2.0], disturbance=(rnd.t, rnd.d[:, 0]))


def test_simulate_errors(drone):
    sol, _ = drone
    with pytest.raises(ValueError, match="outside the grid"):
        hjc.simulate(sol, [30.0, 0.0])
    with pytest.raises(ValueError, match=r"x0 must be a \(2,\) array .* not of shape \(3,\)"):
        hjc.simulate(sol, [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="no coordinate for py"):
        hjc.simulate(sol, {"px": 1.0})
    with pytest.raises(ValueError, match=r"^disturbance=sometimes: expected worst, zero"):
        hjc.simulate(sol, [0.0, 0.0], disturbance="sometimes")
    with pytest.raises(ValueError, match="dt must be a positive step"):
        hjc.simulate(sol, [0.0, 0.0], dt=0.0)
    with pytest.raises(TypeError, match="Solution or an hjc.PlanController"):
        hjc.simulate("drone.h5", [0.0, 0.0])


def test_zero_disturbance_outside_d(scratch):
    spec = scratch / "shifted.stl"
    spec.write_text(SHIFTED)
    sol = hjc.compile(spec, quiet=True, threads=1)
    with pytest.raises(ValueError, match="not in the disturbance set"):
        hjc.simulate(sol, [0.0], disturbance="zero")
    assert len(hjc.simulate(sol, [0.0], disturbance="random")) > 1


SHIFTED = """
system s {
  state { x in [-2, 2] nodes 41 }
  control u in [-1, 1]
  disturbance d in [0.1, 0.2]
  dynamics { x' = u + d }
}
pred goal = 0.3 - abs(x - 1)
spec reach = F[0,1] goal
"""


def test_plan_controller_follows_simulate_step_by_step(drone):
    sol, _ = drone
    sim = hjc.simulate(sol, [3.0, 3.0])
    ctl = hjc.PlanController(sol)
    assert ctl.solution is sol and ctl.horizon == pytest.approx(10.0)
    assert ctl.breakpoints[0] == 0.0 and ctl.breakpoints[-1] == pytest.approx(10.0)
    assert isinstance(ctl.plan, hjc.Plan) and not ctl.started
    assert ctl.start(sim.x[0]) == sim.choice
    for k in range(len(sim)):
        x, t = sim.x[k], sim.t[k]
        u = ctl.control(x, t)
        assert u.shape == (2,)
        np.testing.assert_array_equal(u, sim.u[k])
        if k + 1 < len(sim):
            d = ctl.worst_disturbance(x, t, u, sim.t[k + 1] - t)
            np.testing.assert_array_equal(d, sim.d[k])
        v = ctl.value(x, t)
        assert (np.isnan(v) and np.isnan(sim.value[k])) or v == sim.value[k]
    assert ctl.events == sim.events
    assert ctl.events, "the drone from (3, 3) hands over (reaches the pad)"
    assert isinstance(ctl.tasks, list) and all(set(task) == {"stage", "start", "finished"} for task in ctl.tasks)
    # the same controller drives simulate (no re-planning); its own loop is left alone
    again = hjc.simulate(ctl, [3.0, 3.0])
    np.testing.assert_array_equal(again.x, sim.x)
    assert ctl.events == sim.events
    # forward in time only; start() starts over
    with pytest.raises(ValueError, match="forward in time"):
        ctl.control(sim.x[0], 0.0)
    ctl.start([3.0, 3.0])
    assert ctl.events == [] and ctl.control([3.0, 3.0], 0.0).shape == (2,)
    assert ctl.disturbance([3.0, 3.0], 0.0).shape == (2,)
    assert "PlanController comm_or_land" in repr(ctl)


def test_plan_controller_starts_at_its_first_point(drone):
    sol, _ = drone
    ctl = hjc.PlanController(sol)
    u = ctl.control({"px": 3.0, "py": 3.0}, 0.0)
    assert ctl.started and not ctl.done
    np.testing.assert_array_equal(u, hjc.simulate(sol, [3.0, 3.0]).u[0])
    with pytest.raises(ValueError, match=r"x must be a \(2,\) array"):
        ctl.control([[3.0, 3.0]], 0.1)
