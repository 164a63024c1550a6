"""The product of a finite MDP and a compiled automaton, as flat tables (SEMANTICS.md 6).

A product state ``(s, q)`` is the index ``q * n_env_states + s``.  The guard is read on
the *next* state (D6.1) and the first observation at reset (D6.2), so an episode starts
in ``(s0, delta(q_init, v(s0)))`` for each start state ``s0`` of the MDP, with its start
probability.  An episode ends when the automaton accepts (D6.3), when the MDP enters one
of its terminal states (the automaton reads that state's label first: accepted if it
accepts there, otherwise a failure), or at the horizon.  Everything the learners and the
solvers need is precomputed here once: ``delta[q, s]``, ``phi[q, s]`` = Phi(s, q), and
``next_state[x, a, k]`` with ``cumulative[x, a, k]`` over product states ``x``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from ..compile import CompiledSpec
from ..errors import Diagnostic, TaskError
from .envs.mdp import FiniteMDP
from .tasks.task import Task

__all__ = [
    "MAX_PRODUCT_CELLS",
    "Product",
    "authors_potential_on_states",
    "build_product",
    "spec_on_states",
]

MAX_PRODUCT_CELLS = 200_000_000  # product states x actions x outcomes in the tables at most


@dataclass(frozen=True, eq=False)
class Product:
    """Product tables; ``n_states = n_locations * n_env_states``."""

    compiled: CompiledSpec = field(repr=False)
    mdp: FiniteMDP = field(repr=False)
    horizon: int
    delta: NDArray[np.int64] = field(repr=False)  # [q, s] -> q' (the location after reading s)
    phi: NDArray[np.float64] = field(repr=False)  # [q, s] -> Phi(s, q)
    starts: NDArray[np.int64] = field(repr=False)  # product start states
    start_probs: NDArray[np.float64] = field(repr=False)

    @property
    def n_env_states(self) -> int:
        return self.mdp.n_states

    @property
    def n_locations(self) -> int:
        return self.compiled.n_locations

    @property
    def n_states(self) -> int:
        return self.n_locations * self.n_env_states

    @property
    def n_actions(self) -> int:
        return self.mdp.n_actions

    @property
    def n_outcomes(self) -> int:
        return self.mdp.n_outcomes

    @property
    def accepting(self) -> int:
        return self.compiled.accepting

    @property
    def rejecting(self) -> int | None:
        return self.compiled.rejecting

    def state(self, env_state: int, location: int) -> int:
        """The product index of ``(s, q)``."""
        return location * self.n_env_states + env_state

    def split(self, state: int) -> tuple[int, int]:
        """``(s, q)`` of a product index."""
        q, s = divmod(int(state), self.n_env_states)
        return s, q

    @cached_property
    def longest_undecided(self) -> int | None:
        """The most locations a run can visit before the automaton decides it (enters the
        accepting or the rejecting sink), over every sequence of MDP states; None when a
        run can stay undecided for ever (a cycle of live locations).  When it is at most
        the horizon, no run ever times out undecided, so the time index adds nothing to
        the state: what ``time_in_state = "auto"`` checks."""
        live = [q not in (self.accepting, self.rejecting) for q in range(self.n_locations)]
        succ = [sorted({int(x) for x in self.delta[q] if live[int(x)]}) for q in range(len(live))]
        depth: dict[int, int] = {}
        roots = [int(self.delta[self.compiled.initial, s]) for s in self.mdp.start_states]
        for root in sorted(set(roots)):
            if not live[root] or root in depth:
                continue
            stack: list[tuple[int, int]] = [(root, 0)]
            on_path = {root}
            while stack:  # iterative depth-first search; depth = locations on the longest path
                q, i = stack.pop()
                if i < len(succ[q]):
                    stack.append((q, i + 1))
                    nxt = succ[q][i]
                    if nxt in on_path:
                        return None
                    if nxt not in depth:
                        on_path.add(nxt)
                        stack.append((nxt, 0))
                    continue
                on_path.discard(q)
                depth[q] = 1 + max((depth[x] for x in succ[q]), default=0)
        return max((depth.get(q, 0) for q in roots), default=0)

    def time_in_state(self, setting: bool | str) -> bool:
        """Resolve a task's ``time_in_state`` (``"auto"``: time only where a run can still
        be undecided after the horizon, see :attr:`longest_undecided`)."""
        if setting == "auto":
            longest = self.longest_undecided
            return longest is None or longest > self.horizon
        return bool(setting)

    def _per_location(self, env_mask: NDArray[np.bool_]) -> NDArray[np.bool_]:
        return np.tile(env_mask, self.n_locations)

    @cached_property
    def is_accepting(self) -> NDArray[np.bool_]:
        """Per product state: the location is the accepting sink."""
        mask = np.zeros(self.n_states, dtype=bool)
        a, n = self.accepting, self.n_env_states
        mask[a * n : (a + 1) * n] = True
        return mask

    @cached_property
    def is_rejecting(self) -> NDArray[np.bool_]:
        """Per product state: the location is the rejecting sink."""
        mask = np.zeros(self.n_states, dtype=bool)
        r, n = self.rejecting, self.n_env_states
        if r is not None:
            mask[r * n : (r + 1) * n] = True
        return mask

    @cached_property
    def env_terminal(self) -> NDArray[np.bool_]:
        """Per product state: the MDP state is terminal (the episode ends on entering it)."""
        return self._per_location(self.mdp.terminal)

    def fails(self, terminate_on_reject: bool) -> NDArray[np.bool_]:
        """Product states whose entering ends the episode without acceptance."""
        out = self.env_terminal & ~self.is_accepting
        if terminate_on_reject:
            out = out | self.is_rejecting
        return out

    @cached_property
    def next_state(self) -> NDArray[np.int64]:
        """``next_state[x, a, k]``: the product state after action a with outcome k."""
        succ = self.mdp.successors  # [s, a, k]
        n = self.n_env_states
        q = np.repeat(np.arange(self.n_locations), n)  # [x]
        cells2 = np.tile(succ, (self.n_locations, 1, 1))  # [x, a, k]
        q2 = self.delta[q[:, None, None], cells2]
        out: NDArray[np.int64] = q2 * n + cells2
        return out

    @cached_property
    def cumulative(self) -> NDArray[np.float64]:
        """``[x, a, k]``: cumulative outcome probabilities (see FiniteMDP.cumulative)."""
        return np.tile(self.mdp.cumulative, (self.n_locations, 1, 1))

    @cached_property
    def probabilities(self) -> NDArray[np.float64]:
        """``[x, a, k]``: outcome probabilities over product states."""
        return np.tile(self.mdp.probabilities, (self.n_locations, 1, 1))

    @cached_property
    def potential(self) -> NDArray[np.float64]:
        """Phi over product states (``[q * n_env_states + s]``)."""
        return np.ascontiguousarray(self.phi.reshape(-1))


def spec_on_states(
    compiled: CompiledSpec, mdp: FiniteMDP
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """``delta[q, s]`` and ``Phi(s, q)`` on every MDP state's valuation.

    The dense tables are indexed when the spec has them; otherwise every distinct
    valuation is evaluated exactly from the guards (real variables, huge domains).
    """
    variables = compiled.space.variables
    values = mdp.labels[:, [mdp.label_names.index(v.name) for v in variables]]
    if compiled.next_table is not None and compiled.potential is not None:
        index = tuple((values[:, i] - int(v.lo)).astype(np.int64) for i, v in enumerate(variables))
        at: tuple[slice | NDArray[np.int64], ...] = (slice(None), *index)
        return compiled.next_table[at].astype(np.int64), np.array(compiled.potential[at])
    points, inverse = np.unique(values, axis=0, return_inverse=True)
    n_loc = compiled.n_locations
    delta = np.empty((n_loc, len(points)), dtype=np.int64)
    phi = np.empty((n_loc, len(points)))
    for j, row in enumerate(points.tolist()):
        point = {
            v.name: int(x) if v.kind == "int" else Fraction(x)
            for v, x in zip(variables, row, strict=True)
        }
        for q in range(n_loc):
            delta[q, j] = compiled.step(q, point)
            phi[q, j] = compiled.potential_at(q, point)
    inverse = inverse.reshape(-1)
    return delta[:, inverse], phi[:, inverse]


def authors_potential_on_states(
    compiled: CompiledSpec, mdp: FiniteMDP, cap: float
) -> NDArray[np.float64]:
    """The authors' potential (:func:`sadsl.compile.potential.authors_potentials`) over
    product states ``[q * n_env_states + s]``, with ``cap`` (their d_max) where theirs
    has it."""
    from ..compile.potential import authors_potentials

    variables = compiled.space.variables
    values = mdp.labels[:, [mdp.label_names.index(v.name) for v in variables]]
    points, inverse = np.unique(values, axis=0, return_inverse=True)
    as_points = [
        tuple(
            int(x) if v.kind == "int" else Fraction(x) for v, x in zip(variables, row, strict=True)
        )
        for row in points.tolist()
    ]
    table = authors_potentials(
        compiled.automaton,
        compiled.eta.tolist(),
        compiled.phi_sym.tolist(),
        as_points,
        compiled.metric,
        float(cap),
    )
    return np.ascontiguousarray(table[:, inverse.reshape(-1)].reshape(-1))


def build_product(task: Task, compiled: CompiledSpec | None = None) -> Product:
    """The product tables of a task (with the task's compiled spec unless one is given)."""
    compiled = compiled if compiled is not None else task.compiled
    mdp = task.mdp
    cells = compiled.n_locations * mdp.n_states * mdp.n_actions * mdp.n_outcomes
    if cells > MAX_PRODUCT_CELLS:
        raise TaskError.single(
            "T019",
            f"task {task.name}: the product tables would have {cells:,} entries "
            f"({compiled.n_locations:,} locations x {mdp.n_states:,} states x "
            f"{mdp.n_actions} actions x {mdp.n_outcomes} outcomes, about "
            f"{cells * 16 / 2**30:.1f} GiB); the limit is {MAX_PRODUCT_CELLS:,}",
            None,
            "shrink the environment or the automaton (shorter formula windows)",
        )
    delta, phi = spec_on_states(compiled, mdp)
    s0 = mdp.start_states
    q0 = delta[compiled.initial, s0]
    if (q0 == compiled.accepting).any():
        where = str(task.path) if task.path else task.name
        bad = s0[q0 == compiled.accepting]
        shown = "; ".join(_valuation(mdp, int(s)) for s in bad[:3]) + (
            "; ..." if len(bad) > 3 else ""
        )
        who = "the start" if len(s0) == 1 else f"{len(bad)} of the {len(s0)} start states"
        raise TaskError(
            [
                Diagnostic(
                    "error",
                    "T011",
                    f"{where}: {who} ({shown}) already satisfies the task: every such "
                    "episode would be accepted at reset with return 0",
                    None,
                    "move the start out of the goal (SEMANTICS.md P24)",
                )
            ]
        )
    starts = (q0 * mdp.n_states + s0).astype(np.int64)
    return Product(compiled, mdp, task.horizon, delta, phi, starts, mdp.start[s0].copy())


def _valuation(mdp: FiniteMDP, state: int) -> str:
    return ", ".join(f"{k} = {v}" for k, v in mdp.valuation(state).items())
