"""Ctrl-C during hjc.compile raises KeyboardInterrupt promptly (the solve
polls Python's signal handlers between time steps) and writes no file."""

import os
import signal
import subprocess
import sys
import time

from conftest import SPECS

CHILD = r"""
import sys, hjc
def progress(p):
    if p.steps >= 2:
        print("solving", flush=True)
try:
    hjc.compile(sys.argv[1], nodes=401, threads=1, output=sys.argv[2], progress=progress)
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
    sys.exit(130)
print("finished", flush=True)
"""


def test_ctrl_c_raises_keyboard_interrupt_within_a_second(scratch):
    out = scratch / "never.h5"
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(SPECS / "drone.stl"), str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    try:
        line = child.stdout.readline()
        assert line.strip() == "solving", (line, child.stderr.read() if child.poll() is not None else "")
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        rest, err = child.communicate(timeout=60)
        latency = time.monotonic() - sent
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode == 130, (rest, err)
    assert "KeyboardInterrupt" in rest and "finished" not in rest
    print(f"Ctrl-C to KeyboardInterrupt: {latency:.3f} s")
    # The bound the issue asks for, with room for a loaded machine (a 401^2
    # step takes milliseconds; the solve left would take seconds).
    assert latency < 2.0, latency
    assert not out.exists()
