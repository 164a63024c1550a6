"""Counterfactual updates over automaton locations (CRM): one kernel, two engines.

Toro Icarte, Klassen, Valenzano and McIlraith, "Reward Machines: Exploiting Reward Function
Structure in Reinforcement Learning", JAIR 73 (2022), section 4.2 ("counterfactual reasoning
for reward machines", CRM): the automaton is known to the learner, so one real environment
step ``(s, a, s')`` is an experience of *every* location.  The guard is read on the next state
(SEMANTICS.md D6.1): from ``(s, q~)`` the step leads to ``(s', delta(q~, v(s')))`` whatever the
location the agent is really in, and the method's reward of that product transition is known.

:func:`train_cf_kernel` acts exactly as :func:`sadsl.rl.learners.kernel.train_kernel` does
(the same uniforms, the same epsilon and step-size schedules, the same choice of action and
outcome), then, instead of one update, updates the rows ``(s, q~)`` (with time in the state
``(t, s, q~)``, the same ``t``) of every location ``q~`` in increasing order (the real one
among them, so the real update is one of them), but the sinks whose entering ends the episode
(``SKIP[q] = 1``: the accepting sink when acceptance is terminal, the rejecting sink with
``terminate_on_reject``): their rows are never read.  A sink the run goes on in (the
rejecting sink without ``terminate_on_reject``, acceptance with ``acceptance =
"every_step"``) is a location like the others: the locations that enter it bootstrap on its
rows, which must be learned for the fixed point to be the product's Bellman optimum.
Each location's update follows the configuration's own rules (SEMANTICS.md 5.3, 5.6): its
end code ``END[x~']`` (a location that accepts on this step
terminates its counterfactual experience, as does the environment's termination), the time-out
(terminal, or bootstrapped), the authors' update and reward, Double Q-learning, the step size
(the ``visits`` schedule counts each pair's own updates).  Only the real location moves the
episode on and counts acceptance.

The loop reads ``DELTA[q * n_env + s_env] = delta(q, v(s_env))`` (the product index is
``q * n_env + s``, SEMANTICS.md 6) and ``SKIP[q]``.  The update, the row caches ``M``,
``C``, ``F``, ``T`` and both engines are those of ``kernel.py``; the two engines stay
bit-identical because they run this same bytecode (``jit.reference``).
Counterfactual updates do not change what Q-learning converges to, only how fast: every
experience is one the product MDP could produce from that state (tests/test_invariance.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from .jit import njit, reference
from .rows import (
    LIST_HELPERS,
    nth_bit,
    row_argmax,
    row_count,
    row_index,
    row_max,
    tie_mask,
    tied_action,
)

__all__ = ["compiled_cf_kernel", "reference_cf_kernel", "train_cf_kernel"]


def train_cf_kernel(
    Q: Any,
    M: Any,
    C: Any,
    F: Any,
    T: Any,
    QA: Any,
    QB: Any,
    VISITS: Any,
    SEEN: Any,
    NS: Any,
    CUM: Any,
    END: Any,
    POT: Any,
    STARTS: Any,
    START_CUM: Any,
    rand: Any,
    ustart: Any,
    n_episodes: int,
    acc_pot: float,
    fail_pot: float,
    d_max: float,
    scale: float,
    gamma: float,
    boot: bool,
    tis: bool,
    n_states: int,
    horizon: int,
    n_actions: int,
    n_outcomes: int,
    eps_start: float,
    eps_end: float,
    eps_steps: float,
    eps_glie: float,
    lr_kind: int,
    lr_value: float,
    lr_floor: float,
    lr_omega: float,
    n_uniforms: int,
    ties_first: bool,
    authors: bool,
    eps_first: float,
    lr_offset: int,
    step0: int,
    DELTA: Any,
    SKIP: Any,
    n_env: int,
) -> tuple[int, int]:
    """``train_kernel``'s arguments, then ``DELTA``, ``SKIP`` and ``n_env`` (module
    docstring); returns (real steps taken, accepted episodes).  A step ends the episode by
    the real location's end code (or the time-out); each location's own end code decides
    whether its target bootstraps."""
    masks = len(T) == len(C)
    double = len(QA) > 0
    last_t = -1 if boot else horizon - 1
    eps_slope = eps_end - eps_start
    single_start = len(STARTS) == 1
    n_loc = n_states // n_env
    step = step0
    accepted = 0
    for e in range(n_episodes):
        if single_start:
            s = STARTS[0]
        else:
            us = ustart[e]
            j = 0
            while us >= START_CUM[j]:
                j += 1
            s = STARTS[j]
        ub = e * horizon * n_uniforms
        for t in range(horizon):
            qi = s * horizon + t if tis else s
            if eps_glie > 0.0:
                n_seen = SEEN[qi] + 1
                SEEN[qi] = n_seen
                eps = eps_glie / n_seen
            elif step >= eps_steps:
                eps = eps_end
            else:
                eps = eps_start + eps_slope * step / eps_steps
            if step == 0 and eps_first >= 0.0:
                eps = eps_first
            c = C[qi]
            if rand[ub] < eps or (c == n_actions and not ties_first):
                a = int(rand[ub + 1] * n_actions)
                if a == n_actions:
                    a -= 1
            else:
                a = F[qi]
                if c > 1 and not ties_first:
                    j = int(rand[ub + 1] * c)
                    if j == c:
                        j -= 1
                    if masks:
                        a = nth_bit(T[qi], a, j)
                    else:
                        a = tied_action(Q, M[qi], a, qi * n_actions, j, n_actions)
            u2 = rand[ub + 2]
            own_a = double and rand[ub + 3] < 0.5
            ub += n_uniforms
            k = (s * n_actions + a) * n_outcomes
            while u2 >= CUM[k]:
                k += 1
            s2 = NS[k]
            real_end = END[s2]
            if real_end == 1 or (real_end == 3 and END[s] != 3):
                accepted += 1
            if real_end == 3:  # acceptance goes on
                real_end = 0
            elif real_end == 0 and t == last_t and not authors:
                real_end = 2  # the time-out (the authors' update bootstraps there)
            q_real = s // n_env
            s_env = s - q_real * n_env
            s2_env = s2 - (s2 // n_env) * n_env
            if lr_kind == 0:
                lr = lr_value
            elif lr_kind == 1:
                lr = 1.0 / (step + 1 + lr_offset)
                if lr < lr_floor:
                    lr = lr_floor
            else:
                lr = 0.0  # per pair, below
            for ql in range(n_loc):
                if SKIP[ql] and ql != q_real:
                    continue
                x = ql * n_env + s_env
                x2 = DELTA[ql * n_env + s2_env] * n_env + s2_env
                pot_s = POT[x]
                qi = x * horizon + t if tis else x
                end = END[x2]
                if authors:
                    qi2 = x2 * horizon + t + 1 if tis else x2
                    reward = scale * (pot_s - POT[x2])
                    if end == 1 or end == 3:
                        reward = d_max + reward
                    target = reward
                    nxt = M[qi2]
                elif end == 3:
                    qi2 = x2 * horizon + t + 1 if tis else x2
                    target = d_max + scale * (pot_s - gamma * POT[x2]) + gamma * M[qi2]
                elif end:
                    if end == 1:
                        target = d_max + scale * (pot_s - gamma * acc_pot)
                    else:
                        target = scale * (pot_s - gamma * fail_pot)
                elif t == last_t:
                    target = scale * (pot_s - gamma * fail_pot)
                else:
                    qi2 = x2 * horizon + t + 1 if tis else x2
                    if double:
                        lo2 = qi2 * n_actions
                        if own_a:
                            nxt = QB[lo2 + row_argmax(QA, lo2, n_actions)]
                        else:
                            nxt = QA[lo2 + row_argmax(QB, lo2, n_actions)]
                    else:
                        nxt = M[qi2]
                    target = scale * (pot_s - gamma * POT[x2]) + gamma * nxt
                at = qi * n_actions + a
                if lr_kind == 2:
                    n_visits = VISITS[at] + 1
                    VISITS[at] = n_visits
                    lr = n_visits**-lr_omega
                    if lr < lr_floor:
                        lr = lr_floor
                old = Q[at]
                if double:
                    if own_a:
                        QA[at] += lr * (target - QA[at])
                    else:
                        QB[at] += lr * (target - QB[at])
                    new = QA[at] + QB[at]
                elif authors:
                    new = old + lr * (target + gamma * (nxt - old))
                else:
                    new = old + lr * (target - old)
                Q[at] = new
                m = M[qi]
                c = C[qi]
                if new > m:
                    M[qi] = new
                    C[qi] = 1
                    F[qi] = a
                    if masks:
                        T[qi] = 1 << a
                elif old == m:
                    if new < m:
                        if c > 1:
                            C[qi] = c - 1
                            if masks:
                                bits = T[qi] ^ (1 << a)
                                T[qi] = bits
                                if F[qi] == a:
                                    F[qi] = nth_bit(bits, 0, 0)
                            elif F[qi] == a:
                                lo = qi * n_actions
                                F[qi] = row_index(Q, m, at + 1, lo + n_actions) - lo
                        else:
                            lo = qi * n_actions
                            row = Q[lo : lo + n_actions]
                            m = row_max(row)
                            M[qi] = m
                            C[qi] = row_count(row, m)
                            F[qi] = row_index(row, m, 0, n_actions)
                            if masks:
                                T[qi] = tie_mask(Q, m, lo, n_actions)
                elif new == m:
                    C[qi] = c + 1
                    if a < F[qi]:
                        F[qi] = a
                    if masks:
                        T[qi] |= 1 << a
            step += 1
            if real_end:
                break
            s = s2
    return step - step0, accepted


#: The counterfactual kernel compiled by numba (over numpy arrays).
compiled_cf_kernel: Callable[..., tuple[int, int]] = njit(train_cf_kernel)

#: The same bytecode over Python lists.
reference_cf_kernel: Callable[..., tuple[int, int]] = reference(train_cf_kernel, **LIST_HELPERS)
