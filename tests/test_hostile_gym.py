"""The hostile-input corpus for the Gymnasium surface (issue 28): constructor, step, reset.

The constructor's bools and numbers go through the task files' validation layer
(sadsl/support/values.py): the same value gets the same verdict wherever it comes from.
"""

from __future__ import annotations

import dataclasses
import shutil
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import sadsl
from sadsl.errors import SadslError, TaskError
from sadsl.experiments.run import train

gym = pytest.importorskip("gymnasium")
from paths import ROOT  # noqa: E402

import sadsl.gym  # noqa: E402  (registers the ids)

SPECS = ROOT / "specs"
REACH = "sadsl/Reach-v0"


def code_of(fn: Any) -> str:
    with pytest.raises(SadslError) as info:
        fn()
    return info.value.diagnostics[0].code


def vec(n: int = 3, **kw: Any) -> Any:
    return gym.make_vec(
        REACH, num_envs=n, vectorization_mode="vector_entry_point", gamma=0.99, **kw
    )


@pytest.mark.parametrize("key", ["flatten", "terminate_on_reject"])
@pytest.mark.parametrize("value", ["no", "yes", "false", 0, 1, None, 1.0])
def test_bool_keywords_are_bools(key: str, value: object) -> None:
    """``"no"`` was read as ``bool("no") == True``."""
    assert code_of(lambda: gym.make(REACH, gamma=0.99, **{key: value})) == "G021"
    assert code_of(lambda: vec(**{key: value})) == "G021"


@pytest.mark.parametrize("key", ["flatten", "terminate_on_reject"])
def test_numpy_bools_are_bools(key: str) -> None:
    env = gym.make(REACH, gamma=0.99, **{key: np.True_})
    assert env.get_wrapper_attr(key) is True
    env.close()


@pytest.mark.parametrize("task", [5, None, 1.5, ["reach"], b"reach"])
def test_task_must_be_a_name_or_a_path(task: object) -> None:
    assert code_of(lambda: gym.make(REACH, gamma=0.99, task=task)) == "G020"


def test_an_unknown_task_name_is_coded() -> None:
    assert code_of(lambda: gym.make(REACH, gamma=0.99, task="nosuchtask")) == "T001"


def _task_copy(tmp_path: Path) -> Path:
    for name in ("reach.toml", "reach.sa"):
        shutil.copy(SPECS / name, tmp_path / name)
    return tmp_path / "reach.toml"


def test_an_edited_task_is_loaded_again(tmp_path: Path) -> None:
    """gym.make(task=PATH) cached by path: an edited spec was not seen."""
    task = _task_copy(tmp_path)
    first = gym.make(REACH, gamma=0.99, task=str(task)).unwrapped
    spec = tmp_path / "reach.sa"
    spec.write_text(spec.read_text() + "\n# edited\n")
    second = gym.make(REACH, gamma=0.99, task=str(task)).unwrapped
    assert second.task is not first.task
    third = gym.make(REACH, gamma=0.99, task=str(task)).unwrapped
    assert third.task is second.task  # unchanged: the cache still serves it
    text = task.read_text().replace("horizon = ", "horizon = 1", 1)
    task.write_text(text)
    fourth = gym.make(REACH, gamma=0.99, task=str(task)).unwrapped
    assert fourth.task.horizon != third.task.horizon


def test_slip_true_is_refused_even_after_slip_one() -> None:
    """The cache key (path, True) equalled (path, 1.0)."""
    gym.make(REACH, gamma=0.99, slip=1.0).close()
    assert code_of(lambda: gym.make(REACH, gamma=0.99, slip=True)) == "T004"


@pytest.mark.parametrize(
    ("actions", "message"),
    [
        ([0, 1], "got shape (2,)"),
        ([[0, 1, 2]], "got shape (1, 3)"),
        (None, "got None"),
        ([0.5, 1, 2], "got an array of float64"),
        ([True, False, True], "got an array of bool"),
        (["a", "b", "c"], "got an array of <U1"),
    ],
)
def test_vector_actions(actions: object, message: str) -> None:
    env = vec()
    env.reset(seed=0)
    with pytest.raises(SadslError) as info:
        env.step(actions)
    d = info.value.diagnostics[0]
    assert (d.code, message in d.message) == ("G019", True), d.message


@pytest.mark.parametrize("action", [2.5, 1.0, -1, 99, None, "0"])
def test_single_actions(action: object) -> None:
    env = gym.make(REACH, gamma=0.99)
    env.reset(seed=0)
    assert code_of(lambda: env.step(action)) in ("G019",)


def test_step_after_close() -> None:
    env = gym.make(REACH, gamma=0.99)
    env.reset(seed=0)
    env.close()
    assert code_of(lambda: env.step(0)) == "G022"
    assert code_of(lambda: env.reset()) == "G022"
    v = vec()
    v.reset(seed=0)
    v.close()
    assert code_of(lambda: v.step([0, 0, 0])) == "G022"
    assert code_of(lambda: v.reset()) == "G022"


def test_reset_options_are_refused_by_both_envs() -> None:
    env = gym.make(REACH, gamma=0.99)
    assert code_of(lambda: env.reset(options={"start": 3})) == "G019"
    env.reset(options={})  # nothing asked: nothing refused
    assert code_of(lambda: vec().reset(options={"start": 3})) == "G019"


def test_a_huge_vector_env_is_refused_with_its_size() -> None:
    with pytest.raises(SadslError) as info:
        vec(10**7)
    d = info.value.diagnostics[0]
    assert d.code == "G023"
    assert "10,000,000 copies would need about 20.0 GiB" in d.message


@pytest.mark.parametrize("key", ["reward_scale", "d_max", "kappa"])
@pytest.mark.parametrize("value", [1e308, 1e13, -1.0])
def test_reward_constants_are_bounded(key: str, value: float) -> None:
    """reward_scale=1e308 gave inf rewards (vector env: -inf and a numpy warning)."""
    assert code_of(lambda: gym.make(REACH, gamma=0.99, **{key: value})) == "G015"
    assert code_of(lambda: vec(**{key: value})) == "G015"


def test_the_largest_reward_scale_steps_finitely() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = vec(reward_scale=1e12)
        env.reset(seed=0)
        for _ in range(30):
            _obs, r, *_ = env.step(np.zeros(3, dtype=np.int64))
            assert np.isfinite(r).all()


@pytest.mark.parametrize("key", ["reward_scale", "d_max", "kappa", "beta", "q_init"])
def test_task_file_numbers_are_bounded(key: str) -> None:
    with pytest.raises(TaskError) as info:
        sadsl.load_task("reach", {f"train.{key}": 1e308})
    assert info.value.diagnostics[0].code == "T005"
    assert "must be between" in info.value.diagnostics[0].message


def test_no_acceptance_is_reported_from_non_finite_q() -> None:
    """reward_scale=1e308 filled Q with NaN and inf and still printed an acceptance."""
    task = sadsl.load_task("reach")
    cfg = dataclasses.replace(task.train, reward_scale=1e308, episodes=50, eval_every=25)
    with pytest.raises(TaskError) as info:
        train(dataclasses.replace(task, train=cfg), "symbolic", 0)
    d = info.value.diagnostics[0]
    assert d.code == "T022" and "not finite" in d.message


def test_taumdp_beta_at_the_bound_warns_nothing() -> None:
    task = sadsl.load_task("reach", {"train.beta": 1e12, "train.episodes": 20})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            record = train(task, "taumdp", 0)
        except SadslError as exc:  # reach may not be a tau-MDP task: then it says so
            assert exc.diagnostics[0].code == "T014"
            return
    assert np.isfinite(record.curve["exact_acceptance"]).all()
