"""A playground server on a free port, in a thread of the test process (tests/test_serve*)."""

from __future__ import annotations

import http.client
import json
import os
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from sadsl.serve import Limits, make_server, url_of

#: Debian's Chromium (or $SADSL_CHROMIUM) and its flags for a headless run with no network
#: of its own: the browser tests and docs/img/playground.py launch it so.
CHROMIUM = os.environ.get("SADSL_CHROMIUM", "/usr/bin/chromium")
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def need(program: str, what: str) -> None:
    """Skip unless ``program`` is on PATH; under ``SADSL_CI=1`` (.ci/run) fail instead."""
    import os
    import shutil

    import pytest

    if shutil.which(program):
        return
    if os.environ.get("SADSL_CI") == "1":
        pytest.fail(f"SADSL_CI=1 but {what} ({program}) is not installed")
    pytest.skip(f"{what} ({program}) is not installed")


@contextmanager
def running(paths: list[str], **options: Any) -> Iterator[str]:
    """Serve ``paths`` on 127.0.0.1 (a free port) while the block runs; yields the URL."""
    from sadsl.serve.worker import warm_up

    server = make_server(paths, host="127.0.0.1", port=0, **options)
    warm_up()
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield url_of(server)
    finally:
        server.shutdown()
        server.server_close()
        thread.join(5)


def request(
    url: str,
    method: str,
    path: str,
    body: bytes | None = None,
    headers: dict[str, str] | None = None,
) -> tuple[int, dict[str, str], bytes]:
    """(status, headers, body) of one request."""
    host = url.split("//", 1)[1].rstrip("/")
    conn = http.client.HTTPConnection(host, timeout=60)
    try:
        conn.request(method, path, body=body, headers=headers or {})
        response = conn.getresponse()
        return response.status, dict(response.getheaders()), response.read()
    finally:
        conn.close()


def post(url: str, path: str, data: object, **headers: str) -> tuple[int, Any]:
    """POST ``data`` as JSON from the page's own origin; (status, decoded JSON)."""
    host = url.split("//", 1)[1].rstrip("/")
    sent = {"Origin": f"http://{host}", "Content-Type": "application/json", **headers}
    status, _, raw = request(url, "POST", path, json.dumps(data).encode(), sent)
    return status, json.loads(raw)


__all__ = ["Limits", "need", "post", "request", "running"]
