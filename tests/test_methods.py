"""The reward-method registry: one module per method, read by every consumer."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from paths import ROOT

import sadsl
from sadsl.cli import build_parser
from sadsl.rl.methods import get_method, method_names, methods


def test_the_registry_lists_every_method_module_in_display_order() -> None:
    modules = sorted(p.stem for p in (ROOT / "sadsl/rl/methods").glob("*.py"))
    assert sorted(method_names()) == [m for m in modules if m not in ("__init__", "base")]
    assert method_names() == ("symbolic", "sparse", "lavaei", "taumdp")
    assert sadsl.method_names() == method_names()
    with pytest.raises(sadsl.TaskError, match="unknown method 'shaped'") as info:
        get_method("shaped")
    assert "methods are symbolic, sparse, lavaei, taumdp" in str(info.value)


def test_the_docs_and_the_cli_read_the_registry() -> None:
    tasks_md = (ROOT / "docs" / "tasks.md").read_text()
    for name, m in methods().items():
        assert f"* `{name}`: {m.summary}" in tasks_md, name
    train = build_parser()._subparsers._group_actions[0].choices["train"]  # type: ignore[union-attr]
    method = next(a for a in train._actions if a.dest == "method")
    assert tuple(method.choices) == method_names()


def test_potentials_are_the_papers(tmp_path: Path) -> None:
    """D4.2/D4.3: P = Phi for symbolic, 0 for sparse, -Phi_kappa(q) for lavaei."""
    c = sadsl.compile_spec(sadsl.load(ROOT / "specs" / "sequential.sa"))
    cfg = sadsl.TrainConfig()
    sym = get_method("symbolic").potentials(c, cfg)  # type: ignore[misc]
    assert (sym.phi_weight, sym.accept, sym.worst) == (1.0, 0.0, c.phi_rej)
    assert sym.at(0, 84.0) == 84.0
    sparse = get_method("sparse").potentials(c, cfg)  # type: ignore[misc]
    assert sparse.at(0, 84.0) == 0.0 and sparse.fail("reject") == 0.0
    lav = get_method("lavaei").potentials(c, cfg)  # type: ignore[misc]
    assert np.allclose(lav.location, [-0.0, -1 / 6, -1 / 3, -1.0]) and lav.accept == -1.0
    assert not get_method("taumdp").shapes_the_product


def test_listing_the_methods_imports_no_numpy() -> None:
    code = (
        "import sys\nimport sadsl.rl.methods as m\nm.method_names()\nprint('numpy' in sys.modules)"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.stdout.strip() == "False", run.stderr


# A method of one's own, in one module outside the package: its potentials, its own
# constant and its registration.  Nothing else is edited: the task loader, the learners
# and the Gymnasium wrappers must take the constant through their generic paths.
OWN_METHOD = '''
"""``lifted``: a test method, P(s, q) = lift * q, with a constant of its own."""
import numpy as np

from sadsl.rl.methods import Constant, Method, Potentials, register
from sadsl.support.values import MAGNITUDE

LIFT = Constant("lift", 1.0, MAGNITUDE, "the potential's slope over the locations")


def potentials(compiled, settings):
    per_loc = LIFT.of(settings) * np.arange(compiled.n_locations, dtype=np.float64)
    return Potentials(per_loc, 0.0, float(per_loc[compiled.accepting]), float(per_loc.max()))


METHOD = register(
    Method("lifted", "lifted", "a test method", 10, potentials=potentials, constants=(LIFT,))
)
'''


@pytest.fixture
def lifted(tmp_path: Path) -> object:
    import importlib.util

    from sadsl.rl.methods import unregister

    path = tmp_path / "lifted_method.py"
    path.write_text(OWN_METHOD)
    spec = importlib.util.spec_from_file_location("lifted_method", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    try:
        yield module
    finally:
        unregister("lifted")
    assert "lifted" not in method_names()


def _reach_with(extra: str) -> str:
    text = (ROOT / "specs" / "reach.toml").read_text()
    text = text.replace('spec = "reach.sa"', f'spec = "{ROOT / "specs" / "reach.sa"}"')
    text = text.replace('methods = ["sparse", "symbolic", "lavaei", "taumdp"]', extra)
    return text.split("[configurations.paper]")[0]


def test_a_method_of_ones_own_with_its_own_constant_trains_from_a_task_file(
    lifted: object,
) -> None:
    from sadsl.rl.product import build_product
    from sadsl.rl.rewards import reward_tables
    from sadsl.rl.tasks.loading import parse_task

    assert method_names()[-1] == "lifted" and get_method("lifted").constants[0].name == "lift"
    task = parse_task(_reach_with('methods = ["sparse", "lifted"]\nlift = 2.5'), "t.toml")
    assert dict(task.train.constants)["lift"] == 2.5
    product = build_product(task)
    shaping = reward_tables(product, get_method("lifted"), task.train)
    n = product.n_env_states
    assert shaping.table()[n * 2] == 2.5 * 2  # location 2, any state
    record = sadsl.train(task, "lifted", seed=0, episodes=20, engine="python")
    assert record.method == "lifted" and record.extra["protocol"]["lift"] == 2.5
    again = sadsl.train(task, "lifted", seed=0, episodes=20, engine="numba")
    assert again.curve == record.curve  # both engines read the same shaping
    default = parse_task(_reach_with('methods = ["lifted"]'), "t.toml")
    assert dict(default.train.constants)["lift"] == 1.0  # the method's default
    over = sadsl.load_task(ROOT / "specs" / "reach.toml", {"train.lift": 4.0})
    assert dict(over.train.constants)["lift"] == 4.0  # --set train.lift=4
    with pytest.raises(sadsl.TaskError, match=r"\[train\] lift: must be between 0"):
        parse_task(_reach_with('methods = ["lifted"]\nlift = -1'), "t.toml")
    with pytest.raises(sadsl.TaskError, match=r"\[configurations.x\] lift: must be a number"):
        parse_task(
            _reach_with('methods = ["lifted"]') + '\n[configurations.x]\nlift = "a"\n', "t.toml"
        )
    # the task-file schema (sadsl schema task) knows the method and its constant too
    import tomllib

    jsonschema = pytest.importorskip("jsonschema")
    from sadsl.rl.methods import methods
    from sadsl.rl.tasks.schema import task_schema

    validator = jsonschema.Draft202012Validator(task_schema(methods()))
    good = tomllib.loads(_reach_with('methods = ["sparse", "lifted"]\nlift = 2.5'))
    assert validator.is_valid(good)
    assert not validator.is_valid(tomllib.loads(_reach_with('methods = ["lifted"]\nlift = -1')))


def test_a_method_of_ones_own_sets_its_constant_in_gymnasium(lifted: object) -> None:
    gym = pytest.importorskip("gymnasium")
    import sadsl.gym
    from sadsl.gym import GymArgumentError, SpecWrapper, shaping_method_names

    assert "lifted" in shaping_method_names()
    env = gym.make("sadsl/Reach-v0", gamma=1.0, reward="lifted", lift=3.0)
    shaping = env.get_wrapper_attr("shaping")
    assert shaping.method is get_method("lifted")  # the object, not its name, travels
    assert shaping.at(2, 0.0) == 6.0
    assert gym.make(env.spec).get_wrapper_attr("shaping").at(2, 0.0) == 6.0  # recorded keywords
    env.reset(seed=0)
    _, r, *_ = env.step(0)
    assert isinstance(r, float)
    base = sadsl.gym.FiniteMDPEnv(sadsl.load_task("reach").mdp)
    spec = sadsl.load(ROOT / "specs" / "reach.sa")
    wrapped = SpecWrapper(base, spec, gamma=0.9, reward="lifted", lift=0.5, horizon=25)
    assert wrapped.shaping.at(1, 0.0) == 0.5
    with pytest.raises(GymArgumentError, match="lift must be between 0"):
        SpecWrapper(base, spec, gamma=0.9, reward="lifted", lift=-1.0, horizon=25)
    with pytest.raises(GymArgumentError, match="unknown keyword"):
        SpecWrapper(base, spec, gamma=0.9, reward="lifted", lifted=1.0, horizon=25)
