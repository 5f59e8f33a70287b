"""SharedControlEnv: Gymnasium's checker, observations, determinism, and
PaperUser loops that reproduce host-sim's own run of the same trial."""

import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from intent_disambiguation import _core
from intent_disambiguation.env import PaperUser, SharedControlEnv


@pytest.mark.parametrize("space", ["r2", "se3"])
def test_env_passes_gymnasium_check_env(space):
    env = SharedControlEnv(space)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)
    # The one remark allowed: poses are unbounded (a robot can leave the
    # workspace), so the pose and goal boxes are infinite.
    other = [str(w.message) for w in caught if "infinity" not in str(w.message)]
    assert other == []


def rollout(env, seed, trial=None):
    obs, info = env.reset(seed=seed, options=None if trial is None else {"trial": trial})
    user = PaperUser(env)
    total, steps = 0.0, 0
    start = env.unwrapped.trial.distance
    while True:
        obs, reward, terminated, truncated, info = env.step(user(obs))
        total += reward
        steps += 1
        if terminated or truncated:
            return obs, total, start, terminated, truncated, info, steps


@pytest.mark.parametrize("space", ["r2", "r3", "se2", "se3"])
@pytest.mark.parametrize("condition", ["KL", "GRD", "USER"])
def test_paper_user_reproduces_the_studys_trial(space, condition):
    # The study's run of trial 0 of each seed (host-sim's PointStudy::run)
    # and a PaperUser loop through the environment measure the same:
    # steps, success, onset, assistance, accuracy, switches, stall.
    for seed in (1, 2, 3):
        env = SharedControlEnv(space, condition=condition)
        _, total, start, terminated, truncated, info, steps = rollout(env, seed)
        expected = _core._study_trial_outcome(space, seed, 0, condition)
        assert info["metrics"] == expected, (space, condition, seed)
        assert terminated == expected["reached"]
        assert truncated == (not expected["reached"])
        assert steps == expected["steps"]
        # The reward telescopes: progress sums to start less final distance.
        assert total == pytest.approx(start - env.unwrapped.trial.distance, abs=1e-9)


def test_resets_walk_the_studys_trials_and_are_deterministic():
    env = SharedControlEnv("r2")
    a, info_a = env.reset(seed=7)
    b, info_b = env.reset(seed=7)
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    assert info_a["trial"] == 0 and info_a["seed"] == 7
    c, info_c = env.reset()
    assert info_c["trial"] == 1
    d, _ = env.reset(seed=7, options={"trial": 1})
    for k in c:
        assert np.array_equal(c[k], d[k]), k
    # Trial 1 of seed 7 is host-sim's trial 1: same goals and outcome.
    _, _, _, _, _, info, _ = rollout(env, 7, trial=1)
    assert info["metrics"] == _core._study_trial_outcome("r2", 7, 1, "KL")


def test_observation_layout_dtypes_and_padding():
    env = SharedControlEnv("se2")
    obs, info = env.reset(seed=4)
    n = info["n_goals"]
    assert obs["pose"].dtype == np.float64 and obs["pose"].shape == (3,)
    assert obs["goals"].shape == (env.unwrapped.trial.max_goals, 3)
    assert np.all(obs["goals"][n:] == 0.0)
    assert np.allclose(obs["distribution"][:n], 1.0 / n) and np.all(obs["distribution"][n:] == 0)
    assert obs["alpha"].shape == (1,) and obs["alpha"][0] == 0.0
    assert env.observation_space.contains(obs)
    assert 0 <= info["intended_goal"] < n
    obs, r, term, trunc, info = env.step(np.zeros(3))
    assert isinstance(r, float) and env.observation_space.contains(obs)
    assert info["metrics"]["steps"] == 1


def test_bad_actions_raise_value_error_and_the_env_refuses_f32():
    env = SharedControlEnv("r2")
    env.reset(seed=1)
    with pytest.raises(ValueError, match="2 dimensions"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan, 0.0]))
    with pytest.raises(ValueError, match="f64"):
        SharedControlEnv("r2", config={"precision": "f32"})
