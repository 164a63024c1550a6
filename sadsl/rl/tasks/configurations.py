"""The ``[configurations.NAME]`` tables of a task file: ``[train]`` with some keys changed."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from ...errors import Diagnostic
from .config import Methods, TrainConfig
from .located import Errors
from .train_table import NAME, configuration_keys, load_train, train_keys

__all__ = ["Refused", "load_configurations"]


class _Renamed(Errors):
    """The problems of a ``[configurations.NAME]`` table: those of its own keys, located
    in it (the keys it inherits from ``[train]`` were reported there)."""

    def __init__(self, errs: Errors, section: str, own: Mapping[str, Any]) -> None:
        self.errs, self.section, self.own = errs, section, own
        self.diags = errs.diags

    def add(
        self, code: str, section: str | None, key: str | None, msg: str, hint: str | None = None
    ) -> None:
        if key is None or key in self.own:
            self.errs.add(code, self.section, key, msg, hint)


#: name -> why the overrides cannot apply to that configuration (its diagnostics)
Refused = dict[str, tuple[Diagnostic, ...]]


def load_configurations(
    configs: Any,
    train_t: Mapping[str, Any],
    base: TrainConfig,
    errs: Errors,
    methods: Methods,
    overrides: Mapping[str, Any] | None = None,
) -> tuple[tuple[TrainConfig, ...], Refused]:
    """The ``[configurations.NAME]`` tables: each is ``[train]`` with its keys changed,
    validated as ``[train]`` is; the base configuration comes first.  ``overrides`` (the
    ``train.KEY`` values set from outside the file, ``--set``) apply on top of every
    configuration: the user's explicit value wins over the table's (and a new episode
    budget replaces the per-method ones unless those are overridden too).  A
    configuration that is valid as written but not with the overrides (``--set
    train.learner="double"`` against the authors' Q-learning) is *refused*, not an error of
    the file: it is left out, and choosing it raises its diagnostics
    (:meth:`~sadsl.rl.tasks.Task.configured`)."""
    refused: Refused = {}
    if configs is None:
        return (base,), refused
    if not isinstance(configs, dict):
        errs.add("T004", "configurations", None, "must be tables [configurations.NAME]")
        return (base,), refused
    all_keys, config_keys = train_keys(methods), configuration_keys(methods)
    forced = dict(overrides or {})
    if "episodes" in forced and "method_episodes" not in forced:
        forced["method_episodes"] = {}
    out = [base]
    for name, table in configs.items():
        section = f"configurations.{name}"
        if not NAME.fullmatch(name):
            errs.add(
                "T004",
                section,
                None,
                f"a configuration is named by at most 100 letters, digits, '_', '-', got {name!r}",
            )
            continue
        if name == base.name:
            errs.add(
                "T005",
                section,
                None,
                f"repeats the name of the [train] configuration {base.name!r}",
                'name the [train] table\'s configuration with configuration = "..."',
            )
            continue
        if not isinstance(table, dict):
            errs.add("T004", section, None, "must be a table of [train] keys")
            continue
        before = len(errs.diags)
        for key in table:
            if key not in config_keys:
                hint = (
                    "a configuration shares the seeds, the methods and the runs of [train]"
                    if key in all_keys
                    else "known keys: " + ", ".join(sorted(config_keys))
                )
                errs.add("T002", section, key, "unknown key" if key not in all_keys
                         else "cannot be set per configuration", hint)  # fmt: skip
        merged = {k: v for k, v in train_t.items() if k != "configuration"} | {
            k: v for k, v in table.items() if k in config_keys
        }
        as_written = dict(merged)
        merged |= {k: v for k, v in forced.items() if k in config_keys}
        own = {k: v for k, v in table.items() if k not in forced}
        probe = Errors(errs.where, tuple(errs.overridden.values()))
        cfg = load_train(merged, _Renamed(probe, section, own), methods)
        if probe.diags and merged != as_written:
            clean = Errors(errs.where)
            load_train(as_written, _Renamed(clean, section, table), methods)
            if not clean.diags:  # the overrides, not the file, make it invalid
                refused[name] = tuple(probe.diags)
                continue
        errs.diags.extend(probe.diags)
        if len(errs.diags) == before:
            out.append(dataclasses.replace(cfg, name=name))
    return tuple(out), refused
