"""Shared fixtures: the `trackdyn` program (to compare the package's
results with the CLI's files) and short scenarios."""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def cli_path() -> Path:
    p = os.environ.get("TRACKDYN_CLI")
    if p:
        return Path(p)
    return REPO / "target" / "release" / "trackdyn"


@pytest.fixture(scope="session")
def cli():
    """Run the `trackdyn` program: `cli(args...)` returns its stdout."""
    exe = cli_path()
    if not exe.exists():
        pytest.fail(f"{exe} is missing: build it with `cargo build --release -p trackdyn-cli` "
                    "(or set TRACKDYN_CLI)")

    def call(*args: str) -> str:
        r = subprocess.run([str(exe), *args], capture_output=True, text=True)
        assert r.returncode == 0, f"trackdyn {' '.join(args)} failed:\n{r.stderr}"
        return r.stdout

    return call


def read_json(path: Path):
    return json.loads(Path(path).read_text())
