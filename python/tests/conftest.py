"""Shared fixtures of the Python tests: the trees, the hjc executable and a
scratch folder, from the environment CTest sets (python/tests/CMakeLists.txt)."""

import os
import pathlib
import shutil
import subprocess

import pytest

SOURCE = pathlib.Path(os.environ.get("HJC_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SPECS = SOURCE / "specs"


@pytest.fixture
def scratch(request):
    """An empty folder for this test (under HJC_SCRATCH, else pytest's tmp_path)."""
    root = os.environ.get("HJC_SCRATCH")
    if not root:
        return request.getfixturevalue("tmp_path")
    path = pathlib.Path(root) / request.node.name
    shutil.rmtree(path, ignore_errors=True)
    path.mkdir(parents=True)
    return path


@pytest.fixture(scope="session")
def hjc_exe():
    exe = os.environ.get("HJC_EXE")
    if not exe:
        pytest.skip("HJC_EXE is not set (run the tests through CTest)")
    return exe


def run(args, **kw):
    return subprocess.run(args, capture_output=True, text=True, **kw)
