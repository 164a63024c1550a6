"""DQN or PPO (Stable-Baselines3) on MountainCar with a spec over a real-valued variable.

The spec is the strategy written as an objective: swing back to the left (pos <= -0.9),
then reach the flag (pos >= 0.5).  The SpecWrapper evaluates the guards and the symbolic
potential exactly on the float position (a real variable), and the shaping pays for
progress in each phase; MountainCar's own reward (-1 per step) is not used.  MountainCar
is continuous, so the acceptance is measured by rollouts here (``exact_acceptance`` needs
a finite MDP: see examples/sb3_reach.py).

    pip install 'sadsl[gym]' stable-baselines3
    python examples/sb3_mountaincar.py --steps 100000

Measured (seed 0, DQN, 100,000 steps, a shared 2-core machine): success 0.00 before and
0.10 after (20 episodes).  MountainCar needs a larger budget or tuned hyperparameters; the
example shows the wiring, not a tuned result.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import DQN, PPO

import sadsl
from sadsl.gym import SpecWrapper

SWING_THEN_CLIMB = """
spec swing_then_climb
var pos : real [-1.25, 0.65]   # a little wider than the env's: float32 overshoots -1.2
region left = pos <= -0.9
region flag = pos >= 0.5
automaton {
  initial valley
  accepting top
  valley -> swung on left
  valley -> valley on else
  swung -> top on flag
  swung -> swung on else
  top -> top on true
}
"""
GAMMA = 0.99


def position(obs: np.ndarray) -> dict[str, float]:  # module-level: the wrapper pickles
    return {"pos": float(obs[0])}


def make_env() -> SpecWrapper:
    return SpecWrapper(
        gym.make("MountainCar-v0"),  # TimeLimit(200) inside: timeout="truncate"
        sadsl.parse(SWING_THEN_CLIMB),
        valuation=position,
        gamma=GAMMA,
        reward_scale=10.0,  # positions span 1.8: scale the potential up to the d_max of 50
    )


def success_rate(model: DQN | PPO, episodes: int = 20) -> float:
    env, wins = make_env(), 0
    for episode in range(episodes):
        obs, _ = env.reset(seed=10_000 + episode)
        while True:
            action, _ = model.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(int(action))
            if terminated or truncated:
                break
        wins += info["is_success"]
    return wins / episodes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--algorithm", choices=["DQN", "PPO"], default="DQN")
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=20, help="rollouts for the success rate")
    args = parser.parse_args()
    torch.set_num_threads(1)  # small networks: more threads only contend
    env = make_env()
    if args.algorithm == "DQN":
        model: DQN | PPO = DQN(
            "MultiInputPolicy", env, gamma=GAMMA, learning_starts=1000,
            exploration_fraction=0.3, seed=args.seed,
        )  # fmt: skip
    else:
        model = PPO("MultiInputPolicy", env, gamma=GAMMA, seed=args.seed)
    before = success_rate(model, args.episodes)
    model.learn(total_timesteps=args.steps)
    after = success_rate(model, args.episodes)
    print(f"{args.algorithm}, {args.steps} steps: success {before:.2f} before, "
          f"{after:.2f} after ({args.episodes} episodes)")  # fmt: skip


if __name__ == "__main__":
    main()
