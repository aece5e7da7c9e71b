import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli() -> str:
    """The ce150-sim binary: $CE150_SIM_BIN, or the release build in target/ (built if absent)."""
    env = os.environ.get("CE150_SIM_BIN")
    if env:
        return env
    exe = ROOT / "target" / "release" / "ce150-sim"
    if not exe.exists():
        cargo = shutil.which("cargo")
        if cargo is None:
            pytest.skip("no ce150-sim binary and no cargo")
        subprocess.run([cargo, "build", "--release", "-p", "ce150-sim"], cwd=ROOT, check=True)
    return str(exe)
