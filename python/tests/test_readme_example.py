"""The example of python/README.md runs as written (headless: MPLBACKEND=Agg),
from a folder holding a copy of specs/, and draws its picture; its closed
loop is hjc.simulate's (the plan's hand-overs), not a loop of its own."""

import os
import pathlib
import re
import shutil
import subprocess
import sys

from conftest import SOURCE


def readme_example():
    text = (SOURCE / "python" / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks, "python/README.md has no ```python block"
    return blocks[0]


def test_readme_example_runs_headless(scratch):
    shutil.copytree(SOURCE / "specs", scratch / "specs", ignore=shutil.ignore_patterns("*.h5", "*.png", "*.csv"))
    (scratch / "example.py").write_text(readme_example())
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, "example.py"], cwd=scratch, env=env, capture_output=True, text=True,
                       timeout=240)
    assert r.returncode == 0, r.stdout + r.stderr
    png = scratch / "drone_v.png"
    assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the example prints V at the start, the hand-overs and the robustness of the closed loop
    assert "V(3, 3) =" in r.stdout, r.stdout
    assert "robustness" in r.stdout and "satisfied" in r.stdout, r.stdout


def test_readme_example_uses_the_library_loop():
    block = readme_example()
    assert "hjc.simulate(" in block and "run.events" in block
    assert "sol.velocity(" not in block, "the example integrates on its own instead of hjc.simulate"
