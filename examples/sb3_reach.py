"""PPO and DQN (Stable-Baselines3) on sadsl/Reach-v0, with the exact acceptance logged.

The callback evaluates each model exactly every ``--every`` steps: the probability that
its greedy policy reaches A within the horizon, computed on the product MDP (no rollouts).
The plot shows the two curves; the best model of each run is kept.

    pip install 'sadsl[gym,plot]' stable-baselines3
    python examples/sb3_reach.py --steps 50000 --plot docs/sb3_reach.png
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import torch
from stable_baselines3 import DQN, PPO

import sadsl.gym  # noqa: F401  (registers the ids)
from sadsl.gym.exact import exact_acceptance
from sadsl.gym.sb3 import ExactAcceptanceCallback

GAMMA = 0.99  # the learner's discount factor, and so the shaping's


def run(algorithm: str, steps: int, every: int, seed: int) -> ExactAcceptanceCallback:
    env = gym.make("sadsl/Reach-v0", gamma=GAMMA)  # Dict observation, timeout="truncate"
    if algorithm == "PPO":
        model = PPO("MultiInputPolicy", env, gamma=GAMMA, n_steps=512, batch_size=64, seed=seed)
    else:
        model = DQN("MultiInputPolicy", env, gamma=GAMMA, learning_starts=500, seed=seed)
    callback = ExactAcceptanceCallback(env, every=every)
    model.learn(total_timesteps=steps, callback=callback)
    final = exact_acceptance(env, model)
    callback.restore_best()  # the best model by exact acceptance, not the last one
    print(
        f"{algorithm}: final {final:.4f}, best {callback.log.best:.4f} "
        f"at step {callback.log.best_step} ({len(callback.log.steps)} evaluations)"
    )
    return callback


def plot(curves: dict[str, ExactAcceptanceCallback], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=100)
    for name, callback in curves.items():
        ax.plot(callback.log.steps, callback.log.values, label=name, marker=".")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("exact acceptance probability")
    ax.set_ylim(-0.03, 1.03)
    ax.set_title("sadsl/Reach-v0, symbolic reward, gamma = 0.99")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    print(f"wrote {path}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=20_000, help="steps per run")
    parser.add_argument("--every", type=int, default=1_000, help="steps between evaluations")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--plot", help="write the curves to this PNG")
    args = parser.parse_args()
    torch.set_num_threads(1)  # small networks: more threads only contend
    curves = {name: run(name, args.steps, args.every, args.seed) for name in ("PPO", "DQN")}
    if args.plot:
        plot(curves, args.plot)


if __name__ == "__main__":
    main()
