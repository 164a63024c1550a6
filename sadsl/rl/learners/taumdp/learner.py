"""Q-learning over hashed (t, history) keys with the automaton methods' protocol.

The same schedules, tie-breaking and uniforms as :mod:`sadsl.rl.learners.kernel`; the
Q table is a dict over the keys that were visited.  Exact evaluation runs where the
reachable histories can be enumerated (NaN otherwise).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...methods.taumdp import check_options
from ...product import Product
from ...tasks import Task, TrainConfig
from .evaluate import QTable, exact_acceptance, sampled_acceptance
from .histories import CLIP, STATE_LIMIT, TauMDP, build_taumdp, reachable_histories, unique

__all__ = ["HistoryQLearning", "TauLearner"]


class HistoryQLearning:
    """Tabular Q-learning on the tau-MDP's (t, history) states."""

    def __init__(
        self, mdp: TauMDP, cfg: TrainConfig, episodes: int, rewards: dict[int, float]
    ) -> None:
        self.mdp, self.cfg, self.rew = mdp, cfg, rewards
        self.q: QTable = {}
        self.eps_steps = cfg.epsilon.fraction * episodes * mdp.steps
        env = mdp.product.mdp
        self.succ = env.successors.reshape(-1).tolist()
        self.cum = env.cumulative.reshape(-1).tolist()
        self.terminal = env.terminal.tolist()
        self.delta = mdp.product.delta.tolist()
        self.starts = env.start_states.tolist()
        self.start_cum = np.cumsum(env.start[env.start_states]).tolist()

    def reward(self, code: int) -> float:
        r = self.rew.get(code)
        if r is None:
            r = float(self.mdp.rewards(np.array([self.mdp.cells(code)]))[0])
            self.rew[code] = r
        return r

    def train(
        self, rand: NDArray[np.float64], step0: int, ustart: NDArray[np.float64] | None = None
    ) -> tuple[int, int]:
        """Train ``len(rand)`` episodes (three uniforms per step); (steps, accepted episodes)."""
        m, cfg, Q, succ, cum, delta = self.mdp, self.cfg, self.q, self.succ, self.cum, self.delta
        q_init, gamma, tis = float(cfg.q_init), cfg.discount, cfg.time_in_state
        e0, e1, es = cfg.epsilon.start, cfg.epsilon.end, self.eps_steps
        lr_inv, lr_val, lr_floor = (
            cfg.learning_rate.kind == "inverse",
            cfg.learning_rate.value,
            cfg.learning_rate.floor,
        )
        base, keep, width, first_paid, last_t = m.base, m.keep, m.width, m.tau - 1, m.steps - 1
        n_a = m.product.n_actions
        n_k = m.product.n_outcomes
        terminal, starts, start_cum = self.terminal, self.starts, self.start_cum
        acc, step, accepted = m.product.accepting, step0, 0
        initial = m.product.compiled.initial
        for e, episode in enumerate(rand.tolist()):
            j = 0
            if len(starts) > 1:
                assert ustart is not None, "several start states: pass ustart"
                while j < len(starts) - 1 and ustart[e] >= start_cum[j]:
                    j += 1
            cell = starts[j]
            code, loc = m.start_codes[j], delta[initial][cell]
            for t in range(m.steps):
                u0, u1, u2 = episode[t]
                key = t * width + code if tis else code
                row = Q.get(key)
                if row is None:
                    row = Q[key] = [q_init] * n_a
                eps = e1 if step >= es else e0 + (e1 - e0) * step / es
                if u0 < eps:
                    a = int(u1 * n_a)
                else:
                    best = max(row)
                    ties = [b for b in range(n_a) if row[b] == best]
                    a = ties[int(u1 * len(ties))] if len(ties) > 1 else ties[0]
                at = (cell * n_a + a) * n_k
                k = 0
                while k < n_k - 1 and u2 >= cum[at + k]:
                    k += 1
                cell = succ[at + k]
                code = (code % keep) * base + cell
                r = self.reward(code) if t + 1 >= first_paid else 0.0
                ended = terminal[cell]
                if t == last_t or ended:
                    target = r
                else:
                    nxt = Q.get((t + 1) * width + code if tis else code)
                    target = r + gamma * (max(nxt) if nxt is not None else q_init)
                lr = max(lr_floor, 1.0 / (step + 1)) if lr_inv else lr_val
                row[a] += lr * (target - row[a])
                step += 1
                loc = delta[loc][cell]
                if ended:
                    break
            accepted += loc == acc
        return step - step0, accepted


_SETUPS: dict[tuple[Any, ...], tuple[Any, dict[int, float]]] = {}  # per process, a few


def _setup(mdp: TauMDP, limit: int) -> tuple[list[NDArray[np.int64]] | None, dict[int, float]]:
    """The reachable histories of ``mdp`` and the rewards of the complete windows among
    them, computed once per process for each tau-MDP (the seeds of a sweep share them:
    the keys are everything they are computed from)."""
    env = mdp.product.mdp
    key = (
        limit, mdp.shape.text, mdp.beta, mdp.steps, mdp.base, mdp.tau, tuple(mdp.start_codes),
        env.successors.tobytes(), (env.probabilities > 0).tobytes(), env.terminal.tobytes(),
        mdp.values.tobytes(), mdp.names, mdp.rho_range,
        tuple(sorted(map(str, mdp.regions.items()))),
    )  # fmt: skip
    if key not in _SETUPS:
        histories = reachable_histories(mdp, limit)
        rewards: dict[int, float] = {}
        if histories is not None:
            complete = unique(np.concatenate(histories[mdp.tau - 1 :]))
            values = mdp.rewards(mdp.decode(complete)).tolist()
            rewards = dict(zip(complete.tolist(), values, strict=True))
        if len(_SETUPS) >= 4:
            _SETUPS.pop(next(iter(_SETUPS)))
        _SETUPS[key] = (histories, rewards)
    return _SETUPS[key]


class TauLearner:
    """The :class:`~sadsl.rl.learners.base.Learner` of the tau-MDP method."""

    engine = "python"

    def __init__(
        self,
        task: Task,
        product: Product,
        train: TrainConfig,
        episodes: int,
        engine: str = "python",
        max_states: int | None = None,
    ) -> None:
        check_options(task.name, train)
        self.mdp = build_taumdp(task, product)
        t0 = time.perf_counter()
        limit = STATE_LIMIT if max_states is None else max_states
        self.histories, rewards = _setup(self.mdp, limit)
        self.setup_seconds = time.perf_counter() - t0
        self.learner = HistoryQLearning(self.mdp, train, episodes, dict(rewards))
        self.episode_steps = self.mdp.steps
        self.step_uniforms = 3
        self.horizon = self.mdp.product.horizon
        self.start_uniforms = len(product.starts) > 1
        self.time_in_state = bool(train.time_in_state)  # "auto" resolved by make_learner
        self._pool: NDArray[np.float64] = np.zeros(0)

    def train(
        self, rand: NDArray[np.float64], step0: int, ustart: NDArray[np.float64] | None
    ) -> tuple[int, int]:
        return self.learner.train(rand, step0, ustart)

    exact_reused = 0

    def checkpoint(self, pool: NDArray[np.float64]) -> None:
        self._pool = pool

    def sampled(self, u: NDArray[np.float64], ustart: NDArray[np.float64] | None) -> int:
        q, tis = self.learner.q, self.time_in_state
        return sampled_acceptance(self.mdp, q, self._pool, u, tis, ustart)

    def exact(self) -> float:
        if self.histories is None:
            return math.nan
        return exact_acceptance(self.mdp, self.learner.q, self._pool, self.time_in_state)

    def q_table(self) -> None:
        return None

    def extra(self) -> dict[str, Any]:
        """``RunRecord.extra``: readable keys, JSON values (None where not enumerated)."""
        mdp, hist, tis = self.mdp, self.histories, self.time_in_state
        s, ref = mdp.shape, mdp.reward_ref
        sign = "" if s.op == "F" else "-"
        shift = f"{'-' if ref >= 0 else '+'} {abs(ref):g}"
        counts = None if hist is None else [int(h.size) for h in hist]
        states = None
        if hist is not None and counts is not None:
            states = sum(counts[:-1]) if tis else int(unique(np.concatenate(hist[:-1])).size)
        return {
            "formula": s.text,
            "tau": s.tau,
            "episode_steps": mdp.steps,
            "beta": mdp.beta,
            "reward": f"{sign}exp({sign}beta*(rho {shift}))",
            "rho_range": [v + 0.0 if math.isfinite(v) else None for v in mdp.rho_range],
            "reward_scale_log": (-1.0 if s.op == "F" else 1.0) * mdp.beta * ref,
            "reward_clip": CLIP,
            "time_in_state": tis,
            "reachable_states": states,
            "reachable_histories": None if hist is None else int(unique(np.concatenate(hist)).size),
            "reachable_per_t": counts,
            "visited_states": len(self.learner.q),
            "exact": "forward propagation"
            if hist is not None
            else "not computed (too many states)",
            "setup_seconds": round(self.setup_seconds, 3),
        }
