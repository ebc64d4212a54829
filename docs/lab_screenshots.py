"""Screenshots of the lab for ``docs/lab.md``, taken in headless Chromium.

Starts ``vislight lab`` on a free port of 127.0.0.1, opens each scene's link in
Debian's Chromium (Playwright, no browser download), clicks a surface point where
the figure shows one, and writes ``docs/images/lab/*.png``
(``python docs/lab_screenshots.py [--out DIR]``).
"""

from __future__ import annotations

import argparse
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: name -> (query, click at this fraction of the left view or None, what to capture)
SHOTS = {
    "lab-overview": ("shininess=24&global_ambient=0.15&size=640x480", (0.37, 0.5), "page"),
    "lab-gouraud": (
        "resolution=10&shininess=60&position=1.5,-2.5,2.2&compare=interpolation&size=520x400",
        None,
        "views",
    ),
    "lab-four-alpha": (
        "shininess=20&compare=model&position=0.9,-2,1.5&size=520x400",
        None,
        "views",
    ),
    "lab-four-alpha-grazing": (
        "shininess=20&compare=model&position=-3.5,0.5,1.5&size=520x400",
        None,
        "views",
    ),
    "lab-spot": (
        "mesh=plane&resolution=64&light=spot&position=0,0,3&direction=0.2,0.3,-1"
        "&cutoff=25&exponent=6&attenuation=1,0,0.05&shininess=40&size=640x440",
        (0.5, 0.55),
        "page",
    ),
}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "docs" / "images" / "lab"))
    args = parser.parse_args(argv)
    from playwright.sync_api import sync_playwright

    from vislight.apps.lab.state import LabState
    from vislight.io.output import write_bytes

    Path(args.out).mkdir(parents=True, exist_ok=True)
    port = free_port()
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen(
        [sys.executable, "-m", "vislight", "lab", "--port", str(port)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        for _ in range(200):
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                time.sleep(0.3)
        with sync_playwright() as p:
            chromium = shutil.which("chromium") or "/usr/bin/chromium"
            browser = p.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
            for name, (query, click, what) in SHOTS.items():
                page = browser.new_page(viewport={"width": 1440, "height": 1400})
                page.set_default_timeout(60_000)
                page.goto(f"http://127.0.0.1:{port}/?{query}")
                want = LabState.from_query(query).to_query()
                page.wait_for_function(
                    "q => window.trame?.state?.get('lab_query') === q", arg=want
                )
                page.wait_for_function("() => window.trame.state.get('lab_pending') === false")
                time.sleep(1.5)
                if click is not None:
                    box = page.locator("#view-left img").first.bounding_box()
                    page.mouse.click(box["x"] + click[0] * box["width"],
                                     box["y"] + click[1] * box["height"])  # fmt: skip
                    page.wait_for_function("() => window.trame.state.get('pick') !== null")
                    page.wait_for_function("() => window.trame.state.get('lab_pending') === false")
                    time.sleep(1.5)
                if what == "views":
                    png = page.locator("#lab-views").screenshot()
                else:
                    png = page.screenshot()
                print("wrote", write_bytes(Path(args.out) / f"{name}.png", png))
                page.close()
            browser.close()
    finally:
        proc.terminate()
        proc.wait(timeout=15)
    return 0


if __name__ == "__main__":
    sys.exit(main())
