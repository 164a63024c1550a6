"""The finite MDP as data: the one seam between environments and everything after them.

A :class:`FiniteMDP` is a frozen record of numpy arrays.  State ``s`` and action ``a``
have up to ``K`` outcomes: ``successors[s, a, k]`` with probability
``probabilities[s, a, k]`` (rows padded with probability-0 outcomes that point back at
``s``).  ``start`` is the start distribution, ``terminal`` marks states where the
environment ends the episode, and the **labelling** ``labels[s, i]`` gives state ``s``'s
value of the labelling variable ``label_names[i]``: the valuation ``v(s)`` a spec reads
(SEMANTICS.md 0.2).  The product, the rewards, both learning engines, exact evaluation,
p*, the tau-MDP, potential pictures and the Gymnasium wrappers consume only this record;
only the modules of :mod:`sadsl.rl.envs` know an environment's shape.

>>> import numpy as np
>>> m = finite_mdp(
...     successors=[[[1, 0]], [[1, 1]]],          # 2 states, 1 action, 2 outcomes
...     probabilities=[[[0.5, 0.5]], [[1.0, 0.0]]],
...     start=0, terminal=[False, True], labels={"x": [0, 1]})
>>> m.n_states, m.n_actions, m.n_outcomes, m.start_states.tolist()
(2, 1, 2, [0])
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...errors import Diagnostic, TaskError

__all__ = ["MAX_OUTCOMES", "FiniteMDP", "LabelKind", "MDPError", "StateRenderer", "finite_mdp"]

LabelKind = Literal["int", "real"]
MAX_OUTCOMES = 64  # outcomes per (state, action) at most (a padded table is S x A x K)
_TOLERANCE = 1e-9  # |sum of an outcome row - 1| allowed


class MDPError(TaskError):
    """A finite MDP's tables are malformed (shapes, indices, probabilities, labels)."""


class StateRenderer(Protocol):
    """Draws a state of an environment (a picklable object, e.g. the environment's maker)."""

    def ansi(self, state: int) -> str:
        """A text picture of ``state``."""


@dataclass(frozen=True, eq=False)
class FiniteMDP:
    """A finite MDP with a labelling (see the module docstring).  Build it with
    :func:`finite_mdp`, which validates every table; the arrays are read-only."""

    successors: NDArray[np.int64] = field(repr=False)
    probabilities: NDArray[np.float64] = field(repr=False)
    start: NDArray[np.float64] = field(repr=False)
    terminal: NDArray[np.bool_] = field(repr=False)
    labels: NDArray[np.float64] = field(repr=False)
    label_names: tuple[str, ...]
    label_kinds: tuple[LabelKind, ...]
    action_names: tuple[str, ...]
    name: str = "mdp"
    renderer: StateRenderer | None = field(default=None, repr=False)

    @property
    def n_states(self) -> int:
        return int(self.successors.shape[0])

    @property
    def n_actions(self) -> int:
        return int(self.successors.shape[1])

    @property
    def n_outcomes(self) -> int:
        return int(self.successors.shape[2])

    @cached_property
    def start_states(self) -> NDArray[np.int64]:
        """The support of the start distribution, in state order."""
        return np.flatnonzero(self.start > 0).astype(np.int64)

    @cached_property
    def cumulative(self) -> NDArray[np.float64]:
        """``[s, a, k]`` cumulative outcome probabilities, 1.0 from the last possible outcome
        on, so that inverse-CDF sampling (``u < cum[k]``) never picks a padded outcome."""
        cum = np.cumsum(self.probabilities, axis=2)
        possible = self.probabilities > 0
        last = self.n_outcomes - 1 - np.argmax(possible[:, :, ::-1], axis=2)
        k = np.arange(self.n_outcomes)
        cum[k[None, None, :] >= last[:, :, None]] = 1.0
        cum.flags.writeable = False
        return cum

    @cached_property
    def reachable(self) -> NDArray[np.bool_]:
        """States reachable from the start support (terminal states are not left)."""
        seen = np.zeros(self.n_states, dtype=bool)
        frontier = self.start_states
        seen[frontier] = True
        moves = self.probabilities > 0
        while frontier.size:
            live = frontier[~self.terminal[frontier]]
            nxt = self.successors[live][moves[live]]
            nxt = np.unique(nxt[~seen[nxt]])
            seen[nxt] = True
            frontier = nxt
        return seen

    def label(self, name: str) -> NDArray[np.float64]:
        """The column of one labelling variable."""
        return self.labels[:, self.label_names.index(name)]

    def valuation(self, state: int) -> dict[str, int | float]:
        """``v(s)``: the labelling of one state, ints for int labels."""
        row = self.labels[int(state)]
        return {
            n: (int(v) if k == "int" else float(v))
            for n, k, v in zip(self.label_names, self.label_kinds, row, strict=True)
        }


def _problem(problems: list[Diagnostic], message: str, hint: str | None = None) -> None:
    problems.append(Diagnostic("error", "T016", message, None, hint))


def finite_mdp(
    *,
    successors: ArrayLike,
    probabilities: ArrayLike,
    start: int | ArrayLike,
    labels: Mapping[str, ArrayLike],
    terminal: ArrayLike | None = None,
    action_names: Sequence[str] | None = None,
    name: str = "mdp",
    renderer: StateRenderer | None = None,
) -> FiniteMDP:
    """Validate and freeze a finite MDP.

    * ``successors[s][a][k]`` and ``probabilities[s][a][k]``: ``S x A x K`` (pad short rows
      with probability 0); every row sums to 1 (within 1e-9), entries finite and >= 0.
    * ``start``: a state index, or a distribution over the ``S`` states.
    * ``labels``: ``{variable: [value of state 0, ...]}``, finite numbers; a variable whose
      values are all integers is an ``int`` label.
    * ``terminal``: states where the environment ends the episode (default: none).
    * ``action_names``: default ``"0", "1", ...``.
    * ``renderer``: draws states (``ansi(state) -> str``) for Gymnasium's ``render``.

    Raises :class:`MDPError` (code T016) listing every problem.
    """
    problems: list[Diagnostic] = []
    succ = _array(successors, np.int64, "successors", problems)
    prob = _array(probabilities, np.float64, "probabilities", problems)
    if succ is None or prob is None:
        raise MDPError(problems)
    if succ.ndim != 3 or prob.shape != succ.shape or 0 in succ.shape:
        _problem(
            problems,
            f"successors {list(succ.shape)} and probabilities {list(prob.shape)} must both "
            "be non-empty S x A x K tables",
            "index them [state][action][outcome]; pad short rows with probability 0",
        )
        raise MDPError(problems)
    n, n_actions, k = succ.shape
    if k > MAX_OUTCOMES:
        _problem(problems, f"{k} outcomes per (state, action); at most {MAX_OUTCOMES}")
    if ((succ < 0) | (succ >= n)).any():
        s, a, o = (int(i) for i in np.argwhere((succ < 0) | (succ >= n))[0])
        _problem(
            problems,
            f"successors[{s}][{a}][{o}] = {succ[s, a, o]} is not a state (0..{n - 1})",
        )
    if not np.isfinite(prob).all() or (prob < 0).any():
        s, a, o = (int(i) for i in np.argwhere(~np.isfinite(prob) | (prob < 0))[0])
        _problem(
            problems,
            f"probabilities[{s}][{a}][{o}] = {prob[s, a, o]} is not a probability",
        )
    else:
        sums = prob.sum(axis=2)
        bad = np.abs(sums - 1.0) > _TOLERANCE
        if bad.any():
            s, a = (int(i) for i in np.argwhere(bad)[0])
            _problem(
                problems,
                f"the outcome probabilities of state {s}, action {a} sum to "
                f"{float(sums[s, a])!r}, not 1 ({int(bad.sum())} such rows)",
            )
    start_dist = _start(start, n, problems)
    term = np.zeros(n, dtype=bool)
    if terminal is not None:
        t = np.asarray(terminal)
        if t.shape != (n,) or t.dtype.kind not in "bui":
            _problem(problems, f"terminal must be {n} booleans, got shape {list(t.shape)}")
        else:
            term = t.astype(bool)
    names, kinds, table = _labels(labels, n, problems)
    actions = tuple(str(a) for a in action_names) if action_names is not None else None
    if actions is None:
        actions = tuple(str(a) for a in range(n_actions))
    elif len(actions) != n_actions or len(set(actions)) != n_actions:
        _problem(problems, f"action_names must be {n_actions} distinct names, got {actions}")
    if problems:
        raise MDPError(problems)
    arrays = (succ, prob, start_dist, term, table)
    for arr in arrays:
        arr.flags.writeable = False
    return FiniteMDP(succ, prob, start_dist, term, table, names, kinds, actions, name, renderer)


def _array(
    value: ArrayLike, dtype: type[Any], what: str, problems: list[Diagnostic]
) -> NDArray[Any] | None:
    try:
        raw = np.asarray(value)
    except (ValueError, TypeError) as exc:  # ragged nested lists
        _problem(problems, f"{what} is not a rectangular table: {exc}")
        return None
    if raw.dtype.kind not in "biuf":
        _problem(problems, f"{what} must hold numbers, got {raw.dtype}")
        return None
    integral = raw.dtype.kind != "f" or (np.isfinite(raw).all() and (raw == np.round(raw)).all())
    if dtype is np.int64 and not integral:
        _problem(problems, f"{what} must hold integers (state indices)")
        return None
    return np.ascontiguousarray(raw, dtype=dtype)


def _start(start: int | ArrayLike, n: int, problems: list[Diagnostic]) -> NDArray[np.float64]:
    dist = np.zeros(n)
    if isinstance(start, int | np.integer) and not isinstance(start, bool):
        if not 0 <= int(start) < n:
            _problem(problems, f"start state {start} is not a state (0..{n - 1})")
        else:
            dist[int(start)] = 1.0
        return dist
    raw = np.asarray(start, dtype=np.float64) if not isinstance(start, bool) else None
    if raw is None or raw.shape != (n,):
        _problem(problems, f"start must be a state index or a distribution over {n} states")
    elif not np.isfinite(raw).all() or (raw < 0).any() or abs(raw.sum() - 1.0) > _TOLERANCE:
        _problem(problems, "the start distribution must be finite, >= 0 and sum to 1")
    else:
        dist = raw.copy()
    return dist


def _labels(
    labels: object, n: int, problems: list[Diagnostic]
) -> tuple[tuple[str, ...], tuple[LabelKind, ...], NDArray[np.float64]]:
    if not isinstance(labels, Mapping):
        _problem(problems, "labels must be a mapping {variable name: values per state}")
        return (), (), np.zeros((n, 0))
    names, kinds, cols = [], [], []
    for key, values in labels.items():
        if not isinstance(key, str) or not key.isidentifier():
            _problem(problems, f"label name {key!r} is not an identifier")
            continue
        col = np.asarray(values, dtype=np.float64) if np.ndim(values) == 1 else None
        if col is None or col.shape != (n,):
            _problem(problems, f"label {key!r} needs one value per state ({n})")
            continue
        if not np.isfinite(col).all():
            _problem(problems, f"label {key!r} has a value that is not a finite number")
            continue
        integral = bool((col == np.round(col)).all() and np.abs(col).max(initial=0) < 2**53)
        names.append(key)
        kinds.append("int" if integral else "real")
        cols.append(col)
    table = np.stack(cols, axis=1) if cols else np.zeros((n, 0))
    return tuple(names), tuple(kinds), np.ascontiguousarray(table)  # type: ignore[arg-type]
