"""hjc.monitor: `hjc monitor` from Python. The robustness of a trace given
as a CSV, a dict of arrays, (t, X) or a Simulation is the CLI's on the same
samples; it needs no plan; bad traces raise hjc.TraceError naming what is
wrong."""

import json

import numpy as np
import pytest

import hjc
from conftest import SPECS, run

LINE = """
system line {
  state { x in [-4, 4] nodes 81 }
  control u in [-1, 1]
  dynamics { x' = u }
}
pred p = 1 - abs(x)
pred far = x - 2
spec reach = F[0,2] far
spec nested = G[0,3] F[0.5,1] p
"""


def cli_monitor(exe, spec, trace, *args):
    r = run([exe, "monitor", str(spec), str(trace), "--json", *args])
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


@pytest.fixture
def line(scratch):
    spec = scratch / "line.stl"
    spec.write_text(LINE)
    t = np.linspace(0.0, 5.0, 51)
    x = 3.0 * np.sin(t)
    csv = scratch / "run.csv"
    csv.write_text("t,x\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(t, x)))
    return spec, csv, t, x


def test_monitor_is_the_cli_monitor(line, hjc_exe):
    spec, csv, t, x = line
    for name in ["reach", "nested"]:  # `nested` is not planned (G over a temporal formula): monitoring needs no plan
        for time in [0.0, 0.7]:
            cli = cli_monitor(hjc_exe, spec, csv, "--spec", name, "--time", repr(time))
            r = hjc.monitor(spec, {"t": t, "x": x}, name, time=time)
            assert r == cli["robustness"], (name, time)
            assert hjc.monitor(spec, csv, name, time=time) == r                      # the CSV itself
            assert hjc.monitor(spec, (t, x), name, time=time) == r                   # (t, X)
            assert hjc.monitor(spec, (t, x[:, None]), name, time=time) == r          # X as (n, 1)
            assert hjc.monitor(hjc.check(spec), {"t": list(t), "x": list(x)}, spec=name, time=time) == r
    with pytest.raises(hjc.DiagnosticError):
        hjc.plan(spec, "nested")


def test_monitor_a_simulation(scratch, hjc_exe):
    out = scratch / "drone.h5"
    hjc.compile(SPECS / "drone.stl", nodes=41, threads=1, output=out, quiet=True)
    sol = hjc.load(out)
    sim = hjc.simulate(sol, [3.0, 3.0], output=scratch / "run.csv")
    r = hjc.monitor(sol, sim)  # the Solution's spec
    assert r == sim.robustness
    assert hjc.monitor(SPECS / "drone.stl", sim.trace) == r
    assert hjc.monitor(str(SPECS / "drone.stl"), scratch / "run.csv", "comm_or_land") == r
    assert hjc.monitor(SPECS / "drone.stl", (sim.t, sim.x)) == r
    assert cli_monitor(hjc_exe, SPECS / "drone.stl", scratch / "run.csv")["robustness"] == r


def test_monitor_errors(line):
    spec, csv, t, x = line
    with pytest.raises(hjc.TraceError, match=r"no column 'x'"):
        hjc.monitor(spec, {"t": t, "y": x}, "reach")
    with pytest.raises(hjc.TraceError, match="no 't' column"):
        hjc.monitor(spec, {"x": x}, "reach")
    with pytest.raises(hjc.TraceError, match="times must increase"):
        hjc.monitor(spec, {"t": t[::-1], "x": x}, "reach")
    with pytest.raises(hjc.TraceError, match="'x' has 50 samples, but 't' has 51"):
        hjc.monitor(spec, {"t": t, "x": x[:-1]}, "reach")
    with pytest.raises(hjc.TraceError):  # ends before the horizon t + 3 + 1
        hjc.monitor(spec, {"t": t[:20], "x": x[:20]}, "nested")
    with pytest.raises(hjc.TraceError, match=r"X must be an \(n, 1\) array \(columns x\), not of shape \(51, 2\)"):
        hjc.monitor(spec, (t, np.column_stack([x, x])), "reach")
    with pytest.raises(ValueError, match="nope"):
        hjc.monitor(spec, csv, "nope")
    with pytest.raises(TypeError, match="trace must be"):
        hjc.monitor(spec, 3.0, "reach")
    assert issubclass(hjc.TraceError, ValueError)


UNBOUNDED = """
system line {
  state { x in [-4, 4] nodes 81 }
  control u in [-1, 1]
  dynamics { x' = u }
}
spec ever = F[0, inf) x
spec safe = G[1, inf] x > -2
spec late = F[6, inf) x
spec mixed = G[0,5] F[0, inf) x
"""


def test_monitor_unbounded(scratch, hjc_exe):
    """An unbounded window runs to the trace's end (docs/monitor.md), the last
    sample held past it; no plan is needed. x = 0, 2, -1, 1, 0 at t = 0..4."""
    spec = scratch / "inf.stl"
    spec.write_text(UNBOUNDED)
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    x = np.array([0.0, 2.0, -1.0, 1.0, 0.0])
    csv = scratch / "run.csv"
    csv.write_text("t,x\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(t, x)))
    assert hjc.monitor(spec, {"t": t, "x": x}, "ever") == 2.0               # max x on [0, 4]
    assert hjc.monitor(spec, {"t": t, "x": x}, "ever", time=2.5) == 1.0     # max x on [2.5, 4]: x(3)
    assert hjc.monitor(spec, (t, x), "safe") == 1.0                         # min x on [1, 4] is -1, plus 2
    assert hjc.monitor(spec, csv, "late") == 0.0                            # [6, inf) after the end: x(4) held
    for name in ["ever", "safe", "late"]:
        cli = cli_monitor(hjc_exe, spec, csv, "--spec", name)
        assert cli["robustness"] == hjc.monitor(spec, csv, name) and cli["finite_trace"] is True
    with pytest.raises(hjc.TraceError, match="unbounded operators read the trace to its end"):
        hjc.monitor(spec, csv, "mixed")                                     # G[0,5] needs the trace until 5
