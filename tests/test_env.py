"""The Gymnasium environment bayesteer/Lateral-v0 and its vectorised form."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import bayesteer
from bayesteer.env import LateralEnv
from bayesteer.vector_env import LateralVectorEnv


def test_check_env_passes() -> None:
    check_env(LateralEnv(), skip_render_check=True)


def test_registered_id_makes_the_env() -> None:
    env = gym.make("bayesteer/Lateral-v0", physics_steps=2)
    assert isinstance(env.unwrapped, LateralEnv)
    assert env.unwrapped.sim.step_time == pytest.approx(0.004)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (19,) and obs.dtype == np.float32
    env.close()


def test_spaces() -> None:
    env = LateralEnv()
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    assert env.observation_space.shape == (19,)
    assert env.observation_space.high[0] == pytest.approx(200.0)
    env3 = LateralEnv(lidar={"angles_deg": [-30.0, 0.0, 30.0], "range": 50.0})
    assert env3.observation_space.shape == (3,)
    assert env3.observation_space.high[0] == pytest.approx(50.0)


def rollout(env: LateralEnv, seed: int, steps: int, steer: float = 0.0) -> list:
    obs, _ = env.reset(seed=seed)
    out = [obs.copy()]
    for _ in range(steps):
        obs, r, term, trunc, _ = env.step(np.array([steer], np.float32))
        out.append((obs.copy(), r, term, trunc))
        if term or trunc:
            break
    return out


def _same(a: list, b: list) -> bool:
    if len(a) != len(b) or not np.array_equal(a[0], b[0]):
        return False
    return all(np.array_equal(x[0], y[0]) and x[1:] == y[1:] for x, y in zip(a[1:], b[1:]))


def test_same_seed_same_episode_even_with_noise() -> None:
    env = LateralEnv(lidar={"noise": True})
    a = rollout(env, 5, 200, 0.05)
    b = rollout(LateralEnv(lidar={"noise": True}), 5, 200, 0.05)
    assert _same(a, b)
    c = rollout(env, 6, 200, 0.05)
    assert not np.array_equal(a[0], c[0])


def test_options_fix_the_start_and_change_the_track() -> None:
    env = LateralEnv()
    _, info = env.reset(seed=1, options={"start_s": 100.0, "offset": -1.0, "speed": 5.0})
    assert info["s"] == pytest.approx(100.0, abs=1e-6)
    assert env.sim.s == pytest.approx(100.0, abs=1e-6)
    _, info = env.reset(options={"track": "longmere", "start_s": 0.0})
    assert env.track.name == "longmere"
    with pytest.raises(ValueError, match="unknown keys"):
        env.reset(options={"startS": 1.0})


def test_speed_is_held_by_the_controller_and_progress_is_rewarded() -> None:
    env = LateralEnv(random_start=False, target_speed=15.0)
    env.reset(seed=0)
    total = 0.0
    for _ in range(1500):  # 3 s on the start straight
        _, r, term, trunc, info = env.step(np.zeros(1, np.float32))
        total += r
        assert not term
    assert 10.0 < info["speed_mps"] < 17.0
    assert total == pytest.approx(info["s"], rel=0.05)


def test_crash_terminates_and_off_track_is_penalised() -> None:
    env = LateralEnv(random_start=False)
    env.reset(seed=0)
    rewards = []
    for _ in range(20_000):
        _, r, term, trunc, info = env.step(np.ones(1, np.float32))
        rewards.append(r)
        if term or trunc:
            break
    assert term and info["crash"] and not trunc
    assert min(rewards) < 0.0  # off the track before the wall


def test_time_limit_truncates() -> None:
    env = LateralEnv(random_start=False, max_time=0.1, physics_steps=5)
    env.reset(seed=0)
    for i in range(100):
        _, _, term, trunc, info = env.step(np.zeros(1, np.float32))
        if trunc:
            break
    assert trunc and not term and i == 9  # 10 steps of 10 ms
    assert info["time_s"] == pytest.approx(0.1)


def test_bad_arguments() -> None:
    with pytest.raises(bayesteer.ConfigError, match="physics_steps"):
        LateralEnv(physics_steps=0)
    with pytest.raises(bayesteer.TrackError):
        LateralEnv("no-such-track")
    env = LateralEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan], np.float32))


def test_vector_env_matches_the_single_env_per_copy() -> None:
    n = 4
    venv = LateralVectorEnv(n, random_start=False, max_time=0.2)
    obs, _ = venv.reset(seed=3)
    assert obs.shape == (n, 19) and obs.dtype == np.float32
    single = LateralEnv(random_start=False, max_time=0.2)
    s_obs, _ = single.reset(seed=0)
    assert np.array_equal(obs[0], s_obs)
    steer = np.linspace(-0.1, 0.1, n).astype(np.float32)[:, None]
    for _ in range(20):
        obs, r, term, trunc, _ = venv.step(steer)
        s_obs, s_r, *_ = single.step(steer[0])
        assert np.array_equal(obs[0], s_obs) and r[0] == s_r
    assert not np.array_equal(obs[0], obs[-1])


def test_vector_env_autoresets_on_the_next_step() -> None:
    venv = LateralVectorEnv(2, random_start=False, max_time=0.01)
    venv.reset(seed=0)
    for i in range(5):
        _, r, term, trunc, _ = venv.step(np.zeros((2, 1), np.float32))
    assert trunc.all() and not term.any()
    obs, r, term, trunc, _ = venv.step(np.zeros((2, 1), np.float32))
    assert (r == 0).all() and not trunc.any()
    assert np.allclose(venv.batch.s(), 0.0, atol=1e-6)


def test_vector_env_is_deterministic_and_independent_of_threads() -> None:
    def run(threads: int, seed: int) -> list:
        venv = LateralVectorEnv(6, threads=threads, max_time=0.05)
        obs, _ = venv.reset(seed=seed)
        out = [obs]
        rng = np.random.default_rng(0)
        for _ in range(60):
            a = rng.uniform(-1, 1, (6, 1)).astype(np.float32)
            obs, r, te, tr, _ = venv.step(a)
            out += [obs, r, te, tr]
        return out
    a, b, c = run(1, 9), run(3, 9), run(2, 10)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not np.array_equal(a[0], c[0])


def test_vector_env_via_make_vec() -> None:
    venv = gym.make_vec("bayesteer/Lateral-v0", num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(venv.unwrapped, LateralVectorEnv)
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (3, 19)
    venv.step(venv.action_space.sample())
    with pytest.raises(ValueError, match=r"\(3,\)"):
        venv.step(np.zeros((2, 1), np.float32))
