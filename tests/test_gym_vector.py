"""sadsl.gym's vector env against N single envs, pickling, and the rgb_array/ansi pictures."""

from __future__ import annotations

import functools
import pickle
from pathlib import Path
from typing import Any

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from paths import ROOT  # noqa: E402

import sadsl  # noqa: E402
import sadsl.gym  # noqa: E402
from sadsl.gym import (  # noqa: E402
    GridWorldEnv,
    GymArgumentError,
    SpecVectorEnv,
    SpecWrapper,
    TaskVectorEnv,
)
from sadsl.rl.envs.gridworld import GridWorld  # noqa: E402

SPECS = ROOT / "specs"

pytestmark = [
    pytest.mark.filterwarnings("ignore:.*different from the unwrapped version"),
    pytest.mark.filterwarnings("ignore:.*is missing AutoresetMode"),
]

CONFIGS: list[tuple[str, dict[str, Any]]] = [
    ("sadsl/Sequential-v0", {"gamma": 0.99, "horizon": 9}),
    (
        "sadsl/Recurrence-v0",
        {"gamma": 1.0, "timeout": "terminate", "flatten": True, "observation": "labels"},
    ),
    (
        "sadsl/Reach-v0",
        {"gamma": 0.9, "reward": "lavaei", "terminate_on_reject": True, "horizon": 6},
    ),
    (
        "sadsl/Reach-v0",
        {"gamma": 0.95, "reward": "sparse", "observe_time": True, "failure_potential": "reject"},
    ),
    (
        "sadsl/Reach-v0",
        {"gamma": 1.0, "observation": "labels", "timeout": "terminate", "horizon": 5},
    ),
    # Taxi: a start distribution (one uniform per reset), six actions, a gymnasium model
    ("sadsl/Reach-v0", {"task": str(SPECS / "taxi.toml"), "gamma": 0.99, "horizon": 7}),
    ("sadsl/Reach-v0", {"task": str(SPECS / "frozenlake.toml"), "gamma": 0.99, "flatten": True}),
]


def assert_same(a: Any, b: Any, what: str) -> None:
    if isinstance(a, dict):
        assert isinstance(b, dict) and sorted(a) == sorted(b), (what, sorted(a), sorted(b))
        for key in a:
            assert_same(a[key], b[key], f"{what}[{key}]")
        return
    if isinstance(a, tuple):
        assert isinstance(b, tuple) and len(a) == len(b), what
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{what}[{i}]")
        return
    a, b = np.asarray(a), np.asarray(b)
    assert a.dtype == b.dtype or a.dtype.kind == b.dtype.kind, (what, a.dtype, b.dtype)
    assert a.shape == b.shape and (a == b).all(), (what, a, b)


@pytest.mark.parametrize(("env_id", "kwargs"), CONFIGS, ids=lambda c: str(c)[:40])
def test_vector_env_equals_n_single_envs_step_for_step(env_id: str, kwargs: dict[str, Any]) -> None:
    n = 5
    vec = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)
    sync = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync", **kwargs)
    assert isinstance(vec.unwrapped, TaskVectorEnv)
    assert vec.single_observation_space == sync.single_observation_space
    assert vec.observation_space == sync.observation_space
    assert vec.action_space == sync.action_space
    rng = np.random.default_rng(7)
    ends = 0
    for seed in (3, None):
        out_v, out_s = vec.reset(seed=seed), sync.reset(seed=seed)
        assert_same(out_v, out_s, "reset")
        for step in range(120):
            actions = rng.integers(vec.single_action_space.n, size=n)
            out_v, out_s = vec.step(actions), sync.step(actions)
            assert_same(out_v, out_s, f"step {step}")
            ends += int(np.sum(out_v[2] | out_v[3]))
    assert ends > n  # the autoreset path ran
    vec.close()
    sync.close()


def test_vector_env_of_any_finite_mdp_and_its_errors() -> None:
    grid = GridWorld((5, 5), (0, 0), 0.3, frozenset({(2, 2)}))
    spec = sadsl.compile_spec(sadsl.load(SPECS / "reach.sa"))
    with pytest.raises(GymArgumentError, match=r"\[G012\]"):
        SpecVectorEnv(grid.to_mdp(), spec, 0, horizon=5, gamma=1.0)
    with pytest.raises(GymArgumentError, match=r"\[G009\]"):
        SpecVectorEnv(grid.to_mdp(), spec, 2, horizon=0, gamma=1.0)
    with pytest.raises(GymArgumentError, match=r"\[G007\]"):
        SpecVectorEnv(grid.to_mdp(), spec, 2, horizon=5)
    with pytest.raises(GymArgumentError, match=r"(?s)\[G013\].*pass horizon="):
        gym.make_vec("sadsl/Reach-v0", 2, "vector_entry_point", gamma=1.0, max_episode_steps=3)
    vec = SpecVectorEnv(grid.to_mdp(), spec, 3, horizon=5, gamma=1.0)
    vec.reset(seed=[1, 2, 3])
    with pytest.raises(GymArgumentError, match=r"actions must be in 0..8.*\[G019\]"):
        vec.step([0, 9, 0])
    with pytest.raises(GymArgumentError, match=r"2 seeds for 3 .*\[G019\]"):
        vec.reset(seed=[1, 2])


def test_steps_per_second_is_reported() -> None:
    """The vector env is not slower per env step than one single env (a loose bound: the
    note in docs/gymnasium.md gives the measured figures)."""
    import time

    def rate(num_envs: int, steps: int) -> float:
        vec = gym.make_vec(
            "sadsl/Sequential-v0", num_envs, "vector_entry_point", gamma=0.99, horizon=50
        )
        vec.reset(seed=0)
        actions = np.random.default_rng(0).integers(9, size=(steps, num_envs))
        start = time.perf_counter()
        for a in actions:
            vec.step(a)
        return num_envs * steps / (time.perf_counter() - start)

    assert rate(256, 50) > 2 * rate(1, 200)


# -- pickling ---------------------------------------------------------------------------------


def wrapped_grid() -> SpecWrapper:
    grid = GridWorld((6, 6), (0, 0), 0.2)
    return SpecWrapper(
        gym.wrappers.TimeLimit(GridWorldEnv(grid), 30),
        SPECS / "reach.sa",
        gamma=0.99,
        timeout="terminate",
        flatten=True,
    )


@pytest.mark.parametrize(
    "make",
    [
        functools.partial(gym.make, "sadsl/Sequential-v0", gamma=0.99),
        functools.partial(gym.make, "sadsl/Reach-v0", gamma=1.0, timeout="terminate"),
        wrapped_grid,
    ],
    ids=["sequential", "reach-terminate", "wrapper"],
)
def test_envs_and_wrappers_pickle_mid_episode(make: Any) -> None:
    env = make()
    env.reset(seed=4)
    for a in (0, 1, 2):
        env.step(a)
    copy = pickle.loads(pickle.dumps(env))
    rng = np.random.default_rng(0)
    for _ in range(40):
        a = int(rng.integers(9))
        assert_same(env.step(a), copy.step(a), "step")


def test_async_vector_env_ships_the_envs() -> None:
    make = functools.partial(gym.make, "sadsl.gym:sadsl/Recurrence-v0", gamma=0.99, flatten=True)
    remote = gym.vector.AsyncVectorEnv([make] * 2, context="spawn")  # pickles the makers
    try:
        local = gym.vector.SyncVectorEnv([make] * 2)
        assert_same(remote.reset(seed=1), local.reset(seed=1), "reset")
        for a in np.random.default_rng(1).integers(9, size=(20, 2)):
            assert_same(remote.step(a), local.step(a), "step")
        # the envs themselves travel too (SB3's SubprocVecEnv pickles its env makers)
        made = make()
        remote2 = gym.vector.AsyncVectorEnv([functools.partial(pickle.loads, pickle.dumps(made))])
        remote2.reset(seed=0)
        remote2.close()
    finally:
        remote.close()


# -- pictures ---------------------------------------------------------------------------------


def test_ansi_shows_walls_regions_agent_and_caption() -> None:
    grid = GridWorld((4, 5), (0, 0), 0.0, frozenset({(1, 1)}))
    spec = sadsl.parse(
        "var x : int [0, 3]\nvar y : int [0, 4]\nregion goal = x == 3 & y == 4\n"
        "region lava = x == 0 & y == 4\n"
        "automaton {\n initial q0\n accepting qF\n q0 -> qF on goal\n q0 -> dead on lava\n"
        " q0 -> q0 on else\n dead -> dead on true\n qF -> qF on true\n}\n"
    )
    env = SpecWrapper(GridWorldEnv(grid, render_mode="ansi"), spec, gamma=1.0)
    env.reset(seed=0)
    lines = env.render().splitlines()
    assert lines[:4] == ["....+", ".....", ".#...", "@...x"]  # north up: x = 3 on top
    assert lines[4].startswith("t = 0  location q0  phi = ")
    env.step(2)  # EAST, no slip
    assert env.render().splitlines()[3] == ".@..x"


def test_rgb_array_frames_have_one_shape_and_show_the_agent() -> None:
    env = gym.make("sadsl/Reach-v0", gamma=0.99, render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    frames = [first]
    for a in (0, 0, 2, 2):
        env.step(a)
        frames.append(env.render())
    assert {f.shape for f in frames} == {first.shape}
    assert not all((f == first).all() for f in frames[1:])  # the agent moved
    black = (first == 0).all(axis=2)
    assert black.any()  # the agent's disc (and the caption's text)


def test_frozenlake_tiles_show_holes_and_goal() -> None:
    env = gym.make(
        "sadsl/Reach-v0", task=str(SPECS / "frozenlake.toml"), gamma=0.99, render_mode="ansi"
    )
    env.reset(seed=0)
    text = env.render()
    rows = text.splitlines()[:8]
    assert rows[0][0] == "@" and len(rows) == 8 and all(len(r) == 8 for r in rows)
    # the 8x8 map's 10 holes end episodes, and so does the goal: before the flag, a failure
    assert sum(r.count("O") for r in rows) == 11 and rows[7][7] == "O"
    assert rows[0][6:] == rows[1][6:] == "aa" and "a -> deliver" in text  # the flag
    assert env.get_wrapper_attr("location_name") == "fetch"
    picture = env.unwrapped.picture(env.unwrapped.compiled, 1, None)  # from "deliver"
    assert picture.splitlines()[7][7] == "+"


def test_record_video_records_frames(tmp_path: Path) -> None:
    pytest.importorskip("moviepy")
    env = gym.wrappers.RecordVideo(
        gym.make("sadsl/Reach-v0", gamma=0.99, render_mode="rgb_array"),
        str(tmp_path),
        episode_trigger=lambda e: True,
    )
    env.reset(seed=0)
    for _ in range(30):
        _, _, term, trunc, _ = env.step(0)
        if term or trunc:
            break
    env.close()
    assert list(tmp_path.glob("*.mp4"))
