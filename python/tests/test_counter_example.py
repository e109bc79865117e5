"""Counter-Example 1 of the GRA paper from Python (specs/line.stl, 1201
nodes): from x = -2 neither the reach task nor the terminal task can be
guaranteed, the GRA task that combines them can. The exact values are 1, -1
and -1; on this grid (dx = 0.01) V(-2, 0) of gra is 0.99584
(docs/accuracy.md), and the two others are exact."""

import numpy as np
import pytest

import hjc
from conftest import SPECS


def test_gra_at_minus_2():
    sol = hjc.compile(SPECS / "line.stl", "gra", threads=2, quiet=True)
    v = sol.value([[-2.0]])
    assert v.shape == (1,)
    assert v[0] == pytest.approx(0.9958, abs=1e-3)
    assert sol.value([-2.0]) == v[0]  # one (d,) point: a float


@pytest.mark.parametrize("spec", ["reach", "terminal_only"])
def test_the_parts_fail_at_minus_2(spec):
    sol = hjc.compile(SPECS / "line.stl", spec, threads=2, quiet=True)
    assert sol.value([[-2.0]])[0] == pytest.approx(-1.0, abs=1e-3)


def test_vectorised_value_is_the_pointwise_value():
    sol = hjc.compile(SPECS / "line.stl", "gra", threads=2, quiet=True)
    xs = np.linspace(-5.5, 5.5, 23).reshape(-1, 1)
    vs = sol.value(xs)
    assert vs.shape == (23,)
    for x, v in zip(xs[:, 0], vs):
        assert sol.value([x]) == v
