"""The Gymnasium environment visuomotor/Reach-v0."""

from __future__ import annotations

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import visuomotor  # noqa: F401  (registers the environment)
from conftest import kinematic_fig7


@pytest.fixture
def scn(tmp_path):
    return str(kinematic_fig7(tmp_path, 10))


def test_registered_on_import():
    assert "visuomotor/Reach-v0" in gymnasium.registry


def test_check_env_passes_with_no_warning():
    env = gymnasium.make("visuomotor/Reach-v0", render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    frame = env.unwrapped.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3


def test_same_seed_same_observations_over_1000_random_actions(scn):
    envs = [gymnasium.make("visuomotor/Reach-v0", scenario=scn) for _ in range(2)]
    obs = [e.reset(seed=42)[0] for e in envs]
    np.testing.assert_array_equal(*obs)
    actions = np.random.default_rng(0)
    refused = 0
    for _ in range(1000):
        a = actions.uniform(-1, 1, 3)
        steps = [e.step(a) for e in envs]
        (o0, r0, t0, u0, i0), (o1, r1, t1, u1, i1) = steps
        np.testing.assert_array_equal(o0, o1)
        assert (r0, t0, u0, i0["refused"], i0["seen"]) == (r1, t1, u1, i1["refused"], i1["seen"])
        assert np.all(np.isfinite(o0))
        refused += i0["refused"] is not None
        if t0 or u0:
            o = [e.reset()[0] for e in envs]
            np.testing.assert_array_equal(*o)
    assert refused > 0


def test_a_random_action_into_the_table_is_refused_with_nothing_moved(scn):
    env = gymnasium.make("visuomotor/Reach-v0", scenario=scn, action="rad").unwrapped
    obs, _ = env.reset(seed=1)
    rng = np.random.default_rng(5)
    for _ in range(2000):
        before = env.rig.joints()
        lamp = env.rig.truth()["lamp"]
        a = rng.uniform(env._lo, env._hi)
        o, r, term, trunc, info = env.step(a)
        if info["refused"] is not None:
            np.testing.assert_array_equal(env.rig.joints(), before)
            np.testing.assert_array_equal(env.rig.truth()["lamp"], lamp)
            np.testing.assert_array_equal(o, obs)
            assert r <= -env.refused_penalty
            if "zone `table`" in info["refused"]:
                return
            continue
        obs = o
        if term or trunc:
            obs, _ = env.reset()
    pytest.fail("no random action entered the table in 2000 tries")


@pytest.mark.parametrize("bad, what", [(np.zeros(2), "shape"), ([0.0, np.nan, 0.0], "finite")])
def test_a_bad_action_raises_value_error_naming_it(scn, bad, what):
    env = gymnasium.make("visuomotor/Reach-v0", scenario=scn)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=f"action: .*{what}"):
        env.step(bad)


def test_events_keep_their_clock_across_episodes(tmp_path):
    text = kinematic_fig7(tmp_path, 10).read_text().replace("at_step = 3000", "at_step = 3")
    p = tmp_path / "early.toml"
    p.write_text(text)
    env = gymnasium.make("visuomotor/Reach-v0", scenario=str(p)).unwrapped
    seen = [env.reset(seed=k)[1]["events"] for k in range(6)]
    assert seen == [[], [], [], ["segment Tool +100 mm"], [], []]


def test_true_mm_reward_is_the_simulators_distance(scn):
    env = gymnasium.make("visuomotor/Reach-v0", scenario=scn, reward="true_mm").unwrapped
    env.reset(seed=3)
    _, r, _, _, info = env.step(np.zeros(3))
    if info["refused"] is None:
        assert r == pytest.approx(-env.rig.truth()["error_mm"])
