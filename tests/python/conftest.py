"""Shared fixtures of the Python tests (run by ctest -L python, or
PYTHONPATH=build/python /usr/bin/python3 -m pytest tests/python)."""

import os
import pathlib
import shutil
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("RATSIM_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
LAB_SHORT = SOURCE_DIR / "scenarios" / "ci" / "lab_short.yaml"


def ratsim_exe():
    exe = os.environ.get("RATSIM_EXE") or shutil.which("ratsim") or str(SOURCE_DIR / "build" / "ratsim")
    if not os.path.exists(exe):
        pytest.skip("the ratsim executable is not built (set RATSIM_EXE)")
    return exe


def run_cli(*args, check=True):
    """Runs the ratsim command line; returns the CompletedProcess (text)."""
    return subprocess.run([ratsim_exe(), *map(str, args)], capture_output=True, text=True, check=check)


@pytest.fixture(scope="session")
def lab_short():
    return LAB_SHORT
