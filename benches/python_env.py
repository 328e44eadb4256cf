"""Env steps per second of bayesteer's Gymnasium environments (a benchmark
script, not a test).

Prints, with 19 beams and one 2 ms physics step per env step:

- ``LateralEnv.step`` in a plain Python loop (the raw env, and through
  ``gymnasium.make`` with its checker and order-enforcing wrappers);
- ``LateralVectorEnv.step`` (world steps per second: num_envs per call);
- f1tenth_gym's single-env figure, when it is installed, and the ratios.

    .venv/bin/python benches/python_env.py [--seconds 3] [--num-envs 64]
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

import bayesteer  # noqa: F401  (registers bayesteer/Lateral-v0)
from bayesteer.env import LateralEnv
from bayesteer.vector_env import LateralVectorEnv


def rate(step: Callable[[], int], seconds: float) -> float:
    """Calls `step` (which returns the steps it took) for about `seconds`;
    returns steps per second."""
    step()  # warm up
    n = 0
    t0 = time.perf_counter()
    while True:
        n += step()
        dt = time.perf_counter() - t0
        if dt >= seconds:
            return n / dt


def single(env: gym.Env, seconds: float, chunk: int = 1000) -> float:
    env.reset(seed=0)
    action = np.array([0.02], dtype=np.float32)

    def run() -> int:
        for _ in range(chunk):
            _, _, term, trunc, _ = env.step(action)
            if term or trunc:
                env.reset()
        return chunk

    return rate(run, seconds)


def vector(num_envs: int, threads: int | None, seconds: float) -> float:
    venv = LateralVectorEnv(num_envs, threads=threads)
    venv.reset(seed=0)
    actions = np.full((num_envs, 1), 0.02, dtype=np.float32)

    def run() -> int:
        for _ in range(50):
            venv.step(actions)
        return 50 * num_envs

    return rate(run, seconds)


def f1tenth(seconds: float) -> float | str:
    """f1tenth_gym's single-agent step rate, or why it could not be run.

    Tries the gymnasium-based f1tenth_gym (``f1tenth_gym:f1tenth-v0``) and
    the older gym-based f110_gym (``f110_gym:f110-v0``, 4-tuple steps)."""
    import importlib
    import importlib.util

    for module, env_id in [("f1tenth_gym", "f1tenth_gym:f1tenth-v0"),
                           ("f110_gym", "f110_gym:f110-v0")]:
        if importlib.util.find_spec(module) is None:
            continue
        try:
            gym_mod: Any = gym if module == "f1tenth_gym" else importlib.import_module("gym")
            env: Any = gym_mod.make(env_id, num_agents=1)
            poses = np.array([[0.0, 0.0, 0.0]])
            if module == "f1tenth_gym":
                env.reset(options={"poses": poses})
            else:
                env.reset(poses=poses)
            action = np.array([[0.0, 1.0]])

            def run() -> int:
                for _ in range(200):
                    out = env.step(action)
                    if bool(out[2]) or (len(out) == 5 and bool(out[3])):
                        env.reset(options={"poses": poses}) if module == "f1tenth_gym" \
                            else env.reset(poses=poses)
                return 200

            return rate(run, seconds)
        except Exception as e:  # a third-party package: report, do not fail
            return f"{module} is installed but could not be run: {e}"
    return "not installed (pip install f1tenth_gym to compare)"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="time per measurement")
    ap.add_argument("--num-envs", type=int, default=64, help="worlds in the vector env")
    ap.add_argument("--threads", type=int, default=None, help="vector env threads")
    args = ap.parse_args()

    load = os.getloadavg()[0]
    print(f"bayesteer {bayesteer.__version__}, {os.cpu_count()} cores (load average {load:.1f}: "
          "other processes share them), 19 beams, 1 physics step/env step")
    raw = single(LateralEnv(), args.seconds)
    print(f"LateralEnv.step (raw)            {raw:12,.0f} steps/s   (target 50,000)")
    made = single(gym.make("bayesteer/Lateral-v0"), args.seconds)
    print(f"LateralEnv.step (gymnasium.make) {made:12,.0f} steps/s")
    for threads in ([1, args.threads or os.cpu_count() or 1]):
        v = vector(args.num_envs, threads, args.seconds)
        print(f"LateralVectorEnv x{args.num_envs}, {threads} thread(s) {v:12,.0f} world steps/s"
              + ("   (target 200,000 on two cores)" if threads > 1 else ""))
    f1 = f1tenth(args.seconds)
    if isinstance(f1, str):
        print(f"f1tenth_gym: {f1}")
    else:
        print(f"f1tenth_gym f110-v0 step        {f1:12,.0f} steps/s")
        print(f"ratio: LateralEnv / f1tenth = {raw / f1:.1f}x, vector / f1tenth = {v / f1:.1f}x")


if __name__ == "__main__":
    main()
