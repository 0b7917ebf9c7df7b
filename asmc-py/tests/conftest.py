"""Shared fixtures: where the Rust programs are (for the bit-for-bit comparisons)."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def _examples_dir() -> pathlib.Path:
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    if not target.is_absolute():
        target = REPO / target
    return target / "release" / "examples"


@pytest.fixture(scope="session")
def program():
    """A function running a built example program (``formation``, ``table1``) and returning
    its stdout. Skips when they are not built, unless ``ASMC_REQUIRE_PROGRAMS=1`` (CI), where
    a missing program fails the test."""
    d = _examples_dir()

    def run(name, *args):
        exe = d / name
        if not exe.exists():
            if os.environ.get("ASMC_REQUIRE_PROGRAMS") == "1":
                pytest.fail(f"{exe} is not built (cargo build --release --example {name})")
            pytest.skip(f"{exe} is not built")
        return subprocess.run([str(exe), *args], check=True, capture_output=True, text=True).stdout

    return run
