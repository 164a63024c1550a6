"""``sadsl serve``: a live playground in the browser for writing specs and tasks.

An editor with diagnostics as you type, the automaton as ``sadsl viz`` draws it, Phi
heatmaps, p*, training with a live exact learning curve, and the CLI's exports; served on
127.0.0.1 by the standard library's HTTP server, each computation in a worker process with
a time and a memory limit (docs/playground.md).
"""

from .server import make_server, serve, url_of
from .worker import Limits

__all__ = ["Limits", "make_server", "serve", "url_of"]
