"""The lab in a real browser: control change -> updated image, and the server's memory.

``vislight lab`` runs in a subprocess on 127.0.0.1; headless Chromium (Debian's,
through Playwright) opens it with ``?size=1024x768``, so each view renders
1024x768 pixels on the server (EGL, Mesa llvmpipe) and is streamed as JPEG.

1. **Latency**: in the page, ``performance.now()`` is taken, the state's
   ``shininess`` is set (what moving the slider does), and the time is taken
   again when the view's ``<img>`` has a new source and it has decoded. The
   variants are measured in rounds, alternating (one change of each per
   round), after a warm-up; each figure is the median over the rounds, and the
   ratios are of those medians:

   - ``shader``: one view, vislight's GLSL;
   - ``vtk``: one view, VTK's built-in pipeline;
   - ``shader, side by side``: two views (``compare=model``), each 1024x768.

   Each change waits until the previous one's follow-up work (ΔE to the exact
   sphere) is done, so a change meets a server with nothing left to do.
2. **Memory**: the server's resident set size (``/proc/PID/status`` VmRSS)
   with 0 to 5 pages open (each a new browser page at 1024x768), and the
   latency on the first page with all 5 open (every image goes to every page).

Run ``python benchmarks/bench_lab.py`` (``--quick``: fewer rounds; ``--json FILE``
keeps the numbers).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SIZE = "1024x768"

MEASURE = """
async ([key, value]) => {
  const img = document.querySelector('#view-left img');
  const before = img.src;
  const t0 = performance.now();
  window.trame.state.set(key, value);
  return await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error('no new image in 30 s')), 30000);
    const check = () => {
      if (img.src !== before) {
        obs.disconnect();
        clearTimeout(timer);
        img.decode().then(() => resolve(performance.now() - t0), () => resolve(
          performance.now() - t0));
      }
    };
    const obs = new MutationObserver(check);
    obs.observe(img, {attributes: true, attributeFilter: ['src']});
  });
}
"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS")


def start(port: int) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen(
        [sys.executable, "-m", "vislight", "lab", "--port", str(port)],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
    )  # fmt: skip
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=1):
                return proc
        except OSError:
            time.sleep(0.3)
    proc.kill()
    raise RuntimeError("vislight lab did not start in 60 s")


def open_page(browser, url: str, query: str):
    page = browser.new_page(viewport={"width": 1500, "height": 1100})
    page.set_default_timeout(30_000)
    page.goto(f"{url}?{query}" if query else url, timeout=60_000)
    page.wait_for_selector("#view-left img", state="attached")
    if query:
        page.wait_for_function("q => window.trame?.state?.get('lab_query') === q", arg=query)
    settle(page)
    return page


def settle(page, quiet_s: float = 0.5) -> None:
    """Wait until the server's follow-ups (ΔE) are done and no new image comes for ``quiet_s``."""
    page.wait_for_function("() => window.trame?.state?.get('lab_pending') === false")
    page.evaluate(
        """async (quiet) => {
          const img = document.querySelector('#view-left img');
          let last = img.src, since = performance.now();
          while (performance.now() - since < quiet * 1000) {
            await new Promise(r => setTimeout(r, 100));
            if (img.src !== last) { last = img.src; since = performance.now(); }
          }
        }""",
        quiet_s,
    )


def load(page, query: str) -> None:
    """Reload ``page`` at ``?query`` (the page's URL sets the shared state) and settle."""
    page.evaluate("q => { window.history.replaceState(null, '', '?' + q); }", query)
    page.reload()
    page.wait_for_selector("#view-left img", state="attached")
    page.wait_for_function("q => window.trame?.state?.get('lab_query') === q", arg=query)
    settle(page)


def latency(page, value: float) -> float:
    ms = page.evaluate(MEASURE, ["shininess", value])
    settle(page)
    return float(ms)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="3 rounds instead of 12")
    parser.add_argument("--json", default=None, help="write the numbers to this file")
    args = parser.parse_args(argv)
    from playwright.sync_api import sync_playwright

    from vislight.apps.lab.state import LabState

    chromium = shutil.which("chromium") or "/usr/bin/chromium"
    rounds = 3 if args.quick else 12
    port = free_port()
    proc = start(port)
    url = f"http://127.0.0.1:{port}/"
    out: dict = {"machine": f"{platform.machine()}, {os.cpu_count()} cores",
                 "size": SIZE, "rounds": rounds}  # fmt: skip
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
            rss = {"0 pages": rss_mb(proc.pid)}
            variants = {  # as the page writes them (the lab's own order)
                name: LabState.from_query(q).to_query()
                for name, q in (
                    ("shader", f"size={SIZE}"),
                    ("vtk", f"size={SIZE}&backend=vtk"),
                    ("shader, side by side", f"size={SIZE}&compare=model"),
                )
            }
            page = open_page(browser, url, variants["shader"])
            rss["1 page"] = rss_mb(proc.pid)
            times: dict[str, list[float]] = {k: [] for k in variants}
            values = [8.0, 64.0]
            for _ in range(2):  # warm-up: shaders compiled, caches filled
                for query in variants.values():
                    load(page, query)
                    latency(page, values[0])
                    latency(page, values[1])
            for r in range(rounds):
                for name, query in variants.items():
                    load(page, query)
                    times[name].append(latency(page, values[r % 2]))
            medians = {k: statistics.median(v) for k, v in times.items()}
            out["latency_ms"] = {
                k: {"median": medians[k], "min": min(v), "max": max(v), "ratio": medians[k]
                    / medians["shader"]}
                for k, v in times.items()
            }  # fmt: skip
            # memory with 5 open pages (the state back to one shader view)
            load(page, variants["shader"])
            pages = [page]
            for n in range(2, 6):
                pages.append(open_page(browser, url, ""))
                rss[f"{n} pages"] = rss_mb(proc.pid)
            five = [latency(page, values[r % 2]) for r in range(rounds)]
            out["latency_ms"]["shader, 5 pages open"] = {
                "median": statistics.median(five), "min": min(five), "max": max(five),
                "ratio": statistics.median(five) / medians["shader"],
            }  # fmt: skip
            out["rss_mb"] = rss
            for pg in pages:
                pg.close()
            browser.close()
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
    print(f"vislight lab at {SIZE} per view, {out['machine']}, median of {rounds} rounds")
    print("| variant | control change -> image (ms) | min | max | ratio |")
    print("| --- | --- | --- | --- | --- |")
    for name, t in out["latency_ms"].items():
        print(f"| {name} | {t['median']:.0f} | {t['min']:.0f} | {t['max']:.0f} | "
              f"{t['ratio']:.2f} |")  # fmt: skip
    print("| pages open | server RSS (MB) |")
    print("| --- | --- |")
    for name, mb in out["rss_mb"].items():
        print(f"| {name} | {mb:.0f} |")
    if args.json:
        from vislight.io.output import write_text

        print("wrote", write_text(args.json, json.dumps(out, indent=2) + "\n"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
