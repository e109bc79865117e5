"""compile() releases the GIL while it solves: another Python thread keeps
running meanwhile; and a `stop` callable ends it early (hjc.Cancelled),
leaving no file."""

import threading
import time

import pytest

import hjc
from conftest import SPECS


def test_other_threads_run_during_a_solve():
    ticks = []
    done = threading.Event()
    result = {}

    def solve():
        t0 = time.monotonic()
        result["sol"] = hjc.compile(SPECS / "drone.stl", nodes=161, threads=1, quiet=True)
        result["span"] = (t0, time.monotonic())
        done.set()

    worker = threading.Thread(target=solve)
    worker.start()
    while not done.is_set():
        ticks.append(time.monotonic())
        time.sleep(0.005)
    worker.join()
    t0, t1 = result["span"]
    during = [t for t in ticks if t0 < t < t1]
    # A solve that held the GIL would leave this thread at most a tick or two.
    assert t1 - t0 > 0.1, "the solve was too short to tell"
    assert len(during) >= 10, (len(during), t1 - t0)
    assert result["sol"].value([3.0, 3.0]) > 0


def test_stop_callable_cancels_and_writes_nothing(scratch):
    out = scratch / "stopped.h5"
    stop = threading.Event()
    threading.Timer(0.2, stop.set).start()
    t0 = time.monotonic()
    with pytest.raises(hjc.Cancelled):
        hjc.compile(SPECS / "drone.stl", nodes=401, threads=1, output=out, quiet=True, stop=stop.is_set)
    assert time.monotonic() - t0 < 30
    assert not out.exists()
    assert list(scratch.iterdir()) == []  # no temporary file either


def test_progress_callback_sees_every_stage_end():
    seen = []
    sol = hjc.compile(SPECS / "line.stl", "gra", threads=2, progress=seen.append)
    ends = [p for p in seen if p.stage_done]
    assert len(ends) == sol.stats["stages"] >= 1
    assert all(isinstance(p, hjc.Progress) for p in seen)
    assert ends[-1].fraction_done == pytest.approx(1.0)


def test_exception_in_progress_stops_and_propagates():
    def boom(p):
        raise RuntimeError("from the callback")

    with pytest.raises(RuntimeError, match="from the callback"):
        hjc.compile(SPECS / "line.stl", "gra", threads=2, progress=boom)
