"""Regenerate docs/img/playground.png: the playground on specs/sequential.toml, location q1's
heatmap shown and a 3000-episode training run (numba engine) plotted.

    python docs/img/playground.py            # from the repository root; needs .[serve,test]

Drives Debian's ``chromium`` (``/usr/bin/chromium``, or $SADSL_CHROMIUM) with Playwright.
"""

from __future__ import annotations

import os
import sys
import tempfile
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))  # serving.py: the browser tests' Chromium
OUT = ROOT / "docs" / "img" / "playground.png"


def main() -> int:
    from playwright.sync_api import sync_playwright
    from serving import ARGS, CHROMIUM

    from sadsl.serve import make_server, url_of
    from sadsl.serve.worker import warm_up

    os.chdir(ROOT)
    server = make_server(["specs/sequential.toml", "specs/reach.toml"], port=0)
    warm_up()
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        with tempfile.TemporaryDirectory() as profile, sync_playwright() as p:
            context = p.chromium.launch_persistent_context(
                profile,
                executable_path=CHROMIUM,
                args=ARGS,
                headless=True,
                viewport={"width": 1400, "height": 1180},
                bypass_csp=True,
            )
            page = context.new_page()
            page.goto(url_of(server))
            page.wait_for_selector("#automaton svg")
            page.locator("#automaton g.node[data-location='q1']").click()
            page.wait_for_selector("#phi svg.heatmap")
            page.fill("#episodes", "3000")
            page.click("#train")
            page.wait_for_function(
                "/final exact acceptance/.test(document.querySelector('#train-status').textContent)",
                timeout=120_000,
            )
            page.evaluate("document.querySelector('#status').textContent = ''")
            page.screenshot(path=str(OUT))
            context.close()
    finally:
        server.shutdown()
        server.server_close()
    print(f"wrote {OUT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
