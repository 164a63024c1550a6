"""Dump short runs of every paper task, configuration, method and two seeds as JSON, to compare two
checkouts byte for byte (a refactor or a speed-up must not change a number).

Run in each checkout and compare:
    python benchmarks/dump_curves.py 120 > /tmp/a.json   # (in the other checkout: b.json)
    cmp /tmp/a.json /tmp/b.json
"""

from __future__ import annotations

import json
import sys

import numpy as np

import sadsl
from sadsl.errors import NotApplicableError
from sadsl.experiments.run import train


def main() -> None:
    episodes = int(sys.argv[1]) if len(sys.argv) > 1 else 120
    out = {}
    for name in ["reach", "recurrence", "sequential", "branching"]:
        base = sadsl.load_task(f"specs/{name}.toml")
        for cfg in base.configurations:
            task = base.configured(cfg.name)
            for method in task.train.methods:
                for seed in (0, 100):
                    try:
                        r = train(task, method, seed, episodes=episodes)
                    except NotApplicableError:  # e.g. the tau-MDP under the paper's time-out
                        continue
                    out[f"{name}/{cfg.name}/{method}/{seed}"] = {
                        "curve": r.curve,
                        "p_star": r.p_star,
                        "steps": r.steps,
                        "acc": r.accepted_training_episodes,
                        "q": None if r.q is None else float(np.asarray(r.q).sum()),
                    }
    print(json.dumps(out, sort_keys=True))


if __name__ == "__main__":
    main()
