"""Shared paths and the command-line binary the Python results are compared with."""

import os
import pathlib
import shutil
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
MODELS = REPO / "examples" / "models"
SCENARIOS = REPO / "scenarios" / "paper"


@pytest.fixture(scope="session")
def bondkit_cli():
    """The `bondkit` command: $BONDKIT_BIN, else the debug binary `cargo test`
    builds, else `cargo run` (which builds it)."""
    named = os.environ.get("BONDKIT_BIN")
    if named:
        return [named]
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    built = target / "debug" / "bondkit"
    if built.exists():
        return [str(built)]
    if shutil.which("cargo") is None:
        pytest.skip("no bondkit binary (set BONDKIT_BIN) and no cargo to build one")
    return ["cargo", "run", "--quiet", "--manifest-path", str(REPO / "Cargo.toml"), "--"]


def run_cli(command, *args, cwd=None):
    """Runs the command line; returns the completed process (output as text)."""
    return subprocess.run(
        [*command, *args], cwd=cwd, capture_output=True, text=True, check=False
    )
