"""Solution.values() is a zero-copy, read-only view of a stored snapshot:
its base is the Solution, writing to it raises, two views share memory, it
keeps the Solution alive, and it holds V at the grid's nodes."""

import gc

import numpy as np
import pytest

import hjc
from conftest import SPECS


@pytest.fixture(scope="module")
def sol():
    return hjc.compile(SPECS / "drone.stl", nodes=41, threads=2, quiet=True)


def test_base_is_the_solution_and_no_copy(sol):
    v = sol.values()
    assert v.base is sol
    assert not v.flags.owndata
    assert v.dtype == np.float64 and v.shape == sol.shape == (41, 41)
    assert np.shares_memory(v, sol.values())


def test_writing_raises(sol):
    v = sol.values()
    assert not v.flags.writeable
    with pytest.raises(ValueError):
        v[0, 0] = 1.0
    with pytest.raises(ValueError):
        v.setflags(write=True)


def test_view_outlives_its_name():
    s = hjc.compile(SPECS / "drone.stl", nodes=21, threads=2, quiet=True)
    v = s.values()
    expected = s.value(np.array([[0.0, 0.0]]))[0]
    del s
    gc.collect()
    assert v[10, 10] == expected  # (0, 0) is node (10, 10) of [-12, 12] with 21 nodes


def test_values_are_v_at_the_nodes(sol):
    px, py = sol.grid
    assert px[0] == -12 and px[-1] == 12 and len(px) == 41
    X, Y = np.meshgrid(px, py, indexing="ij")
    pts = np.column_stack([X.ravel(), Y.ravel()])
    np.testing.assert_allclose(sol.values().ravel(), sol.value(pts), rtol=0, atol=1e-12)


def test_stage_snapshots_and_times(sol):
    st = sol.stages[0]
    t = float(st["times"][3])
    v = sol.values(stage=0, time=t)
    assert v.base is sol and not v.flags.writeable
    assert sol.values(stage=st["name"], time=t) is not None
    # the answer's snapshot at a stored time is the answer-chain stage's
    np.testing.assert_array_equal(sol.values(time=t), v)
    with pytest.raises(ValueError, match="interpolates"):
        sol.values(time=t + 1e-3)
    with pytest.raises(IndexError):
        sol.values(stage=7)
