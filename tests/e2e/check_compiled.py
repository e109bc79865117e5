"""Reads a file `hjc compile` wrote for specs/line.stl --spec gra with h5py,
as a Python user would, and checks the documented layout
(runtime/io/value_file.hpp). Usage: check_compiled.py FILE."""
import json
import sys

import h5py
import numpy as np


def text(v):
    """An attribute as str: hjc writes fixed-length strings, which h5py reads as bytes."""
    return v.decode() if isinstance(v, bytes) else v


with h5py.File(sys.argv[1], "r") as f:
    assert text(f.attrs["format"]) == "hjc-value-function"
    assert text(f.attrs["spec_name"]) == "gra"
    assert "spec gra" in text(f.attrs["spec_text"])
    plan = json.loads(text(f.attrs["plan_json"]))
    settings = json.loads(text(f.attrs["settings_json"]))
    assert settings["scheme"] == "weno5", settings
    assert int(text(f.attrs["any_bound"])) == 0
    assert "row-major" in text(f.attrs["axis_order"])
    x = f["grid/points/x"][()]
    assert x.shape == (1201,) and x[0] == -6.0 and abs(x[-1] - 6.0) < 1e-12
    V = f["value"][()]
    assert V.shape == (1201,)
    i = int(np.argmin(abs(x + 2.0)))
    assert abs(V[i] - 1.0) < 0.02, V[i]
    n = int(f["stages"].attrs["count"])
    assert n >= 1
    for k in range(n):
        g = f["stages/%d" % k]
        assert g["values"].shape == (len(g["times"]), 1201)
        assert float(text(g.attrs["t0"])) < float(text(g.attrs["t1"]))
print("ok")
