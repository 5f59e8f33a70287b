"""Shared fixtures: where python/run-tests put host-sim and the golden traces."""

import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def host_sim() -> str:
    """The release host-sim binary the comparisons run."""
    path = os.environ.get("INTENT_HOST_SIM", str(ROOT / "target/release/host-sim"))
    if not os.path.exists(path):
        pytest.fail(f"host-sim not built at {path}: run python/run-tests")
    return path


@pytest.fixture(scope="session")
def golden_dir() -> pathlib.Path:
    """The directory `host-sim golden --out` wrote."""
    d = pathlib.Path(os.environ.get("INTENT_GOLDEN_DIR", str(ROOT / "target/golden")))
    if not (d / "golden_f64.bin").exists():
        pytest.fail(f"no golden traces in {d}: run python/run-tests")
    return d
