"""The studies through host-sim's engine: rows bit-identical to the
command line's trials.csv, independent of the thread count."""

import subprocess

import pandas as pd
import pytest

import intent_disambiguation as idis


def host_sim_csv(host_sim, tmp_path, *args, name="trials.csv"):
    out = tmp_path / "out"
    subprocess.run(
        [host_sim, "--quiet", *args, "--out", str(out)], check=True, capture_output=True
    )
    return (out / name).read_text()


def test_point_study_rows_equal_host_sim_study(host_sim, tmp_path):
    # The same seed, trials and spaces: the binding's trials.csv text is
    # host-sim's byte for byte, and its typed records are the file's values
    # parsed exactly (floats are shortest round-trip text).
    expected = host_sim_csv(
        host_sim, tmp_path, "study", "--trials", "6", "--seed", "11", "--spaces", "r2,se3"
    )
    r = idis.run_study(trials=6, seed=11, spaces=["r2", "se3"], threads=2)
    assert r.csv == expected
    assert r.records == idis.parse_trials_csv(expected)
    # 2 spaces x 6 trials x 7 conditions (GRD, ENT, KL, HEU, ADA, GRD-S,
    # ADA-S).
    assert len(r.records) == 84
    assert {row["space"] for row in r.records} == {"r2", "se3"}
    row = r.records[0]
    assert isinstance(row["trial"], int) and isinstance(row["reached"], bool)
    assert isinstance(row["accuracy"], float)
    assert isinstance(r.frame, pd.DataFrame) and len(r.frame) == 84
    assert r.summary["seed"] == 11
    assert r.summary["conditions"] == ["GRD", "ENT", "KL", "HEU", "ADA", "GRD-S", "ADA-S"]


def test_thread_count_changes_no_row():
    a = idis.run_study(trials=4, seed=3, spaces=["se2"], threads=1)
    b = idis.run_study(trials=4, seed=3, spaces=["se2"], threads=2)
    assert a.csv == b.csv


def test_config_dict_reaches_the_study(host_sim, tmp_path):
    # A config dict is read as a TOML file is: the same keys through
    # --config give the same rows.
    cfg = tmp_path / "c.toml"
    cfg.write_text("no_assistance_control = true\n[world]\nsteps = 60\n")
    expected = host_sim_csv(
        host_sim, tmp_path, "study", "--trials", "3", "--seed", "5", "--spaces", "r3",
        "--config", str(cfg),
    )
    r = idis.run_study(
        config={"no_assistance_control": True, "world": {"steps": 60}},
        trials=3, seed=5, spaces=["r3"],
    )
    assert r.csv == expected
    assert "USER" in {row["scheme"] for row in r.records}
    assert max(row["steps"] for row in r.records) <= 60


def test_arm_study_rows_equal_host_sim_arm(host_sim, tmp_path):
    expected = host_sim_csv(
        host_sim, tmp_path, "arm", "--trials", "2", "--seed", "9", name="arm_trials.csv"
    )
    r = idis.run_arm_study(trials=2, seed=9)
    assert r.csv == expected
    assert r.records == idis.parse_trials_csv(expected)
    assert {row["task"] for row in r.records} == set(idis.arm_tasks())
    assert all(isinstance(row["sparsity"], float) for row in r.records)


def test_bad_study_arguments_raise_value_error():
    with pytest.raises(ValueError, match="unknown space"):
        idis.run_study(trials=1, spaces=["r5"])
    with pytest.raises(ValueError):
        idis.run_study(trials=0)
    with pytest.raises(ValueError, match="threads"):
        idis.run_study(trials=1, threads=0)
    with pytest.raises(ValueError):
        idis.run_study(config={"world": {"no_such_key": 1}}, trials=1)
    with pytest.raises(ValueError):
        idis.run_arm_study(config={"no_such_key": 1}, trials=1)
