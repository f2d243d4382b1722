"""Fixtures of the hmem binding tests: the repository root and the `hmem` command.

The CLI is target/release/hmem (python/ci.sh builds it), or $HMEM_CLI.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENES = ROOT / "fixtures" / "scenes"


def cli_path() -> Path:
    return Path(os.environ.get("HMEM_CLI", ROOT / "target" / "release" / "hmem"))


@pytest.fixture(scope="session")
def cli():
    """Runs `hmem ARGS...`; returns the CompletedProcess (text)."""
    exe = cli_path()
    if not exe.exists():
        pytest.fail(f"{exe} not found: build it with `cargo build --release -p hmem-cli`")

    def call(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([str(exe), *args], capture_output=True, text=True, check=False)

    return call


@pytest.fixture(scope="session")
def cli_summary(cli):
    """The `hmem run --summary` object of a scene file."""
    cache: dict[str, dict] = {}

    def summary(path: Path) -> dict:
        key = str(path)
        if key not in cache:
            p = cli("run", "--summary", key)
            assert p.returncode == 0, p.stderr
            cache[key] = json.loads(p.stdout)
        return cache[key]

    return summary
