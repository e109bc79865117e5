"""hjc.certify: `hjc certify` from Python. The same file, samples, seed,
margin and disturbances give the CLI's counts and counterexamples, for any
thread count; the failing states are the counterexamples'; stop ends it
early and Ctrl-C raises KeyboardInterrupt; the options are checked as the
CLI checks them."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import hjc
from conftest import SPECS, run


@pytest.fixture(scope="module")
def drone(tmp_path_factory):
    # a coarse grid: V's sign is wrong near its zero set, so there are counterexamples
    out = tmp_path_factory.mktemp("drone_cert") / "drone.h5"
    hjc.compile(SPECS / "drone.stl", nodes=25, threads=1, output=out, quiet=True)
    return hjc.load(out), out


def cli_certify(exe, path, *args):
    r = run([exe, "certify", str(path), "--json", "--quiet", *args])
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_certify_is_the_cli_certify(drone, hjc_exe):
    sol, path = drone
    cli = cli_certify(hjc_exe, path, "--samples", "60", "--margin", "0", "--seed", "5", "--random", "1",
                      "--threads", "1")
    cert = hjc.certify(sol, samples=60, margin=0.0, seed=5, random=1, threads=2)
    assert isinstance(cert, hjc.Certificate)
    assert cert.samples == cli["samples"] == 60
    assert (cert.positive, cert.satisfied) == (cli["positive"]["n"], cli["positive"]["satisfied"])
    assert (cert.negative, cert.falsified) == (cli["negative"]["n"], cli["negative"]["falsified"])
    assert cert.undecided == 60 - cert.positive - cert.negative
    assert (cert.margin, cert.seed, cert.random, cert.spec) == (0.0, 5, 1, "comm_or_land")
    assert cert.traces == 60 * 2 and not cert.stopped
    assert len(cert.counterexamples) == len(cli["counterexamples"])
    for mine, theirs in zip(cert.counterexamples, cli["counterexamples"]):
        assert mine["point"] == theirs["state"]
        assert (mine["value"], mine["disturbance"], mine["robustness"], mine["claim"]) == (
            theirs["value"], theirs["disturbance"], theirs["robustness"], theirs["claim"])
    assert cert.failing.shape == (len(cert.counterexamples), 2)
    for row, ce in zip(cert.failing, cert.counterexamples):
        np.testing.assert_array_equal(row, ce["state"])
        assert ce["point"] == {"px": row[0], "py": row[1]}
    assert cert.passed == (cert.satisfied == cert.positive and cert.falsified == cert.negative)
    assert repr(cert).startswith("<hjc.Certificate comm_or_land: 60 samples; V > 0: ")


def test_failing_states_contradict_the_value(drone):
    sol, _ = drone
    cert = hjc.certify(sol, samples=120, margin=0.0, seed=2, random=0, threads=1, keep=50)
    assert cert.counterexamples, "a 25 x 25 drone has states whose V the worst case contradicts"
    for ce in cert.counterexamples:
        v = sol.value(ce["state"])
        assert v == ce["value"]
        if ce["claimed_satisfiable"]:
            assert v > 0 and ce["robustness"] <= 0
        else:
            assert v < 0 and ce["robustness"] >= 0 and ce["disturbance"] == "worst"
            # the worst-case loop from there is the one certify ran
            assert hjc.simulate(sol, ce["state"], dt=cert.dt).robustness == ce["robustness"]
    assert len(hjc.certify(sol, samples=120, seed=2, random=0, keep=1).counterexamples) == 1


def test_margin_excludes_states_near_zero(drone):
    sol, _ = drone
    wide = hjc.certify(sol, samples=40, margin=0.5, random=0)
    narrow = hjc.certify(sol, samples=40, margin=0.0, random=0)
    assert wide.positive + wide.negative <= narrow.positive + narrow.negative
    assert wide.undecided >= narrow.undecided


def test_progress_and_stop(drone):
    sol, _ = drone
    seen = []
    cert = hjc.certify(sol, samples=20, random=0, threads=1, progress=lambda done, total: seen.append((done, total)))
    assert seen and seen[-1] == (20, 20) and cert.samples == 20
    stopped = hjc.certify(sol, samples=100000, random=0, threads=1, stop=lambda: True)
    assert stopped.stopped and stopped.samples < 100000
    assert "stopped, of 100000" in repr(stopped)

    def boom(done, total):
        raise RuntimeError("from the callback")

    with pytest.raises(RuntimeError, match="from the callback"):
        hjc.certify(sol, samples=2000, random=0, threads=1, progress=boom)


@pytest.mark.parametrize("kw,match", [
    ({"samples": 0}, "samples: needs at least 1"),
    ({"margin": -0.1}, "margin must be a number >= 0"),
    ({"dt": 0.0}, "dt must be a positive step"),
    ({"threads": -1}, "threads: -1 is negative"),
    ({"random": -1}, "random: -1 is negative"),
    ({"samples": 10**13}, "samples: 10000000000000 is more than the 10000000 samples one run keeps"),
    ({"random": 10**6}, "random: 1000000 is more than the 10000 random disturbances per sample"),
    ({"threads": 5000}, "threads: 5000 is more than the 1024 threads hjc starts"),
])
def test_option_errors(drone, kw, match):
    sol, _ = drone
    with pytest.raises(ValueError, match=match):
        hjc.certify(sol, **kw)


CHILD = r"""
import sys, hjc
sol = hjc.compile(sys.argv[1], nodes=25, threads=1, quiet=True)
def progress(done, total):
    if done >= 1:
        print("certifying", flush=True)
try:
    hjc.certify(sol, samples=1000000, random=0, threads=1, progress=progress)
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
    sys.exit(130)
print("finished", flush=True)
"""


def test_ctrl_c_stops_certify():
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(SPECS / "drone.stl")], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    try:
        line = child.stdout.readline()
        assert line.strip() == "certifying", (line, child.stderr.read() if child.poll() is not None else "")
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        rest, err = child.communicate(timeout=60)
        latency = time.monotonic() - sent
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode == 130, (rest, err)
    assert "KeyboardInterrupt" in rest and "finished" not in rest
    assert latency < 2.0, latency
