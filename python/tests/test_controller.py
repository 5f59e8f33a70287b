"""The controllers: outputs bit for bit the core's on the golden traces,
numpy dtypes and shapes, the core's errors as ValueError, reset."""

import math

import numpy as np
import pytest

import intent_disambiguation as idis
from intent_disambiguation import _core


def bits(a):
    return np.asarray(a, dtype=np.float64).tobytes()


@pytest.mark.parametrize("precision", ["f64", "f32"])
def test_golden_traces_replay_bit_for_bit_through_tick(golden_dir, precision):
    # Every recorded tick of `host-sim golden` (both studies, every scheme,
    # whole and sliced selections) fed to the Python controller's tick must
    # give the recorded output: same command, mode, flag, g*, alpha and
    # distribution bits. The controller is built from each run's header by
    # the binding's own constructor path (also used for `precision=`).
    runs = _core._golden_runs(str(golden_dir / f"golden_{precision}.bin"), precision)
    assert len(runs) > 100, "the golden file covers both studies and every scheme"
    ticks = 0
    arms = 0
    presses = 0
    for run in runs:
        c = run["controller"]
        assert c.precision == precision
        arms += isinstance(c, idis.MicoController)
        for t in run["ticks"]:
            if "switch" in t:
                # A mode-button press between two ticks: the same next mode.
                assert c.request_switch() == t["switch"], f"run {run['id']}"
                presses += 1
                continue
            got = c.tick(t["user"], t["state"])
            exp = t["output"]
            where = f"run {run['id']} tick {ticks}"
            assert bits(got.command) == bits(exp.command), where
            assert got.mode == exp.mode, where
            assert got.mode_changed == exp.mode_changed, where
            assert got.goal == exp.goal, where
            assert bits([got.alpha]) == bits([exp.alpha]), where
            assert bits(got.distribution) == bits(exp.distribution), where
            ticks += 1
    assert arms > 0, "the arm runs are replayed too"
    assert presses > 0, "the vertex-switching runs press the mode button"
    assert ticks > 10_000


def two_goals(**kw):
    return idis.Controller("r2", [[0.5, 0.3], [0.5, -0.3]], [[0], [1]], **kw)


def test_tick_returns_numpy_arrays_of_the_documented_dtypes_and_shapes():
    c = two_goals(scheme="KL", inference="bayes")
    t = c.tick([0.2, 0.0], [0.0, 0.0])
    assert isinstance(t.command, np.ndarray) and t.command.dtype == np.float64
    assert t.command.shape == (2,)
    assert isinstance(t.distribution, np.ndarray) and t.distribution.dtype == np.float64
    assert t.distribution.shape == (2,)
    assert math.isclose(t.distribution.sum(), 1.0, rel_tol=1e-12)
    assert isinstance(t.mode, int) and isinstance(t.goal, int)
    assert isinstance(t.mode_changed, bool) and isinstance(t.alpha, float)
    # The core's documented first tick (its doc example): KL asks for y,
    # and with no confidence yet the user's command passes unchanged.
    assert t.mode == 1 and t.mode_changed
    assert t.command[0] == 0.2
    assert c.goals.shape == (2, 2) and c.goals.dtype == np.float64
    se3 = idis.Controller(
        "se3",
        [[0.3, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1], [0, 0.3, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1]],
        [[0, 1, 2], [3, 4, 5]],
        start=[0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1],
    )
    t = se3.tick([0.2] * 6, [0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1])
    assert t.command.shape == (6,) and se3.goals.shape == (2, 12)


def test_the_cores_errors_raise_value_error_with_the_cores_message():
    c = two_goals()
    with pytest.raises(ValueError, match="^the user command is NaN or infinite$"):
        c.tick([float("nan"), 0.0], [0.0, 0.0])
    with pytest.raises(ValueError, match="^robot state: a pose coordinate is NaN or infinite$"):
        c.tick([0.0, 0.0], [float("inf"), 0.0])
    with pytest.raises(ValueError, match="^the goal set is empty$"):
        idis.Controller("r2", [], [[0], [1]])
    with pytest.raises(ValueError, match="mode"):
        idis.Controller("r2", [[1, 1]], [[0]])  # y is in no mode
    with pytest.raises(ValueError, match="mode"):
        c.set_mode(5)
    with pytest.raises(ValueError, match="^mode set: mode index is not in the mode set$"):
        idis.Controller("r2", [[1, 1]], [[0], [1]], initial_mode=2)


def test_bad_inputs_of_the_binding_raise_value_error():
    c = two_goals()
    with pytest.raises(ValueError, match="2 dimensions"):
        c.tick([0.2, 0.0, 0.0], [0.0, 0.0])
    with pytest.raises(ValueError, match="r2 pose has 2 numbers"):
        c.tick([0.2, 0.0], [0.0])
    with pytest.raises(ValueError, match="unknown scheme"):
        two_goals(scheme="XYZ")
    with pytest.raises(ValueError, match="unknown inference"):
        two_goals(inference="magic")
    with pytest.raises(ValueError, match="unknown space"):
        idis.Controller("r4", [[0, 0]], [[0]])
    with pytest.raises(ValueError, match="unknown precision"):
        two_goals(precision="f16")
    with pytest.raises(ValueError):
        two_goals(config={"controller": {"no_such_key": 1}})
    with pytest.raises(ValueError, match="dt"):
        two_goals(config={"controller": {"dt": -0.1}})
    with pytest.raises(ValueError, match="config"):
        two_goals(config={"controller": object()})
    # Negative indices are ValueError too (not OverflowError).
    with pytest.raises(ValueError, match="must not be negative"):
        idis.Controller("r2", [[1, 1]], [[0], [-1]])
    with pytest.raises(ValueError, match="must not be negative"):
        two_goals(initial_mode=-1)
    with pytest.raises(ValueError, match="must not be negative"):
        c.set_mode(-1)


def test_a_refused_tick_changes_nothing_and_reset_starts_over():
    # Same inputs after a refused tick give what a fresh controller gives;
    # after reset the same sequence gives the same bits again.
    seq = [([0.2, 0.0], [0.02 * i, 0.0]) for i in range(12)]
    a, b = two_goals(), two_goals()
    with pytest.raises(ValueError):
        a.tick([math.nan, 0.0], [0.0, 0.0])
    out_a = [a.tick(u, x) for u, x in seq]
    out_b = [b.tick(u, x) for u, x in seq]
    a.reset()
    assert a.mode == 0
    assert np.array_equal(a.distribution, [0.5, 0.5])
    out_c = [a.tick(u, x) for u, x in seq]
    for x, y, z in zip(out_a, out_b, out_c):
        assert bits(x.command) == bits(y.command) == bits(z.command)
        assert bits(x.distribution) == bits(y.distribution) == bits(z.distribution)
        assert x.mode == y.mode == z.mode


def test_config_dict_keys_are_the_toml_files():
    # select_every = 1 makes the first tick select (as 4 does), and
    # select_every = 0 never selects: the mode stays 0.
    never = two_goals(config={"controller": {"select_every": 0}})
    t = never.tick([0.2, 0.0], [0.0, 0.0])
    assert t.mode == 0 and not t.mode_changed
    assert "select_every" in idis.default_config_toml()
    assert "home_deg" in idis.default_config_toml(arm=True)


def test_f32_controller_outputs_are_single_precision_values():
    c = two_goals(precision="f32", scheme="GRD")
    for i in range(10):
        t = c.tick([0.2, 0.2], [0.02 * i, 0.02 * i])
        assert np.array_equal(t.command.astype(np.float32).astype(np.float64), t.command)
        assert np.float32(t.alpha) == t.alpha


HOME = np.radians([275.0, 167.0, 57.0, 241.0, 83.0, 75.0])


def test_mico_forward_kinematics_and_jacobian_agree():
    # The Jacobian's linear rows are the derivative of the forward
    # kinematics' position: central differences match to 1e-6.
    p, r = idis.mico_forward(HOME)
    assert p.shape == (3,) and r.shape == (3, 3)
    assert np.allclose(r @ r.T, np.eye(3), atol=1e-12)
    assert 0.1 < np.linalg.norm(p) < 1.0
    j = idis.mico_jacobian(HOME)
    assert j.shape == (6, 6) and j.dtype == np.float64
    h = 1e-6
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = h
        fd = (idis.mico_forward(HOME + dq)[0] - idis.mico_forward(HOME - dq)[0]) / (2 * h)
        assert np.allclose(j[:3, i], fd, atol=1e-6), i


def test_mico_dls_ik_is_the_damped_least_squares_solution_and_step_follows_it():
    # Away from joint limits and below the speed limits the rates are
    # J^T (J J^T + lambda^2 I)^-1 u with the MICO's damping lambda = 0.05 m
    # (numpy's solve as the oracle), and they reduce the twist's error.
    twist = np.array([0.02, -0.01, 0.01, 0.0, 0.0, 0.0])
    qd = idis.mico_joint_rates(HOME, twist)
    assert qd.shape == (6,)
    j = idis.mico_jacobian(HOME)
    oracle = j.T @ np.linalg.solve(j @ j.T + 0.05**2 * np.eye(6), twist)
    assert np.allclose(qd, oracle, rtol=1e-9, atol=1e-12)
    assert np.linalg.norm(j @ qd - twist) < np.linalg.norm(twist)
    q1 = idis.mico_step(HOME, twist, 0.1)
    moved = idis.mico_forward(q1)[0] - idis.mico_forward(HOME)[0]
    assert np.dot(moved, twist[:3]) > 0
    with pytest.raises(ValueError, match="6 joints"):
        idis.mico_forward([0.0] * 5)
    with pytest.raises(ValueError):
        idis.mico_forward([math.nan] * 6)


def test_mico_controller_ticks_on_joint_angles():
    p, r = idis.mico_forward(HOME)
    goals = [list(p + [0.1, 0, 0]) + list(r.reshape(-1)), list(p + [0, 0.1, 0]) + list(r.reshape(-1))]
    c = idis.MicoController(goals, scheme="KL")
    assert c.n_dims == 6 and len(c.modes) == 6
    t = c.tick([0.1, 0, 0, 0, 0, 0], HOME)
    assert t.command.shape == (6,) and t.distribution.shape == (2,)
    with pytest.raises(ValueError, match="6 joints"):
        c.tick([0.0] * 6, HOME[:5])
