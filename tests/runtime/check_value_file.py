"""Reads an hjc value-function file the way a Python user would (h5py) and
checks the layout runtime/io/value_file.hpp documents. Usage: check_value_file.py FILE.
Expects the file that test_value_file writes (2 axes x[5], psi[4] periodic)."""
import json
import sys

import h5py
import numpy as np


def text(v):
    """An attribute as str: hjc writes fixed-length strings, which h5py reads as bytes."""
    return v.decode() if isinstance(v, bytes) else v


with h5py.File(sys.argv[1], "r") as f:
    assert text(f.attrs["format"]) == "hjc-value-function", text(f.attrs["format"])
    assert text(f.attrs["hjc_version"]) == "9.9.9"
    assert text(f.attrs["spec_name"]) == "gra"
    assert "F[0,4]" in text(f.attrs["spec_text"])
    assert json.loads(text(f.attrs["plan_json"]))["stages"] == 2
    assert json.loads(text(f.attrs["settings_json"]))["scheme"] == "weno5"
    assert int(text(f.attrs["any_bound"])) == 1
    names = [n.decode() if isinstance(n, bytes) else n for n in f["grid/names"][()]]
    assert names == ["x", "psi"], names
    assert list(f["grid/nodes"][()]) == [5, 4]
    assert list(f["grid/periodic"][()]) == [0, 1]
    assert np.allclose(f["grid/lower"][()], [-1.0, 0.0])
    assert np.allclose(f["grid/points/x"][()], np.linspace(-1, 1, 5))
    assert np.allclose(f["grid/points/psi"][()], [0.0, 0.5, 1.0, 1.5])
    V = f["value"][()]
    assert V.shape == (5, 4), V.shape
    # V[i, j] = 10 i + j: row-major, last axis fastest.
    assert V[2, 3] == 23.0 and V[4, 0] == 40.0, V
    assert float(f["value"].attrs["time"]) == 0.0
    assert int(f["stages"].attrs["count"]) == 2
    s1 = f["stages/1"]
    assert text(s1.attrs["name"]) == "until_late" and float(text(s1.attrs["t0"])) == 2.0
    assert int(text(s1.attrs["bound"])) == 1 and int(text(s1.attrs["answer_chain"])) == 1
    assert list(s1["times"][()]) == [2.0, 3.0]
    assert s1["values"].shape == (2, 5, 4)
    assert s1["values"][1, 2, 3] == 1023.0
    assert list(f["times"][()]) == [0.0, 2.0, 3.0]
    assert list(f["output_times"][()]) == [3.0]
    # the value arrays: chunked one snapshot a chunk, shuffle + deflate (no plugin needed), float64
    for ds, chunks in ((f["value"], (5, 4)), (s1["values"], (1, 5, 4))):
        assert ds.chunks == chunks, (ds.name, ds.chunks)
        assert ds.compression == "gzip" and ds.shuffle, (ds.name, ds.compression, ds.shuffle)
        assert ds.dtype == np.float64, ds.dtype
    assert text(f.attrs["store_precision"]) == "double"
    assert text(f.attrs["precision"]) == "double"
print("ok")
