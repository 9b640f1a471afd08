"""Shared fixtures: the command-line binary the Python packings are held to."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """Runs ``grainpack ARGS…`` (``$GRAINPACK_BIN``, else the repository's release build, which
    the README's test command has just built) and returns its completed process."""
    binary = os.environ.get("GRAINPACK_BIN") or str(REPO / "target" / "release" / "grainpack")
    if not os.access(binary, os.X_OK):
        pytest.fail(f"no grainpack binary at {binary}: run `cargo build --release` or set GRAINPACK_BIN")

    def run(*args, check=True):
        return subprocess.run([binary, *map(str, args)], capture_output=True, text=True, check=check)

    return run
