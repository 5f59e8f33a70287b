"""The examples run: Fig. 2 is written as a PNG, the pandas script prints
its paired tests."""

import pathlib
import subprocess
import sys

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def test_fig2_example_writes_a_png(tmp_path):
    out = tmp_path / "fig2.png"
    r = subprocess.run(
        [sys.executable, str(EXAMPLES / "fig2_rollout.py"), "--seed", "3", "--out", str(out)],
        capture_output=True, text=True, check=True,
    )
    assert "wrote" in r.stdout
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_pandas_example_prints_paired_tests():
    r = subprocess.run(
        [sys.executable, str(EXAMPLES / "study_pandas.py"), "--trials", "12", "--spaces", "r2"],
        capture_output=True, text=True, check=True,
    )
    lines = r.stdout.splitlines()
    # GRD, ENT, KL, HEU, ADA and the stall-aware GRD-S and ADA-S.
    assert lines[0].startswith("84 runs: 1 spaces x 12 trials x 7 conditions")
    # 6 schemes against GRD x (3 metrics + success) rows after the header.
    body = [l for l in lines[2:] if l.strip().startswith("r2")]
    assert len(body) == 24
    assert any("success" in l for l in body) and any("accuracy" in l for l in body)
