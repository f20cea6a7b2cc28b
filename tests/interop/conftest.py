"""Fixtures of the FMI interop tests: the two .fmu archives, built once per session by the
project's packaging command (or taken from DUALV_FMU_DIR when set)."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    given = os.environ.get("DUALV_FMU_DIR")
    if given:
        return pathlib.Path(given)
    out = tmp_path_factory.mktemp("fmus")
    subprocess.run(
        ["cargo", "run", "--quiet", "-p", "dualv-fmu-pack", "--release", "--", str(out)],
        cwd=ROOT,
        check=True,
    )
    return out


@pytest.fixture(scope="session")
def controller_fmu(fmu_dir):
    return str(fmu_dir / "DualVController.fmu")


@pytest.fixture(scope="session")
def plant_fmu(fmu_dir):
    return str(fmu_dir / "DualVPlant.fmu")
