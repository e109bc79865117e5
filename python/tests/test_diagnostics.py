"""Errors in spec text raise hjc.DiagnosticError whose message is the
positioned, caret-annotated diagnostic (file:line:column, the line, a
caret), with the diagnostics as objects; warnings are hjc.SpecWarning."""

import re
import warnings

import pytest

import hjc
from conftest import SPECS

SYSTEM = """system s {
  state { x in [-1, 1] nodes 21 }
  control u in [-1, 1]
  disturbance d in [0, 0]
  dynamics { x' = u + d }
}
"""


def test_syntax_error_has_line_column_and_caret():
    text = SYSTEM + "pred p = x +\nspec a = F[0,1] p\n"
    with pytest.raises(hjc.DiagnosticError) as e:
        hjc.parse(text, name="broken.stl")
    msg = str(e.value)
    assert re.search(r"^broken\.stl:\d+:\d+: error: ", msg, re.M), msg
    assert "^" in msg
    d = e.value.diagnostics[0]
    assert d.file == "broken.stl" and d.line >= 7 and d.column >= 1 and d.severity == "error"
    assert isinstance(e.value, ValueError)


def test_check_error_points_at_the_unknown_name(scratch):
    path = scratch / "unknown.stl"
    path.write_text(SYSTEM + "spec a = F[0,1] nowhere\n")
    with pytest.raises(hjc.DiagnosticError) as e:
        hjc.check(path)
    msg = str(e.value)
    assert f"{path}:7:17: error:" in msg, msg
    assert "nowhere" in msg
    # the source line and a caret under the name
    lines = msg.splitlines()
    k = next(i for i, l in enumerate(lines) if "spec a = F[0,1] nowhere" in l)
    assert lines[k + 1].index("^") == lines[k].index("nowhere")
    d = e.value.diagnostics[0]
    assert (d.line, d.column) == (7, 17)


def test_plan_error_says_why_not_decomposable():
    text = SYSTEM + "pred p = x\nspec a = G[0,1] F[0.5,1] p\n"
    model = hjc.check(text)
    with pytest.raises(hjc.DiagnosticError) as e:
        hjc.plan(model, "a")
    msg = str(e.value)
    assert "<string>:8:10: error: `G[0,1] F[0.5,1] p` is not exactly decomposable" in msg, msg
    assert "^" in msg


def test_unreadable_file_is_a_diagnostic():
    with pytest.raises(hjc.DiagnosticError) as e:
        hjc.parse("no/such/file.stl")
    assert "no/such/file.stl" in str(e.value)


def test_unknown_spec_and_bad_settings_are_value_errors():
    with pytest.raises(ValueError, match="no spec named"):
        hjc.plan(SPECS / "line.stl", "nope")
    with pytest.raises(ValueError, match="choose one"):
        hjc.plan(SPECS / "line.stl")
    with pytest.raises(ValueError, match="scheme"):
        hjc.compile(SPECS / "line.stl", "gra", scheme="weno7", quiet=True)
    with pytest.raises(ValueError, match="rk order"):
        hjc.compile(SPECS / "line.stl", "gra", rk=4, quiet=True)
    with pytest.raises(ValueError, match="unknown state"):
        hjc.compile(SPECS / "line.stl", "gra", nodes={"y": 11}, quiet=True)
    with pytest.raises(TypeError):
        hjc.compile(SPECS / "line.stl", "gra", nodez=11)


def test_warnings_are_spec_warnings(scratch):
    path = scratch / "late.stl"
    path.write_text(SYSTEM + "pred p = x\nspec a = F[0,1] p\nsolve a { output \"a.h5\" at 0, 5 }\n")
    with pytest.warns(hjc.SpecWarning, match=r"late\.stl:9:\d+: warning: output time 5 is after the end"):
        hjc.compile(path, quiet=True)
    assert not (scratch / "a.h5").exists()  # output=None writes nothing
