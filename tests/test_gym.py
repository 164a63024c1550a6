"""sadsl.gym against Gymnasium's checker, the tabular backend's reward tables and exact Phi."""

from __future__ import annotations

import copy
import dataclasses
import doctest
import math
import subprocess
import sys
import textwrap
import zlib
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gridtasks import FROZEN_LAKE, grid_of, lake_valuation  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402
from paths import ROOT  # noqa: E402

import sadsl  # noqa: E402
import sadsl.gym  # noqa: E402
from sadsl import load_task  # noqa: E402
from sadsl.errors import SadslError  # noqa: E402
from sadsl.gym import (  # noqa: E402
    TASK_IDS,
    GridWorldEnv,
    GymArgumentError,
    SpecWrapper,
    TaskEnv,
    ValuationError,
    register_tasks,
)
from sadsl.rl import build_product, get_method, reward_tables  # noqa: E402
from sadsl.rl.envs.gridworld import GridWorld  # noqa: E402

SPECS = ROOT / "specs"
TASKS = list(TASK_IDS)

# check_env warns that a wrapped env is not its own unwrapped env: that is the point here.
pytestmark = [
    pytest.mark.filterwarnings("ignore:.*different from the unwrapped version"),
    pytest.mark.filterwarnings("ignore:.*Not able to test alternative render modes"),
]


def frozen_lake(**kwargs: Any) -> SpecWrapper:
    kwargs.setdefault("gamma", 0.99)
    return SpecWrapper(
        gym.make("FrozenLake-v1"), sadsl.parse(FROZEN_LAKE), valuation=lake_valuation, **kwargs
    )


class Room(gym.Env):  # type: ignore[misc]
    """A toy continuous env for specs/examples/thermostat.sa: (temp, humidity) in a Box."""

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012
    HEAT, DRY, IDLE = 0, 1, 2

    def __init__(self, temp: float = 17.0, humidity: float = 80.0, noise: float = 0.0) -> None:
        self.observation_space = gym.spaces.Box(
            np.array([10.0, 0.0]), np.array([30.0, 100.0]), dtype=np.float64
        )
        self.action_space = gym.spaces.Discrete(3)
        self.start = (temp, humidity)
        self.noise = noise
        self.state = np.array(self.start)

    def reset(self, *, seed: int | None = None, options: Any = None) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        self.state = np.array(self.start)
        return self.state.copy(), {}

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        delta = {self.HEAT: (1.5, 0.0), self.DRY: (0.0, -10.0), self.IDLE: (0.0, 0.0)}
        change = np.array(delta[int(action)])
        if self.noise:
            change = change + self.np_random.normal(0.0, self.noise, size=2)
        self.state = np.clip(self.state + change, [10.0, 0.0], [30.0, 100.0])
        return self.state.copy(), 0.0, False, False, {"room": "ok"}


def room_valuation(obs: Any) -> dict[str, float]:
    return {"temp": float(obs[0]), "humidity": float(obs[1])}


def thermostat(timeout: str = "truncate", **kwargs: Any) -> SpecWrapper:
    env = gym.wrappers.TimeLimit(Room(**kwargs), 40)
    return SpecWrapper(
        env,
        SPECS / "examples" / "thermostat.sa",
        valuation=room_valuation,
        gamma=1.0,
        timeout=timeout,
    )


# -- 1. Gymnasium's checker -----------------------------------------------------------------


@pytest.mark.parametrize("timeout", ["truncate", "terminate"])
@pytest.mark.parametrize("name", TASKS)
def test_registered_ids_pass_check_env(name: str, timeout: str) -> None:
    env = gym.make(TASK_IDS[name], gamma=0.99, timeout=timeout, render_mode="ansi")
    check_env(env)  # re-made from its spec with every render mode, rgb_array too
    check_env(env.unwrapped)
    horizon = load_task(SPECS / f"{name}.toml").horizon
    assert env.get_wrapper_attr("horizon") == horizon
    assert isinstance(env.unwrapped, TaskEnv)
    flat = gym.make(
        TASK_IDS[name],
        gamma=1.0,
        timeout=timeout,
        flatten=True,
        reward="lavaei",
        observation="labels",
    )
    check_env(flat)
    times = horizon + 1 if timeout == "terminate" else 1
    n_locations = flat.unwrapped.compiled.n_locations
    assert flat.observation_space.n == times * n_locations * flat.unwrapped.mdp.n_states


def test_wrapper_passes_check_env_on_other_envs() -> None:
    # FrozenLake renders with pygame only, which is not a dependency.
    check_env(frozen_lake(), skip_render_check=True)
    check_env(frozen_lake(flatten=True, reward="sparse"), skip_render_check=True)
    check_env(thermostat(noise=0.5), skip_render_check=True)  # Room has no spec nor render
    grid = GridWorld((5, 4), (0, 0), 0.2, frozenset({(2, 2)}))
    check_env(GridWorldEnv(grid, observation="labels", render_mode="ansi"))


def test_spec_of_a_wrapped_env_recreates_it() -> None:
    env = frozen_lake(reward="lavaei")
    again = gym.make(env.spec)
    assert isinstance(again, SpecWrapper) and again.shaping.method.name == "lavaei"
    assert again.reset(seed=3) == env.reset(seed=3)
    made = gym.make("sadsl/Reach-v0", gamma=0.9, reward="sparse", horizon=7)
    remade = gym.make(made.spec)
    shaping = remade.get_wrapper_attr("shaping")
    assert remade.get_wrapper_attr("horizon") == 7 and shaping.method.name == "sparse"
    assert shaping.discount == 0.9 and remade.spec.additional_wrappers == ()
    assert rollout(remade, 2) == rollout(made, 2)


def test_registration_is_idempotent() -> None:
    before = {i: gym.spec(i) for i in TASK_IDS.values()}
    register_tasks()
    assert {i: gym.spec(i) for i in TASK_IDS.values()} == before


# -- 2. determinism -------------------------------------------------------------------------


def rollout(env: Any, seed: int, steps: int = 60) -> list[Any]:
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    out: list[Any] = [repr(obs), info]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(int(rng.integers(env.action_space.n)))
        out.append((repr(obs), r, term, trunc, info))
        if term or trunc:
            obs, info = env.reset()
            out.append((repr(obs), info))
    return out


@pytest.mark.parametrize(
    "make",
    [
        lambda: gym.make("sadsl/Sequential-v0", gamma=0.99),
        lambda: gym.make("sadsl/Recurrence-v0", gamma=1.0, flatten=True, timeout="terminate"),
        lambda: thermostat(noise=1.0),
    ],
    ids=["sequential", "recurrence", "thermostat"],
)
def test_same_seed_same_trajectory(make: Callable[[], Any]) -> None:
    assert rollout(make(), 5) == rollout(make(), 5)
    assert rollout(make(), 5) != rollout(make(), 6)


def test_grid_env_draws_the_slip_from_np_random() -> None:
    grid = GridWorld((6, 5), (1, 1), 0.4, frozenset({(3, 3)}))
    env = GridWorldEnv(grid)
    xy = GridWorldEnv(grid, observation="labels")
    obs, _ = env.reset(seed=11)
    xy.reset(seed=11)
    rng = copy.deepcopy(env.np_random)
    cum = np.cumsum(grid.probs, axis=1)
    actions = np.random.default_rng(0).integers(9, size=300)
    for a in actions:
        u = rng.random()
        k = 0 if u < cum[a, 0] else (1 if u < cum[a, 1] else 2)
        expected = int(grid.succ[int(obs), a, k])
        obs, r, term, trunc, _ = env.step(int(a))
        assert (int(obs), r, term, trunc) == (expected, 0.0, False, False)
        assert list(xy.step(int(a))[0]) == list(grid.pos(expected))
    assert env.valuation(obs) == xy.valuation(np.array(grid.pos(int(obs))))


# -- 3. the rewards are the backend's --------------------------------------------------------


VARIANTS: list[dict[str, Any]] = [
    {},
    {"failure_potential": "reject"},
    {"terminate_on_reject": True},
    {"discount": 0.9, "reward_scale": 0.5},
]


@pytest.mark.parametrize("timeout", ["terminate", "truncate"])
@pytest.mark.parametrize("variant", VARIANTS, ids=["default", "reject", "tor", "gamma"])
@pytest.mark.parametrize("method", ["sparse", "symbolic", "lavaei"])
@pytest.mark.parametrize("name", TASKS)
def test_rewards_equal_the_backend_tables(
    name: str, method: str, variant: dict[str, Any], timeout: str
) -> None:
    """``terminate``: the backend's finite-horizon rewards (the time-out ends with P_fail);
    ``truncate``: the same except at the time-out, where ``P' = P(s', q')``."""
    task = load_task(SPECS / f"{name}.toml")
    product = build_product(task)
    train = dataclasses.replace(task.train, **variant)
    tables = reward_tables(product, get_method(method), train)
    horizon = min(task.horizon, 80)  # a shorter limit is seen by the shaping too
    objective = {k: v for k, v in variant.items() if k != "discount"}
    env = gym.make(
        TASK_IDS[name],
        flatten=True,
        reward=method,
        horizon=horizon,
        gamma=train.discount,
        timeout=timeout,
        **objective,
    )
    acc, rej = product.is_accepting, product.is_rejecting
    tor = variant.get("terminate_on_reject", False)
    pot = product.potential
    n = product.n_states
    times = horizon + 1 if timeout == "terminate" else 1
    assert env.observation_space.n == times * n
    rng = np.random.default_rng(zlib.crc32(f"{name}-{method}".encode()))
    endings = set()
    for episode in range(8):
        obs, info = env.reset(seed=episode)
        s = obs % n
        assert obs == int(product.starts[0]) and info["accepted_at_reset"] is False
        for t in range(horizon):
            if rng.random() < 0.2:  # mostly downhill on Phi (it accepts), sometimes random
                a = int(rng.integers(9))
            else:
                a = int(np.argmin(pot[product.next_state[s, :, 0]]))
            obs, r, term, trunc, info = env.step(a)
            s2 = obs % n
            assert (
                obs // n
                == (t + 1 if timeout == "terminate" else 0)
                == info["time"] - (timeout != "terminate") * (t + 1)
            )
            assert s2 in product.next_state[s, a]
            timed_out = t == horizon - 1
            ends = bool(acc[s2] or (tor and rej[s2]))
            if timeout == "terminate":
                assert term == (ends or timed_out) and not trunc
            else:
                assert term == ends and trunc == timed_out
            entered = bool(acc[s2] and not acc[s])
            assert r == pytest.approx(tables.transition(s, s2, entered, term), abs=1e-12)
            assert info["phi"] == pot[s2] and info["is_success"] == acc[s2]
            assert info["location_index"] == s2 // product.n_env_states
            assert info["potential"] == tables.potential[s2]
            s = s2
            if term or trunc:
                endings.add("accepted" if acc[s2] else "failed")
                break
    assert "accepted" in endings


# Tasks without a rejecting sink: without dense tables Phi_rej is the bound
# max Phi_sym + diam(Dom) instead of the enumerated Phi_max (SEMANTICS.md D3.4).
@pytest.mark.parametrize("name", ["sequential", "branching"])
def test_dense_tables_and_exact_evaluation_agree(name: str) -> None:
    task = load_task(SPECS / f"{name}.toml")
    dense = sadsl.compile_spec(task.spec)
    exact = sadsl.compile_spec(task.spec, dense=False)
    assert dense.dense and not exact.dense
    for method in ("symbolic", "lavaei"):
        a, b = (
            SpecWrapper(
                gym.wrappers.TimeLimit(GridWorldEnv(grid_of(task)), 120),
                c,
                reward=method,
                gamma=0.99,
            )
            for c in (dense, exact)
        )
        assert rollout(a, 1, 300) == rollout(b, 1, 300)


# -- 4. real variables ----------------------------------------------------------------------


def test_real_variables_use_exact_phi() -> None:
    env = thermostat()
    c = env.compiled
    assert not c.dense
    obs, info = env.reset(seed=0)
    phi0 = c.potential_at(c.initial, room_valuation(obs["env"]))
    assert info["phi"] == phi0 == 21.5 - 17  # the distance to temp > 21.5
    plan = [Room.HEAT] * 4 + [Room.DRY] * 3
    # 18.5, 20, 21.5 (not > 21.5: still cold), 23 (warmed); humidity 70, 60 (not < 60), 50
    expected = ["cold", "cold", "cold", "warmed", "warmed", "warmed", "comfortable"]
    total, prev = 0.0, phi0
    for action, where in zip(plan, expected, strict=True):
        obs, r, term, trunc, info = env.step(action)
        assert info["location"] == where and info["room"] == "ok"
        phi = c.potential_at(c.location_index(where), room_valuation(obs["env"]))
        assert info["phi"] == phi
        assert r == (50 + prev if where == "comfortable" else prev - phi)
        total, prev = total + r, phi
    assert term and not trunc and info["is_success"]
    assert total == 50 + phi0


def test_a_time_out_truncates_or_terminates() -> None:
    env = thermostat()  # TimeLimit(40) inside the wrapper; timeout="truncate"
    _, info = env.reset(seed=0)
    for _ in range(40):
        obs, r, term, trunc, info = env.step(Room.IDLE)
        assert r == 0.0  # standing still: R + Phi(x) - gamma Phi(x') = 0 with gamma = 1
    assert trunc and not term and info["phi"] == info["potential"] == 4.5 and info["time"] == 40
    assert "time" not in obs
    env = thermostat("terminate")
    env.reset(seed=0)
    for t in range(40):
        obs, r, term, trunc, info = env.step(Room.IDLE)
        assert obs["time"] == t + 1
    assert term and not trunc and r == info["phi"] == 4.5  # P' = P_fail = 0
    env = SpecWrapper(
        gym.wrappers.TimeLimit(Room(), 3),
        SPECS / "examples" / "thermostat.sa",
        valuation=room_valuation,
        failure_potential="reject",
        gamma=1.0,
        timeout="terminate",
    )
    env.reset(seed=0)
    rewards = [env.step(Room.IDLE)[1] for _ in range(3)]
    assert rewards == [0.0, 0.0, 4.5 - env.compiled.phi_rej]
    # horizon= without a TimeLimit: the wrapper ends the episode itself
    own = SpecWrapper(
        Room(),
        SPECS / "examples" / "thermostat.sa",
        valuation=room_valuation,
        gamma=0.5,
        horizon=2,
    )
    own.reset(seed=0)
    assert [own.step(Room.IDLE)[1:4] for _ in range(2)] == [
        (4.5 - 0.5 * 4.5, False, False),
        (4.5 - 0.5 * 4.5, False, True),
    ]


def test_reset_that_already_accepts_is_reported() -> None:
    grid = GridWorld((6, 6), (5, 5), 0.1)
    spec = sadsl.load(SPECS / "reach.sa")
    for method in ("sparse", "symbolic", "lavaei"):
        env = SpecWrapper(GridWorldEnv(grid), spec, reward=method, gamma=1.0)
        _, info = env.reset(seed=0)
        assert info["accepted_at_reset"] and info["is_success"]
        _, r, term, _, info = env.step(8)
        assert term and r == 0.0 and info["is_success"]


# -- 5. errors ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("valuation", "code", "message"),
    [
        (lambda s: [1, 2], "G001", "valuation(obs) returned list [1, 2], not a mapping"),
        (lambda s: {"row": 0}, "G002", "valuation(obs) lacks the spec's variable 'col'"),
        (
            lambda s: {"row": 0, "col": 0, "colum": 1},
            "G003",
            "valuation(obs) returned 'colum', which is not a variable of the spec",
        ),
        (lambda s: {"row": "0", "col": 0}, "G004", "variable 'row' = '0' is not a number"),
        (lambda s: {"row": math.nan, "col": 0}, "G004", "variable 'row' = nan is not a finite"),
        (lambda s: {"row": 0.5, "col": 0}, "G005", "int variable 'row' = 0.5 is not an integer"),
        (lambda s: {"row": 4, "col": 0}, "G006", "variable 'row' = 4 is outside its domain [0, 3]"),
        (lambda s: {"row": 0, "col": -1}, "G006", "variable 'col' = -1 is outside its domain"),
    ],
    ids=["not-a-dict", "missing", "extra", "string", "nan", "fraction", "above", "below"],
)
def test_bad_valuations_name_the_variable(valuation: Any, code: str, message: str) -> None:
    env = SpecWrapper(
        gym.make("FrozenLake-v1"), sadsl.parse(FROZEN_LAKE), valuation=valuation, gamma=1.0
    )
    with pytest.raises(ValuationError) as err:
        env.reset(seed=0)
    assert isinstance(err.value, SadslError) and isinstance(err.value, ValueError)
    text = str(err.value)
    assert text.startswith(f"error: {message}") and f"[{code}]" in text
    assert "note: the observation was 0" in text and "hint: " in text


def test_bad_valuations_list_every_problem_and_real_bounds_are_exact() -> None:
    spec = SPECS / "examples" / "thermostat.sa"
    env = SpecWrapper(Room(), spec, valuation=lambda o: {"temp": 31.0, "humidty": 5.0}, gamma=1)
    with pytest.raises(ValuationError) as err:
        env.reset(seed=0)
    codes = [d.code for d in err.value.diagnostics]
    assert codes == ["G002", "G003", "G006"]
    assert "did you mean 'humidity'?" in str(err.value)
    edge = SpecWrapper(Room(temp=10.0, humidity=100.0), spec, valuation=room_valuation, gamma=1)
    assert edge.reset(seed=0)[1]["location"] == "cold"  # on the closed bounds: inside
    below = SpecWrapper(
        Room(), spec, valuation=lambda o: {"temp": 10 - 1e-12, "humidity": 0.0}, gamma=1
    )
    with pytest.raises(ValuationError, match=r"'temp' = 9\.999999999999 is outside"):
        below.reset(seed=0)


def code_of(exc: pytest.ExceptionInfo[Any]) -> list[str]:
    assert isinstance(exc.value, GymArgumentError)
    assert isinstance(exc.value, ValueError)
    return [d.code for d in exc.value.diagnostics]


@pytest.mark.parametrize(
    ("make", "code", "fragment"),
    [
        (lambda: frozen_lake(gamma=None), "G007", "the shaping needs gamma="),
        (lambda: gym.make("sadsl/Reach-v0"), "G007", "SB3, CleanRL and RLlib use 0.99"),
        (lambda: frozen_lake(gamma=1.5), "G007", "gamma must be a number in [0, 1], got 1.5"),
        (lambda: frozen_lake(gamma=True), "G007", "got True"),
        (lambda: frozen_lake(timeout="never"), "G008", "'truncate', 'terminate', got 'never'"),
        (
            lambda: SpecWrapper(
                Room(),
                SPECS / "examples" / "thermostat.sa",
                gamma=1.0,
                valuation=room_valuation,
                timeout="terminate",
            ),
            "G009",
            "has no TimeLimit",
        ),
        (lambda: frozen_lake(horizon=0), "G009", "horizon must be a positive integer"),
        (
            lambda: frozen_lake(timeout="terminate", observe_time=False),
            "G010",
            "needs the time in the observation",
        ),
        (
            lambda: gym.make("sadsl/Reach-v0", gamma=1.0, render_mode="human"),
            "G011",
            "render_mode must be None or one of 'rgb_array', 'ansi', got 'human'",
        ),
        (
            lambda: gym.make("sadsl/Reach-v0", gamma=1.0, revard="sparse"),
            "G013",
            "unknown keyword(s) revard",
        ),
        (
            lambda: gym.make("sadsl/Reach-v0", gamma=1.0, discount=0.9),
            "G013",
            "'discount' is now gamma=",
        ),
        (
            lambda: gym.make("sadsl/Reach-v0", gamma=1.0, reward="shaped"),
            "G014",
            "unknown reward 'shaped'",
        ),
        (lambda: frozen_lake(reward="taumdp"), "G014", "'taumdp' is not a shaping"),
        (lambda: frozen_lake(failure_potential="never"), "G015", '"zero" or "reject"'),
        (
            lambda: SpecWrapper(
                Room(),
                SPECS / "examples" / "thermostat.sa",
                gamma=1.0,
                valuation=room_valuation,
                flatten=True,
            ),
            "G016",
            "flatten=True needs a Discrete or 1-D MultiDiscrete",
        ),
        (
            lambda: SpecWrapper(gym.make("FrozenLake-v1"), sadsl.parse(FROZEN_LAKE), gamma=1.0),
            "G017",
            "needs valuation=fn",
        ),
        (
            lambda: gym.make("sadsl/Reach-v0", gamma=1.0, observation="xy"),
            "G018",
            "observation must be 'state' or 'labels'",
        ),
    ],
)
def test_construction_errors_are_clear(make: Callable[[], Any], code: str, fragment: str) -> None:
    with pytest.raises(GymArgumentError) as err:
        make()
    assert code_of(err) == [code]
    assert fragment in str(err.value) and "Traceback" not in str(err.value)


def test_bad_constants_are_listed_together_and_unknown_tasks_named() -> None:
    with pytest.raises(GymArgumentError) as err:
        frozen_lake(d_max=-1.0, kappa="x", failure_potential="never")
    assert code_of(err) == ["G015", "G015", "G015"]
    with pytest.raises(SadslError, match="no task file 'nosuch'"):
        TaskEnv("nosuch", gamma=1.0)


# -- 6. gymnasium stays optional ------------------------------------------------------------


def run_python(code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_sadsl_works_without_gymnasium() -> None:
    done = run_python(
        """
        import sys
        sys.modules["gymnasium"] = None  # import gymnasium now raises ImportError
        import sadsl, sadsl.cli, sadsl.rl
        assert sadsl.cli.main(["check", "specs/sequential.sa"]) == 0
        try:
            import sadsl.gym
        except ImportError as exc:
            print("IMPORT-ERROR:", exc)
        """
    )
    assert done.returncode == 0, done.stderr
    assert "IMPORT-ERROR: sadsl.gym needs the optional dependency gymnasium: " in done.stdout
    assert "pip install 'sadsl[gym]'" in done.stdout


def test_import_sadsl_does_not_import_gymnasium() -> None:
    done = run_python(
        """
        import sys
        import sadsl, sadsl.rl
        sadsl.compile_spec(sadsl.load("specs/reach.sa"))
        assert "gymnasium" not in sys.modules and "sadsl.gym" not in sys.modules
        import gymnasium
        assert "sadsl/Reach-v0" not in gymnasium.registry  # registered by sadsl.gym only
        """
    )
    assert done.returncode == 0, done.stderr


# -- 7. doctests (docs/gymnasium.md runs in tests/test_docs.py) -------------------------


def test_module_doctests() -> None:
    from sadsl.gym import options, shaping, valuation

    for module in (options, shaping, valuation):
        assert doctest.testmod(module).failed == 0


def test_every_g_code_is_documented() -> None:
    import re

    used = set()
    for path in (ROOT / "sadsl" / "gym").glob("*.py"):
        used |= set(re.findall(r'"(G0\d\d)"', path.read_text()))
    documented = set(re.findall(r"^\| (G0\d\d) \|", (ROOT / "docs/errors.md").read_text(), re.M))
    assert used == documented
    assert {f"G{i:03d}" for i in (*range(1, 24), *range(30, 34))} <= used


@pytest.mark.parametrize("key", ["reward_scale", "d_max", "kappa"])
@pytest.mark.parametrize("value", [float("inf"), float("nan"), float("-inf")])
def test_shaping_constants_must_be_finite(key: str, value: float) -> None:
    """Issue 19: reward_scale=inf gave NaN rewards; every constant is a finite number."""
    import gymnasium as gym

    from sadsl.gym.options import GymArgumentError

    with pytest.raises(GymArgumentError, match=f"{key} must be a finite number, got"):
        gym.make("sadsl/Reach-v0", gamma=1.0, **{key: value})
