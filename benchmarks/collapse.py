"""Why a time-less run collapses: the final Q table of one run, read along the greedy path.

    python benchmarks/collapse.py sequential symbolic 0 --configuration paper

prints the run's final exact acceptance, then, from the start, the most likely greedy path
(slip ignored): each state's maximising actions, max Q, Phi(s, q), how far max Q is from
d_max + Phi(s, q) (the value of EVERY action of a state from which acceptance is sure, in
the undiscounted (s, q) problem: the shaped return telescopes to d_max + Phi(x_0),
SEMANTICS.md 5.1, 5.3) and how far the best action is ahead of the second best; it stops
at the first state it revisits (a greedy cycle).
"""

from __future__ import annotations

import argparse

import numpy as np

import sadsl
from sadsl.experiments.run import train
from sadsl.rl.product import build_product


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("task")
    ap.add_argument("method")
    ap.add_argument("seed", type=int)
    ap.add_argument("--configuration", default="paper")
    ap.add_argument("--episodes", type=int, default=None)
    ap.add_argument("--steps", type=int, default=80)
    args = ap.parse_args()
    task = sadsl.load_task(f"specs/{args.task}.toml").configured(args.configuration)
    record = train(task, args.method, args.seed, episodes=args.episodes)
    q = record.q
    assert q is not None
    product = build_product(task)
    n = product.n_env_states
    names = product.mdp.action_names
    phi = product.phi.reshape(-1)
    d_max = task.train.d_max
    print(
        f"{task.name} / {args.method} / seed {args.seed} / {task.train.name}: final exact "
        f"{record.final_exact:.4f}, {record.accepted_training_episodes} accepting training "
        f"episodes of {record.episodes}"
    )
    x = int(product.starts[0])
    seen: dict[int, int] = {}
    for t in range(args.steps):
        s, loc = x % n, x // n
        row = q[x]
        best = np.flatnonzero(row == row.max())
        where = ", ".join(f"{k}={v}" for k, v in product.mdp.valuation(s).items())
        acts = " ".join(names[b] for b in best)
        second = np.sort(row)[-2]
        print(
            f"  t={t:3d} {product.compiled.locations[loc]:>4} ({where}): max Q {row.max():9.4f}"
            f"  Phi {phi[x]:6.2f}  max Q - d_max - Phi {row.max() - d_max - phi[x]:+.1e}"
            f"  best - 2nd {row.max() - second:.1e}  greedy {{{acts}}}"
        )
        if x in seen:
            print(f"  back at the state of t={seen[x]}: a greedy cycle")
            break
        if product.is_accepting[x]:
            print("  accepted")
            break
        seen[x] = t
        a = int(best[0])
        k = int(np.argmax(product.probabilities[x, a]))
        x = int(product.next_state[x, a, k])


if __name__ == "__main__":
    main()
