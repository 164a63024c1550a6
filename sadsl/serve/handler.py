"""HTTP for the playground: the page and its assets, the JSON API, the training stream.

The safety rules live here: a POST must come from the page itself (its ``Origin`` is the
server's own address) and carry a ``Content-Length`` no larger than the cap; on a loopback
address the ``Host`` must name the loopback too (a DNS-rebinding page cannot reach the API);
every failure is a JSON list of P0xx diagnostics; nothing is written to disk.
"""

from __future__ import annotations

import json
import sys
import traceback
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler
from importlib import resources
from typing import Any, ClassVar
from urllib.parse import urlsplit

from .app import POST_ROUTES, Playground
from .codes import Problem, problem

__all__ = ["ASSETS", "Handler"]

JSON = dict[str, Any]
ASSETS = {
    "/": ("index.html", "text/html; charset=utf-8"),
    "/static/playground.js": ("playground.js", "text/javascript; charset=utf-8"),
    "/static/editor.js": ("editor.js", "text/javascript; charset=utf-8"),
    "/static/pictures.js": ("pictures.js", "text/javascript; charset=utf-8"),
    "/static/playground.css": ("playground.css", "text/css; charset=utf-8"),
    "/static/favicon.svg": ("favicon.svg", "image/svg+xml"),
}
_CSP = (
    "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; "
    "connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'"
)
_LOOPBACK = ("127.0.0.1", "localhost", "[::1]")


class Handler(BaseHTTPRequestHandler):
    """One request; ``playground`` is set on the subclass the server is made with."""

    playground: ClassVar[Playground]
    quiet: ClassVar[bool] = True
    protocol_version = "HTTP/1.1"
    server_version = "sadsl-serve"

    # -- plumbing ------------------------------------------------------------------------

    def log_message(self, format: str, *args: Any) -> None:
        if not self.quiet:
            super().log_message(format, *args)

    def _send(
        self, status: int, body: bytes, ctype: str, extra: dict[str, str] | None = None
    ) -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Content-Security-Policy", _CSP)
        self.send_header("X-Content-Type-Options", "nosniff")
        self.send_header("Cache-Control", "no-store")
        for key, value in (extra or {}).items():
            self.send_header(key, value)
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, status: int, data: JSON) -> None:
        self._send(status, _dumps(data).encode("utf-8"), "application/json")

    def _problem(self, exc: Problem) -> None:
        self.close_connection = True  # a refused request's body may be unread
        self._json(exc.status, {"ok": False, "diagnostics": [exc.diagnostic.to_dict()]})

    def _host_ok(self) -> bool:
        """On a loopback address, the Host header must name the loopback (DNS rebinding)."""
        address = self.server.server_address
        bound = str(address[0]) if isinstance(address, tuple) else str(address)
        if bound not in ("127.0.0.1", "::1", "localhost"):
            return True
        host = (self.headers.get("Host") or "").lower()
        name = host[: host.find("]") + 1] if host.startswith("[") else host.split(":")[0]
        return name in _LOOPBACK

    def _body(self) -> JSON:
        origin = self.headers.get("Origin")
        host = self.headers.get("Host")
        if not origin or not host or origin != f"http://{host}":
            raise Problem("P004", f"a POST from origin {origin!r} is refused")
        if self.headers.get("Transfer-Encoding"):
            raise Problem("P002", "a request body must have a Content-Length")
        try:
            length = int(self.headers.get("Content-Length") or "")
        except ValueError:
            raise Problem("P002", "a request body must have a Content-Length") from None
        cap = self.playground.max_body
        if length < 0 or length > cap:  # refused unread (the connection is closed)
            raise Problem("P001", f"the request body has {length} bytes; the limit is {cap}")
        raw = self.rfile.read(length)
        try:
            data = json.loads(raw.decode("utf-8"))
        except (UnicodeDecodeError, ValueError):
            raise Problem("P002", "the request body is not JSON text") from None
        if not isinstance(data, dict):
            raise Problem("P002", "the request body must be a JSON object")
        return data

    def _guarded(self, work: Any) -> None:
        try:
            if not self._host_ok():
                raise Problem("P004", f"the Host {self.headers.get('Host')!r} is refused")
            work()
        except Problem as exc:
            self._problem(exc)
        except (BrokenPipeError, ConnectionResetError):
            self.close_connection = True
        except Exception:  # never a traceback in the page: on the console, with a code
            traceback.print_exc(file=sys.stderr)
            self._json(
                500, {"ok": False, "diagnostics": [problem("P009", "internal error").to_dict()]}
            )

    # -- GET -----------------------------------------------------------------------------

    def do_GET(self) -> None:
        self._guarded(self._get)

    do_HEAD = do_GET

    def _get(self) -> None:
        path = urlsplit(self.path).path
        if path == "/api/files":
            self._json(200, self.playground.listing())
            return
        asset = ASSETS.get(path)
        if asset is None:
            raise Problem("P008", f"no page {path!r} here")
        data = resources.files("sadsl.serve").joinpath("static", asset[0]).read_bytes()
        self._send(200, data, asset[1])

    # -- POST ----------------------------------------------------------------------------

    def do_POST(self) -> None:
        self._guarded(self._post)

    def _post(self) -> None:
        route = POST_ROUTES.get(urlsplit(self.path).path)
        if route is None:
            raise Problem("P008", f"no endpoint {self.path!r} here")
        body = self._body()
        pg = self.playground
        if route == "open":
            self._json(200, pg.open_file(body))
        elif route == "train":
            self._train(body)
        elif route == "export":
            self._export(pg.job("export", body))
        else:
            self._json(200, pg.job(route, body))

    def _export(self, result: JSON) -> None:
        if not result.get("ok"):
            self._json(200, result)
            return
        name = result["filename"]
        self._send(
            200,
            result["data"],
            "application/octet-stream",
            {"Content-Disposition": f'attachment; filename="{name}"', "X-Filename": name},
        )

    def _train(self, body: JSON) -> None:
        stream = self.playground.train(body)
        try:
            self.send_response(HTTPStatus.OK)
            self.send_header("Content-Type", "text/event-stream")
            self.send_header("Cache-Control", "no-store")
            self.send_header("Content-Security-Policy", _CSP)
            self.send_header("Connection", "close")
            self.end_headers()
            self.close_connection = True
            for kind, data in stream.events():
                if kind == "tick":
                    self.wfile.write(b": alive\n\n")
                else:
                    name = "points" if kind == "event" else kind
                    self.wfile.write(f"event: {name}\ndata: {_dumps(data)}\n\n".encode())
                self.wfile.flush()
        finally:
            stream.close()


def _finite(value: Any) -> Any:
    """``value`` with every infinite or NaN float written as ``"inf"``, ``"-inf"`` or
    ``"nan"`` (JSON has no such numbers; eta is infinite on the rejecting sink)."""
    if isinstance(value, float) and value != value:
        return "nan"
    if isinstance(value, float) and value in (float("inf"), float("-inf")):
        return "inf" if value > 0 else "-inf"
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


def _dumps(data: JSON) -> str:
    return json.dumps(_finite(data), allow_nan=False)
