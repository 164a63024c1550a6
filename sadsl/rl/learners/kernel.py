"""Tabular Q-learning on the product tables: ONE kernel, run by two engines.

:func:`train_kernel` is written once.  numba compiles it over numpy arrays
(:data:`compiled_kernel`, with the array helpers of :mod:`.rows`), and the reference
engine runs the very same bytecode over Python lists (:data:`reference_kernel`, whose
globals bind the helpers to ``list.count``, ``list.index`` and ``max``), so the two
engines cannot drift apart and give bit-identical Q tables.  The tables are flat (row ``r`` of Q is
``Q[r * A : r * A + A]``) because that indexing is fast in both worlds; with time in the
state, the row of ``(t, x)`` is ``r = x * horizon + t`` (state-major: the rows one state
visits over time lie together, which is measurably faster than time-major rows).

Per step the learner reads three uniforms (precomputed in blocks from a seeded
``numpy.random.Generator``):

* ``u0 < epsilon_t``: explore, action ``floor(u1 * A)``; otherwise act greedily, ties
  broken uniformly: the ``floor(u1 * n_ties)``-th maximising action (both at most A - 1
  and n_ties - 1: ``u1 * A`` rounds up to A for the largest uniform below 1);
* ``u2`` picks the outcome against the cumulative outcome probabilities.

With several start states one more uniform per episode picks the start.  The update does
not bootstrap from terminal or time-out transitions (SEMANTICS.md 5.3)::

    Q[x,a] += alpha_t * (r + gamma * max Q[x'] * [not ended] - Q[x,a])

with the shaped reward of :mod:`sadsl.rl.methods.base` inlined.  ``M[x]``, ``C[x]`` and
``F[x]`` cache ``max(Q[x])``, how many actions attain it and the first one that does, and
``T[x]`` (when ``T`` is as long as ``C``) the set of those actions as a bit mask; they are
kept exact with every write, so neither the target nor the greedy choice (nor the
evaluation's) reads a Q row unless the maximum drops.  The numba engine keeps the masks
(for at most :data:`~sadsl.rl.learners.rows.MASK_ACTIONS` actions): its Q rows are far
apart in memory.  The reference engine does not: for lists, keeping them costs more than
``list.index`` saves.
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

__all__ = ["compiled_kernel", "reference_kernel", "train_kernel"]


def train_kernel(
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
) -> tuple[int, int]:
    """Train ``n_episodes`` episodes; returns (steps taken, accepted episodes).

    ``rand[U * (e * horizon + t) + i]`` holds uniform i of step t of episode e (``U`` =
    ``n_uniforms``: 3, or 4 for Double Q-learning, whose fourth picks the table to update) and
    ``ustart[e]`` the start uniform (read only with several start states); ``step0`` is
    the global step count before the block (it drives the epsilon and alpha schedules).
    ``NS`` and ``CUM`` are indexed ``(x * A + a) * K + k``; the last cumulative entry of a
    row is 1.0, and so is the last of ``START_CUM``.  ``END[x']`` is 1 when entering
    ``x'`` accepts, 2 when it ends the episode otherwise (the environment's termination,
    or rejection when it terminates), else 0.  ``M``, ``C``, ``F``, ``T`` cache each row's
    maximum, how many actions attain it, the first that does and the mask of them all.

    Options (empty arrays where unused): Double Q-learning (van Hasselt 2010) keeps ``QA``
    and ``QB`` and acts on their sum ``Q`` (whose caches are kept as above); the table
    picked by the step's fourth uniform moves towards ``r + gamma * other[x', argmax own
    [x']]``.  ``lr_kind`` 0: alpha = ``lr_value``; 1: ``max(floor, 1/(t+1))`` over the
    global step t; 2: ``max(floor, n(x,a) ** -omega)`` over the visits ``VISITS`` of the
    pair (this one included).  ``eps_glie > 0``: epsilon = ``min(1, eps_glie / n(x))``
    over the visits ``SEEN`` of the row (GLIE, Singh et al. 2000), else the linear
    schedule; ``eps_first >= 0`` replaces epsilon at global step 0.  The inverse step size
    is ``max(floor, 1/(t + 1 + lr_offset))``.

    The authors' learner (SEMANTICS.md 5.6, 7.3): ``ties_first`` breaks greedy ties to the
    lowest action index (``numpy.argmax``) instead of at random; ``authors`` computes the
    update as their code does, ``Q += alpha (r + gamma (max Q[x'] - Q))`` with the reward
    ``[x' accepting] d_max + scale (P(x) - P(x'))``, bootstrapping on every step (their
    update ignores ``done``; time-less states only).  ``END[x'] == 3`` marks acceptance that
    does not end the episode (``acceptance = "every_step"``): every step into it pays d_max.
    """
    masks = len(T) == len(C)  # the tie masks are kept (else: scan the Q row)
    double = len(QA) > 0
    last_t = -1 if boot else horizon - 1  # a bootstrapped time-out: no step ends by time
    eps_slope = eps_end - eps_start
    single_start = len(STARTS) == 1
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
        pot_s = POT[s]
        ub = e * horizon * n_uniforms
        for t in range(horizon):
            qi = s * horizon + t if tis else s  # rows are stored state-major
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
            c = C[qi]  # (greedy_rank, written out: a call per step slows the reference)
            if rand[ub] < eps or (c == n_actions and not ties_first):
                a = int(rand[ub + 1] * n_actions)
                if a == n_actions:
                    a -= 1
            else:
                a = F[qi]
                if c > 1 and not ties_first:  # a partial tie: the j-th maximiser
                    j = int(rand[ub + 1] * c)
                    if j == c:
                        j -= 1
                    if masks:
                        a = nth_bit(T[qi], a, j)
                    else:
                        a = tied_action(Q, M[qi], a, qi * n_actions, j, n_actions)
            u2 = rand[ub + 2]
            own_a = double and rand[ub + 3] < 0.5  # Double Q: update QA (else QB)
            ub += n_uniforms
            k = (s * n_actions + a) * n_outcomes
            while u2 >= CUM[k]:
                k += 1
            s2 = NS[k]
            end = END[s2]
            if end == 3 and END[s] != 3:  # entering acceptance that goes on
                accepted += 1
            if authors:  # their reward and update, bootstrapping on every step
                qi2 = s2 * horizon + t + 1 if tis else s2
                pot2 = POT[s2]
                reward = scale * (pot_s - pot2)
                if end == 1 or end == 3:
                    reward = d_max + reward
                    if end == 1:
                        accepted += 1
                target = reward
                nxt = M[qi2]
                if end == 3:
                    end = 0  # acceptance goes on
            elif end == 3:  # acceptance goes on (needs a bootstrapped time-out)
                qi2 = s2 * horizon + t + 1 if tis else s2
                pot2 = POT[s2]
                target = d_max + scale * (pot_s - gamma * pot2) + gamma * M[qi2]
                end = 0
            elif end:
                if end == 1:
                    target = d_max + scale * (pot_s - gamma * acc_pot)
                    accepted += 1
                else:
                    target = scale * (pot_s - gamma * fail_pot)
            elif t == last_t:
                target = scale * (pot_s - gamma * fail_pot)
                end = 2
            else:
                qi2 = s2 * horizon + t + 1 if tis else s2
                pot2 = POT[s2]
                if double:  # the other table's value of this table's greedy action
                    lo2 = qi2 * n_actions
                    if own_a:
                        nxt = QB[lo2 + row_argmax(QA, lo2, n_actions)]
                    else:
                        nxt = QA[lo2 + row_argmax(QB, lo2, n_actions)]
                else:
                    nxt = M[qi2]
                target = scale * (pot_s - gamma * pot2) + gamma * nxt
            at = qi * n_actions + a
            if lr_kind == 0:
                lr = lr_value
            elif lr_kind == 1:
                lr = 1.0 / (step + 1 + lr_offset)
                if lr < lr_floor:
                    lr = lr_floor
            else:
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
            if end:
                break
            s = s2
            pot_s = pot2
    return step - step0, accepted


#: The kernel compiled by numba (over numpy arrays), or the plain function without numba.
compiled_kernel: Callable[..., tuple[int, int]] = njit(train_kernel)

#: The same bytecode over Python lists: the helpers are the lists' own C methods.
reference_kernel: Callable[..., tuple[int, int]] = reference(train_kernel, **LIST_HELPERS)
