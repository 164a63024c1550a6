"""The hostile-input corpus, third round (issue 28): files, sizes, pipes and limits.

Each case is an input with its exact outcome: a coded error and the exit status, the files
left as they were, or the right result.  Limits are tested with small values (the
``SADSL_MAX_INPUT_BYTES`` variable, small ``num_envs`` estimates), never by allocating.
The Gymnasium cases are in tests/test_hostile_gym.py, the slow-input cases (quadratic
algorithms made linear) in tests/test_hostile_time.py.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from paths import ROOT

import sadsl
from sadsl.cli import main
from sadsl.compile import CompiledSpec, compile_spec
from sadsl.errors import InputError, OutputError, TaskError
from sadsl.support.inputs import read_input, track_inputs
from sadsl.support.outputs import atomic_write_text

SPECS = ROOT / "specs"


@pytest.fixture
def seq(tmp_path: Path) -> Path:
    p = tmp_path / "seq.sa"
    shutil.copy(SPECS / "sequential.sa", p)
    return p


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = main(argv)
    return code, capsys.readouterr().err


# -- an output that is one of the inputs (O010): nothing is changed ----------------------------


@pytest.mark.parametrize("command", ["compile", "export", "viz"])
@pytest.mark.parametrize("how", ["same", "symlink", "hardlink"])
def test_output_that_is_the_input_is_refused(
    command: str, how: str, seq: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    if command == "viz":  # viz writes .dot (a spec may have any name)
        seq = seq.rename(seq.with_suffix(".dot"))
    before = seq.read_bytes()
    out = seq.with_name("out.dot" if command == "viz" else "out.sa")
    if how == "same":
        out = seq
    elif how == "symlink":
        out.symlink_to(seq.name)
    else:
        os.link(seq, out)
    code, err = run([command, str(seq), "-o", str(out)], capsys)
    assert (code, err.count("[O010]")) == (2, 1), err
    assert "one of this command's inputs" in err
    assert seq.read_bytes() == before
    assert sorted(p.name for p in seq.parent.iterdir()) == sorted({seq.name, out.name})


def test_npz_output_that_is_the_input_writes_no_sidecar(
    seq: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    before = seq.read_bytes()
    code, err = run(
        ["compile", str(seq), "--dense", "yes", "--tables", "npz", "-o", str(seq)], capsys
    )
    assert (code, "[O010]" in err) == (2, True), err
    assert seq.read_bytes() == before
    assert not seq.with_suffix(".npz").exists()


def test_fmt_write_still_rewrites_its_input(seq: Path, capsys: pytest.CaptureFixture[str]) -> None:
    seq.write_text(seq.read_text() + "\n\n\n")
    assert run(["fmt", "-w", str(seq)], capsys)[0] == 0
    assert seq.read_text() == (SPECS / "sequential.sa").read_text()


def test_a_compiled_input_is_not_replaced(seq: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = seq.with_suffix(".json")
    assert run(["compile", str(seq), "-o", str(out)], capsys)[0] == 0
    # the HOA import reads a file too: an export over the imported file is refused
    hoa = seq.with_name("a.hoa")
    assert run(["export", str(seq), "-o", str(hoa)], capsys)[0] == 0
    importer = seq.with_name("imp.sa")
    importer.write_text(
        'var x : int[0, 9]\nregion A = x > 5\nautomaton from "a.hoa" with\n  "A" = A\n'
    )
    before = hoa.read_bytes()
    code, err = run(["export", str(importer), "-o", str(hoa)], capsys)
    if code == 0:  # the importer's syntax differs: at least the file must be unchanged
        pytest.fail(f"export over its own import succeeded: {err}")
    assert hoa.read_bytes() == before


def test_outside_the_cli_nothing_is_tracked(seq: Path) -> None:
    read_input(seq)
    atomic_write_text(seq, "x")  # a library user may read and rewrite a file
    assert seq.read_text() == "x"
    with track_inputs():
        read_input(seq)
        with pytest.raises(OutputError) as info:
            atomic_write_text(seq, "y")
    assert info.value.diagnostics[0].code == "O010"


# -- unbounded reads (I001, I002) ------------------------------------------------------------


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
@pytest.mark.parametrize(
    ("argv", "rc"), [(["check"], 1), (["fmt"], 2), (["compile"], 2), (["export"], 2)]
)
def test_devices_are_refused_before_reading(
    device: str, argv: list[str], rc: int, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err = run([*argv, device], capsys)
    assert (code, err.count("[I001]")) == (rc, 1), err
    assert f"cannot read {device}: it is a character device, not a regular file" in err


def test_a_fifo_is_refused_without_waiting(tmp_path: Path) -> None:
    fifo = tmp_path / "f.sa"
    os.mkfifo(fifo)
    with pytest.raises(InputError) as info:
        sadsl.load(fifo)
    assert info.value.diagnostics[0].code == "I001"
    assert "a named pipe" in info.value.diagnostics[0].message


def test_a_large_sparse_file_is_refused_by_its_size(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    big = tmp_path / "big.sa"
    with open(big, "wb") as fh:
        fh.truncate(5 * 2**30)  # sparse: no disk space used
    code, err = run(["compile", str(big)], capsys)
    assert (code, err.count("[I002]")) == (2, 1), err
    assert "it is 5.00 GiB, more than the input limit of 256 MiB" in err


def test_the_input_limit_is_configurable(
    seq: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("SADSL_MAX_INPUT_BYTES", "100")
    code, err = run(["compile", str(seq)], capsys)
    assert (code, "[I002]" in err, "input limit of 100 B" in err) == (2, True, True), err
    monkeypatch.setenv("SADSL_MAX_INPUT_BYTES", "1M")
    assert run(["compile", str(seq)], capsys)[0] == 0


def test_compiled_file_and_sidecar_devices(tmp_path: Path) -> None:
    with pytest.raises(InputError) as info:
        CompiledSpec.load("/dev/zero")
    assert info.value.diagnostics[0].code == "I001"
    compiled = compile_spec(sadsl.load(SPECS / "sequential.sa"), dense=True)
    out = tmp_path / "c.json"
    compiled.save(out, tables="npz")
    side = tmp_path / "c.npz"
    side.unlink()
    side.symlink_to("/dev/zero")
    with pytest.raises(InputError) as info:
        CompiledSpec.load(out)
    assert info.value.diagnostics[0].code == "I001"


def test_a_task_file_that_is_a_device(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, err = run(["solve", "/dev/zero"], capsys)
    assert (code, "no task file '/dev/zero'" in err) == (2, True), err
    with pytest.raises(TaskError) as info:
        sadsl.load_task("/dev/zero")
    assert info.value.diagnostics[0].code == "T001"
    link = tmp_path / "t.toml"
    link.symlink_to("/dev/zero")
    with pytest.raises(TaskError) as info2:
        sadsl.load_task(link)
    assert info2.value.diagnostics[0].code == "T001"
    task = tmp_path / "z.toml"
    task.write_text((SPECS / "reach.toml").read_text().replace('"reach.sa"', '"/dev/zero"'))
    with pytest.raises(TaskError) as info3:
        sadsl.load_task(task)
    d = info3.value.diagnostics[0]
    assert (d.code, d.span is not None and d.span.line) == ("T006", 4)


# -- deep nesting in TOML --------------------------------------------------------------------


def test_a_task_file_nested_5000_deep(tmp_path: Path) -> None:
    p = tmp_path / "deep.toml"
    p.write_text("[task]\nname = " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(TaskError) as info:
        sadsl.load_task(p)
    d = info.value.diagnostics[0]
    assert d.code == "T001"
    assert "nested more than 100 deep" in d.message
    assert d.span is not None and (d.span.line, d.span.column) == (2, 108)


def test_an_override_nested_5000_deep(capsys: pytest.CaptureFixture[str]) -> None:
    code, err = run(["solve", "reach", "--set", "env.slip=" + "[" * 5000 + "]" * 5000], capsys)
    assert code == 2 and "Traceback" not in err, err


# -- progress output never costs the run ----------------------------------------------------


def test_a_closed_stderr_does_not_kill_training(tmp_path: Path) -> None:
    """``sadsl train ... 2>&1 | head -2``: the run is still written."""
    script = (
        "import sys; sys.argv = ['sadsl'] + sys.argv[1:]; "
        "from sadsl.cli import main; raise SystemExit(main())"
    )
    argv = [sys.executable, "-c", script, "train", "reach", "--episodes", "200"]
    argv += ["--out", str(tmp_path), "--set", "train.eval_every=10"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, cwd=tmp_path)
    assert proc.stdout is not None
    proc.stdout.readline()
    proc.stdout.close()  # as head does after its lines
    rc = proc.wait(timeout=120)
    assert rc in (0, 141)
    assert sorted(p.name for p in (tmp_path / "reach__symbolic__0").iterdir()) == [
        "curve.csv",
        "q.npy",
        "run.json",
    ]


# -- memory: the whole output estimated, any allocation failure coded ------------------------


def test_json_tables_are_estimated_before_they_are_built(
    seq: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The table guard passed, then the JSON text ran out of memory (44 s, raw MemoryError)."""
    out = seq.with_suffix(".json")
    argv = ["compile", str(seq), "--dense", "yes", "--max-table-memory", "100K"]
    code, err = run([*argv, "-o", str(out)], capsys)
    assert (code, err.count("[E605]")) == (1, 1), err
    assert "writing the dense tables as JSON would need about 391 KiB" in err
    assert not out.exists()
    code, err = run(argv, capsys)  # to stdout: the same estimate
    assert (code, err.count("[E605]")) == (1, 1), err
    assert run([*argv, "--tables", "npz", "-o", str(out)], capsys)[0] == 0


def test_an_allocation_failure_is_a_coded_error(
    seq: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import numpy as np

    import sadsl.compile

    def huge(*_a: object, **_k: object) -> None:
        np.empty(2**62, dtype=np.uint8)  # numpy's _ArrayMemoryError, a MemoryError

    monkeypatch.setattr(sadsl.compile, "compile_spec", huge)
    code, err = run(["compile", str(seq)], capsys)
    assert (code, err.count("[E503]"), "Traceback" in err) == (1, 1, False), err


# -- long solves show progress ---------------------------------------------------------------


def test_a_long_solve_shows_progress(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import sadsl.commands.solve as solve

    assert run(["solve", "reach"], capsys) == (0, "")  # a short solve: its result only
    monkeypatch.setattr(solve, "QUIET_SECONDS", 0.0)
    code, err = run(["solve", "reach", "--horizon", "3000"], capsys)
    assert code == 0
    lines = err.splitlines()
    assert lines[-1].startswith("reach: value iteration: 3.0k/3.0k steps (100%)"), err
    assert run(["solve", "reach", "--horizon", "3000", "--quiet"], capsys) == (0, "")


# -- smaller items -----------------------------------------------------------------------------


def test_duplicate_methods_are_refused() -> None:
    with pytest.raises(TaskError) as info:
        sadsl.load_task("reach", {"train.methods": ["sparse", "sparse"]})
    d = info.value.diagnostics[0]
    assert (d.code, d.message) == (
        "T005",
        "[train] methods: repeats a method: ['sparse', 'sparse']",
    )


@pytest.mark.parametrize("key", ["task.name", "train.configuration"])
def test_names_that_become_file_names_are_short(key: str) -> None:
    """A 300-character task name passed check, then train failed with 'File name too long'."""
    with pytest.raises(TaskError) as info:
        sadsl.load_task("reach", {key: "a" * 300})
    d = info.value.diagnostics[0]
    assert d.code == "T004" and "at most 100" in d.message
    if key == "task.name":
        assert len(d.message) < 200  # the name is shortened in the message
    sadsl.load_task("reach", {key: "a" * 100})


def test_control_characters_in_names(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """They passed check and compile; the loader refused the compiler's own output (C007)."""
    p = tmp_path / "ctl.sa"
    p.write_bytes(
        b'spec s\nvar x : int [0, 5]\nregion "a\x1b[2Jb" = x > 2\nformula F "a\x1b[2Jb"\n'
    )
    code, err = run(["compile", str(p), "-o", str(tmp_path / "c.json")], capsys)
    assert (code, err.count("[E111]")) == (1, 1), err
    assert "\x1b" not in err and "a\\x1b[2Jb" in err
    assert not (tmp_path / "c.json").exists()


def test_hoa_import_does_not_quote_a_foreign_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    secret = tmp_path / "secret.txt"
    secret.write_text("root:x:0:0:the first line of a foreign file\n")
    p = tmp_path / "imp.sa"
    p.write_text('spec s\nvar x : int [0, 5]\nautomaton from "secret.txt" with a = x > 1\n')
    code, err = run(["check", str(p)], capsys)
    assert (code, err.count("[H002]")) == (1, 1), err
    assert "is not a HOA file: it does not begin with 'HOA:'" in err
    assert "root:x" not in err


def _hoa(ap_line: str, label: str = "0") -> str:
    return (
        f"HOA: v1\nStates: 2\nStart: 0\n{ap_line}\nacc-name: Buchi\nAcceptance: 1 Inf(0)\n"
        "properties: trans-labels explicit-labels state-acc deterministic complete\n"
        f"--BODY--\nState: 0\n[{label}] 1\n[!0] 0\nState: 1 {{0}}\n[t] 1\n--END--\n"
    )


def test_an_empty_ap_name_is_refused_on_import(tmp_path: Path) -> None:
    (tmp_path / "a.hoa").write_text(_hoa('AP: 1 ""'))
    p = tmp_path / "imp.sa"
    p.write_text('spec s\nvar x : int [0, 5]\nautomaton from "a.hoa" with a = x > 1\n')
    with pytest.raises(sadsl.errors.SadslError) as info:
        sadsl.load(p)
    codes = [d.code for d in info.value.diagnostics]
    assert "H012" in codes, codes
    d = next(d for d in info.value.diagnostics if d.code == "H012")
    assert d.message == 'atomic proposition 0\'s name "" is empty'


def test_a_flat_hoa_label_of_20000_terms_is_not_nested(tmp_path: Path) -> None:
    """It was reported as nested too deeply (the .sa side handles flat chains)."""
    (tmp_path / "a.hoa").write_text(_hoa('AP: 1 "A"', " | ".join(["0"] * 20_000)))
    p = tmp_path / "imp.sa"
    p.write_text('spec s\nvar x : int [0, 5]\nautomaton from "a.hoa" with A = x >= 4\n')
    compiled = compile_spec(sadsl.load(p))
    assert compiled.n_locations == 2


@pytest.mark.parametrize(("n", "ok"), [(199, True), (200, True), (201, False)])
def test_e004_counts_levels_of_parentheses(n: int, ok: bool) -> None:
    """E004 said 'more than 200 levels' for 199 nested parentheses."""
    text = f"spec s\nvar x : int [0, 5]\nregion A = {'(' * n}x > 1{')' * n}\nformula F A\n"
    if ok:
        sadsl.parse(text)
        return
    with pytest.raises(sadsl.errors.SadslError) as info:
        sadsl.parse(text)
    d = info.value.diagnostics[0]
    assert (d.code, d.message) == ("E004", "expression nested too deeply (more than 200 levels)")


@pytest.mark.parametrize("field", ["method", "task"])
@pytest.mark.parametrize("value", ["../../x", "..", "a/b", ""])
def test_a_sweep_plan_with_a_path_for_a_name_is_damaged(
    tmp_path: Path, field: str, value: str
) -> None:
    import json

    from sadsl.errors import SweepError
    from sadsl.experiments.sweep.plan import read_plan

    run_ = {
        "task_path": str(SPECS / "reach.toml"),
        "task": "reach",
        "method": "sparse",
        "seed": 0,
        "episodes": 10,
        "engine": "numba",
        "configuration": "",
        "overrides": "",
    }
    run_[field] = value
    plan = {"format": "sadsl-sweep/2", "runs": [run_], "tasks": {}, "sadsl": "0"}
    from sadsl.experiments.sweep import plan as plans

    plan["format"] = plans.PLAN_FORMAT
    (tmp_path / "sweep.json").write_text(json.dumps(plan))
    with pytest.raises(SweepError) as info:
        read_plan(tmp_path)
    d = info.value.diagnostics[0]
    assert d.code == "S001" and "is damaged" in d.message, d.message


def test_a_dangling_out_link_says_where_it_points(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """It said 'File exists'."""
    link = tmp_path / "out"
    link.symlink_to(tmp_path / "missing")
    code, err = run(["train", "reach", "--episodes", "10", "--quiet", "--out", str(link)], capsys)
    assert (code, err.count("[O005]")) == (2, 1), err
    assert "which points at nothing" in err and "File exists" not in err
    assert not (tmp_path / "missing").exists()


def test_control_characters_in_a_file_name(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err = run(["check", str(tmp_path / "x\x1b[2J.sa")], capsys)
    assert code != 0 and "\x1b" not in err and "x\\x1b[2J.sa" in err, err


def test_an_interrupt_while_the_report_is_written_gives_the_resume_hint(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import sadsl.commands.experiment as experiment

    def interrupted(*_a: object, **_k: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(experiment, "write_report", interrupted)
    out = tmp_path / "sweep"
    argv = ["experiment", "reach", "--methods", "sparse", "--seeds", "0"]
    argv += ["--episodes-scale", "0.01", "--jobs", "1", "--no-plots", "--out", str(out)]
    code, err = run(argv, capsys)
    assert code == 130
    assert "continue" in err or "--resume" in err
    assert f"sadsl experiment --resume --out {out}" in err, err


def test_hoa_state_names_that_are_no_names_are_replaced(tmp_path: Path) -> None:
    """A state name holding a tab would become a location the loader refuses (C007)."""
    text = _hoa('AP: 1 "A"').replace("State: 0\n", 'State: 0 "a\\tb"\n')
    text = text.replace("State: 1 {0}", 'State: 1 "" {0}')
    (tmp_path / "a.hoa").write_text(text)
    p = tmp_path / "imp.sa"
    p.write_text('spec s\nvar x : int [0, 5]\nautomaton from "a.hoa" with A = x >= 4\n')
    compiled = compile_spec(sadsl.load(p))
    assert compiled.locations[:2] == ("s0", "s1")
    out = tmp_path / "c.json"
    compiled.save(out)
    assert CompiledSpec.load(out).locations == compiled.locations
