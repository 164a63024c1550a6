"""Start the playground: a threaded HTTP server on one address, its workers ready."""

from __future__ import annotations

import socket
import sys
import threading
from http.server import ThreadingHTTPServer

from .app import Playground
from .files import FileSet
from .handler import Handler
from .worker import Limits, warm_up

__all__ = ["LOOPBACK", "make_server", "serve", "url_of"]

LOOPBACK = ("127.0.0.1", "::1", "localhost")


class _Server(ThreadingHTTPServer):
    daemon_threads = True
    allow_reuse_address = True


class _Server6(_Server):
    address_family = socket.AF_INET6


def make_server(
    paths: list[str],
    *,
    host: str = "127.0.0.1",
    port: int = 8765,
    limits: Limits | None = None,
    max_body: int | None = None,
    bundled: bool = True,
    quiet: bool = True,
) -> ThreadingHTTPServer:
    """A server (not yet serving) for the files ``paths`` (files or folders) and, with
    ``bundled``, sadsl's bundled specs; ``port=0`` picks a free port."""
    from ..rl.tasks import specs_dir

    playground = Playground(
        FileSet(paths, bundled=specs_dir() if bundled else None), limits or Limits()
    )
    if max_body is not None:
        playground.max_body = max_body
    handler = type("PlaygroundHandler", (Handler,), {"playground": playground, "quiet": quiet})
    server_class: type[_Server] = _Server6 if ":" in host else _Server
    return server_class((host, port), handler)


def url_of(server: ThreadingHTTPServer) -> str:
    """The page's address, e.g. ``http://127.0.0.1:8765/``."""
    host, port = str(server.server_address[0]), int(server.server_address[1])
    shown = f"[{host}]" if ":" in host else host
    return f"http://{shown}:{port}/"


def serve(server: ThreadingHTTPServer, *, open_browser: bool = False) -> None:
    """Serve until interrupted; start the workers' fork server first (so the first
    keystroke is answered warm), and open the page in a browser if asked."""
    warm_up()
    host = str(server.server_address[0])
    if host not in LOOPBACK:
        print(
            f"warning: listening on {host}: anyone who can reach this "
            "address can use the playground (and run jobs on this machine)",
            file=sys.stderr,
        )
    print(f"sadsl playground on {url_of(server)} (Ctrl-C stops it)", file=sys.stderr)
    if open_browser:
        import webbrowser

        threading.Thread(target=webbrowser.open, args=(url_of(server),), daemon=True).start()
    try:
        server.serve_forever()
    finally:
        server.server_close()
