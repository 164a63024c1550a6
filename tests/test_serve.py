"""The playground's server against hostile and broken input: every failure is a P0xx
diagnostic with the right HTTP status, and the server keeps answering.

Also: the downloads are byte-identical to the CLI's outputs, and a training stream whose
reader goes away stops its worker.
"""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from paths import ROOT
from serving import Limits, need, post, request, running

SLOW = (  # its check takes minutes: a nested bounded formula over three regions
    "var x : int [0, 9]\nregion A = x >= 5\nregion B = x <= 2\nregion C = x == 4\n"
    "formula G[0,40] (F[0,20] A & F[0,20] B & F[0,20] C)\n"
)
HUGE = (  # its dense tables take more than 500 MB
    "var x : int [0, 2199]\nvar y : int [0, 2199]\nregion A = x >= 2190 & y >= 2190\nformula F A\n"
)


@pytest.fixture(scope="module")
def url(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    import os

    need("dot", "Graphviz")
    here = os.getcwd()
    os.chdir(ROOT)  # the files are named as on a command line run in the repository
    limits = Limits(seconds=2.0, memory=500 << 20, train_seconds=60.0)
    try:
        with running(["specs/reach.toml", "specs/examples"], limits=limits, max_body=64 << 10) as u:
            yield u
    finally:
        os.chdir(here)


def alive(url: str) -> None:
    status, _, body = request(url, "GET", "/api/files")
    assert status == 200 and json.loads(body)["ok"]


def codes(data: dict[str, object]) -> list[str]:
    return [d["code"] for d in data["diagnostics"]]  # type: ignore[attr-defined, index]


def test_the_page_and_its_assets_are_served_with_a_strict_policy(url: str) -> None:
    status, headers, body = request(url, "GET", "/")
    assert status == 200 and b"sadsl playground" in body
    assert "script-src 'self'" in headers["Content-Security-Policy"]
    from sadsl.serve.handler import ASSETS

    for asset in ASSETS:
        assert request(url, "GET", asset)[0] == 200, asset
    status, _, body = request(url, "GET", "/static/../../pyproject.toml")
    assert status == 404 and codes(json.loads(body)) == ["P008"]


def test_listing_names_the_given_files_their_specs_and_the_bundled_ones(url: str) -> None:
    files = json.loads(request(url, "GET", "/api/files")[2])["files"]
    keys = [f["key"] for f in files]
    assert keys[0] == "specs/reach.toml"
    assert "bundled/sequential.toml" in keys
    assert any(k.startswith("specs/examples/") for k in keys)
    status, data = post(url, "/api/file", {"key": "specs/reach.toml"})
    assert status == 200 and data["kind"] == "task"
    assert data["spec"]["text"] == (ROOT / "specs/reach.sa").read_text()


@pytest.mark.parametrize(
    "key",
    ["../pyproject.toml", "/etc/passwd", "specs/../pyproject.toml", "specs/reach.sa/..", 7, None],
)
def test_path_traversal_is_refused(url: str, key: object) -> None:
    status, data = post(url, "/api/file", {"key": key})
    assert status == 404 and codes(data) == ["P003"]
    status, data = post(url, "/api/check", {"spec": "", "task": "", "task_key": key})
    assert status == 404 and codes(data) == ["P003"]
    alive(url)


def test_oversized_bodies_are_refused_unread(url: str) -> None:
    host = url.split("//", 1)[1].rstrip("/")
    big = json.dumps({"spec": "#" * (100 << 10)}).encode()
    status, _, body = request(url, "POST", "/api/check", big, {"Origin": f"http://{host}"})
    assert status == 413 and codes(json.loads(body)) == ["P001"]
    # a Content-Length of a gigabyte with no body: refused at once, nothing read
    with socket.create_connection(("127.0.0.1", int(host.split(":")[1])), timeout=10) as s:
        s.sendall(
            f"POST /api/check HTTP/1.1\r\nHost: {host}\r\nOrigin: http://{host}\r\n"
            "Content-Length: 1000000000\r\n\r\n".encode()
        )
        assert b" 413 " in s.recv(4096).split(b"\r\n")[0]
    alive(url)


@pytest.mark.parametrize(
    "raw", [b"{not json", b"\xff\xfe", b"[1, 2]", b'"text"', b'{"spec": 3}', b"{}"]
)
def test_malformed_json_is_a_p002(url: str, raw: bytes) -> None:
    host = url.split("//", 1)[1].rstrip("/")
    status, _, body = request(url, "POST", "/api/check", raw, {"Origin": f"http://{host}"})
    assert status == 400 and codes(json.loads(body)) == ["P002"]
    alive(url)


@pytest.mark.parametrize(
    "headers",
    [{}, {"Origin": "http://evil.example"}, {"Origin": "null"}],
    ids=["no-origin", "other-site", "null"],
)
def test_posts_from_other_origins_are_refused(url: str, headers: dict[str, str]) -> None:
    status, _, body = request(url, "POST", "/api/check", b'{"spec": ""}', headers)
    assert status == 403 and codes(json.loads(body)) == ["P004"]


def test_a_rebound_host_name_is_refused(url: str) -> None:
    port = url.rsplit(":", 1)[1].rstrip("/")
    headers = {"Host": f"evil.example:{port}", "Origin": f"http://evil.example:{port}"}
    status, _, body = request(url, "POST", "/api/check", b'{"spec": ""}', headers)
    assert status == 403 and codes(json.loads(body)) == ["P004"]
    status, _, _ = request(url, "GET", "/api/files", headers={"Host": f"evil.example:{port}"})
    assert status == 403


def test_unknown_endpoints_are_p008(url: str) -> None:
    status, data = post(url, "/api/rm", {})
    assert status == 404 and codes(data) == ["P008"]


def test_spec_errors_come_back_as_positioned_diagnostics(url: str) -> None:
    spec = "var x : int [0, 3]\nregion A = y > 1\nformula F A\n"
    status, data = post(url, "/api/check", {"spec": spec, "spec_name": "t.sa"})
    assert status == 200 and not data["ok"]
    (d,) = data["diagnostics"]
    assert (d["code"], d["line"], d["column"], d["file"]) == ("E104", 2, 12, "t.sa")
    status, data = post(url, "/api/view", {"spec": "spec (", "spec_name": "t.sa"})
    assert status == 200 and codes(data)[0].startswith("E0")


def test_a_spec_that_takes_too_long_is_stopped(url: str) -> None:
    t0 = time.monotonic()
    status, data = post(url, "/api/check", {"spec": SLOW})
    assert status == 200 and codes(data) == ["P005"]
    assert time.monotonic() - t0 < 10
    alive(url)


def test_a_spec_that_needs_too_much_memory_is_stopped(url: str) -> None:
    status, data = post(url, "/api/view", {"spec": HUGE})
    assert status == 200 and codes(data) in (["P006"], ["P007"], ["P005"])
    alive(url)


def test_bad_training_requests(url: str) -> None:
    task = (ROOT / "specs/reach.toml").read_text()
    spec = (ROOT / "specs/reach.sa").read_text()
    base = {"spec": spec, "task": task, "task_key": "specs/reach.toml", "method": "symbolic"}
    for bad in ({"episodes": -1}, {"episodes": "5"}, {"episodes": 5, "engine": "gpu"}):
        status, data = post(url, "/api/train", {**base, **bad})
        assert status == 400 and codes(data) == ["P002"], bad
    status, data = post(url, "/api/train", {"spec": spec, "method": "symbolic", "episodes": 5})
    assert status == 400 and codes(data) == ["P002"]
    alive(url)


def _stream_lines(url: str, body: dict[str, object]) -> tuple[socket.socket, bytes]:
    host = url.split("//", 1)[1].rstrip("/")
    raw = json.dumps(body).encode()
    s = socket.create_connection(("127.0.0.1", int(host.split(":")[1])), timeout=60)
    s.sendall(
        f"POST /api/train HTTP/1.1\r\nHost: {host}\r\nOrigin: http://{host}\r\n"
        f"Content-Type: application/json\r\nContent-Length: {len(raw)}\r\n\r\n".encode()
        + raw
    )
    seen = b""
    while b"event: points" not in seen:
        chunk = s.recv(65536)
        assert chunk, seen
        seen += chunk
    return s, seen


def test_a_client_that_disconnects_mid_stream_stops_the_worker(url: str) -> None:
    import multiprocessing

    task = (ROOT / "specs/reach.toml").read_text()
    spec = (ROOT / "specs/reach.sa").read_text()
    body = {
        "spec": spec,
        "task": task,
        "task_key": "specs/reach.toml",
        "method": "symbolic",
        "episodes": 900_000,
        "engine": "python",
    }
    before = set(multiprocessing.active_children())
    s, seen = _stream_lines(url, body)
    assert b"text/event-stream" in seen
    worker = set(multiprocessing.active_children()) - before
    assert worker  # the training run's process
    s.close()
    deadline = time.monotonic() + 10
    while any(p.is_alive() for p in worker) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(p.is_alive() for p in worker)
    alive(url)
    # both training slots are free again; a third run while two stream is refused
    streams = [_stream_lines(url, body)[0] for _ in range(2)]
    try:
        status, data = post(url, "/api/train", body)
        assert status == 503 and codes(data) == ["P010"]
    finally:
        for st in streams:
            st.close()


@pytest.mark.parametrize("fmt", ["json", "dot", "svg", "hoa"])
def test_downloads_are_the_cli_outputs_byte_for_byte(url: str, fmt: str, tmp_path: Path) -> None:
    spec = (ROOT / "specs/sequential.sa").read_text()
    host = url.split("//", 1)[1].rstrip("/")
    body = json.dumps({"spec": spec, "spec_name": "specs/sequential.sa", "format": fmt})
    status, headers, data = request(
        url, "POST", "/api/export", body.encode(), {"Origin": f"http://{host}"}
    )
    assert status == 200 and headers["X-Filename"] == f"sequential.{fmt}"
    out = tmp_path / f"sequential.{fmt}"
    command = {
        "json": ["compile", "specs/sequential.sa", "-o", str(out)],
        "dot": ["viz", "specs/sequential.sa", "-o", str(out)],
        "svg": ["viz", "specs/sequential.sa", "-o", str(out)],
        "hoa": ["export", "specs/sequential.sa", "-o", str(out)],
    }[fmt]
    subprocess.run([sys.executable, "-m", "sadsl", *command], cwd=ROOT, check=True)
    assert data == out.read_bytes()


def test_every_playground_code_is_documented() -> None:
    import re

    from sadsl.serve.codes import CODES

    catalogue = (ROOT / "docs" / "errors.md").read_text(encoding="utf-8")
    emitted: set[str] = set()
    for path in (ROOT / "sadsl" / "serve").rglob("*.py"):
        emitted.update(re.findall(r'"(P0\d\d)"', path.read_text(encoding="utf-8")))
    assert emitted == set(CODES)
    assert [c for c in sorted(CODES) if f"| {c} |" not in catalogue] == []


def test_the_command_warns_off_the_loopback_and_refuses_bad_arguments(tmp_path: Path) -> None:
    from sadsl.cli import main

    assert main(["serve", str(tmp_path / "missing.sa")]) == 2
    assert main(["serve", "--memory-limit", "lots"]) == 2
    assert main(["serve", "--time-limit", "0"]) == 2
    proc = subprocess.Popen(
        [sys.executable, "-m", "sadsl", "serve", "--host", "0.0.0.0", "--port", "0"],
        cwd=ROOT,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stderr is not None
        first = proc.stderr.readline()
        assert first.startswith("warning: listening on 0.0.0.0: anyone who can reach"), first
        assert "sadsl playground on http://0.0.0.0:" in proc.stderr.readline()
    finally:
        proc.terminate()
        proc.wait(10)


def test_the_page_is_offline_every_asset_ships_in_the_package() -> None:
    """No CDN, no remote font: the only URL in the assets is the SVG namespace; every file
    under static/ is served, and every module a script imports is one of them."""
    import re

    from sadsl.serve.handler import ASSETS

    static = ROOT / "sadsl" / "serve" / "static"
    served = {name for name, _ in ASSETS.values()}
    assert served == {p.name for p in static.iterdir()}
    for path in static.iterdir():
        text = path.read_text(encoding="utf-8")
        urls = set(re.findall(r"(?:https?:)?//[\w.-]+\.[a-z]{2,}[^\s\"')]*", text))
        assert urls <= {"http://www.w3.org/2000/svg"}, (path.name, urls)
        for module in re.findall(r'from "\./([\w.]+)"', text):
            assert module in served, (path.name, module)
