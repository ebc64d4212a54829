"""The lab end to end: ``vislight lab`` on 127.0.0.1, driven by a real headless Chromium.

The server runs in a subprocess on a free port for this module (started and
stopped by the fixture, every wait bounded); Playwright drives Debian's
``/usr/bin/chromium`` (no browser download). Without Chromium the module is
skipped, unless ``VISLIGHT_REQUIRE_BROWSER=1`` (``.ci/run`` sets it and installs
Chromium), where it fails.
"""

from __future__ import annotations

import io
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.timeout(240)

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
STEP = 15_000  # ms: the longest any single wait in the page may take


def _require_browser():
    if CHROMIUM is None or not _has_playwright():
        if os.environ.get("VISLIGHT_REQUIRE_BROWSER") == "1":
            pytest.fail("Chromium and playwright are required (VISLIGHT_REQUIRE_BROWSER=1)")
        pytest.skip("no Chromium or playwright on this machine (.ci/run installs them)")


def _has_playwright() -> bool:
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return False
    return True


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_lab(port: int, *extra: str) -> subprocess.Popen:
    """``vislight lab`` in a subprocess; returns once it answers HTTP (60 s at most)."""
    env = dict(os.environ)
    root = str(Path(__file__).resolve().parents[1])
    env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "")
    proc = subprocess.Popen(
        [sys.executable, "-m", "vislight", "lab", "--host", "127.0.0.1", "--port", str(port),
         *extra],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env, text=True,
    )  # fmt: skip
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"vislight lab exited early:\n{proc.stdout.read()}")
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=1):
                return proc
        except OSError:
            time.sleep(0.3)
    stop_lab(proc)
    raise RuntimeError("vislight lab did not answer within 60 s")


def stop_lab(proc: subprocess.Popen) -> str:
    proc.terminate()
    try:
        out, _ = proc.communicate(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate(timeout=15)
    return out or ""


@pytest.fixture(scope="module")
def lab_url():
    _require_browser()
    port = free_port()
    proc = start_lab(port)
    yield f"http://127.0.0.1:{port}/"
    alive = proc.poll() is None
    log = stop_lab(proc)
    assert alive, f"the server died:\n{log}"  # it must never crash
    # no error of the lab's own (wslink may log a frame sent to a page just closed)
    assert "vislight/" not in log, log


@pytest.fixture(scope="module")
def browser():
    _require_browser()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"], timeout=60_000)
        yield b
        b.close()


class Page:
    """A page of the lab, recording console errors."""

    def __init__(self, browser, url: str, query: str = "") -> None:
        self.page = browser.new_page(viewport={"width": 1280, "height": 900})
        self.page.set_default_timeout(STEP)
        self.errors: list[str] = []
        self.page.on(
            "console", lambda m: self.errors.append(m.text) if m.type == "error" else None
        )
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.goto(url + ("?" + query if query else ""), timeout=30_000)
        self.page.wait_for_selector("#view-left img", state="attached", timeout=30_000)
        if query:  # the page's URL sets the shared state: wait until the server shows it
            from vislight.apps.lab.state import parse_query

            want = parse_query(query)[0].to_query()
            self.wait(lambda: self.state("lab_query") == want, f"the state of ?{query}")
        self.wait(lambda: self.covered() > 0.05, "the scene in the left view")

    def search(self) -> str:
        """The page's URL query as the page has it now (``window.location.search``)."""
        return self.page.evaluate("window.location.search")

    def state(self, key: str):
        return self.page.evaluate(f"window.trame.state.get({key!r})")

    def view(self, side: str = "left") -> np.ndarray:
        from PIL import Image

        png = self.page.locator(f"#view-{side} img").first.screenshot()
        img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.float64) / 255
        return img[:-2]  # the element's box ends a fraction of a pixel below the image

    def covered(self, side: str = "left") -> float:
        img = self.view(side)
        background = np.median(img[:4].reshape(-1, 3), axis=0)
        return float((np.abs(img - background).max(axis=-1) > 0.05).mean())

    def wait(self, check, what: str, timeout: float = STEP / 1000) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if check():
                return
            time.sleep(0.2)
        raise AssertionError(f"timed out waiting for {what}")

    def close(self) -> list[str]:
        self.page.close()
        return self.errors


def bright(img: np.ndarray) -> int:
    """Pixels of the highlight: nearly white."""
    return int((img.min(axis=-1) > 0.8).sum())


def test_page_loads_without_console_errors_and_shows_the_scene(browser, lab_url):
    page = Page(browser, lab_url, "shininess=20")
    assert page.covered() > 0.05  # the sphere covers a good part of the view
    assert page.page.title() == "vislight lab"
    assert page.search() == "?shininess=20"  # the state is in the URL
    assert page.close() == []


def test_url_restores_the_state_and_bad_values_are_named(browser, lab_url):
    page = Page(browser, lab_url, "model=blinn-phong&k=2&shininess=lots&cutoff=500")
    assert page.state("model") == "blinn-phong" and page.state("k") == 2
    text = page.page.locator("#lab-errors").inner_text()
    assert "shininess must be a number, got 'lots'" in text
    assert "cutoff must be <= 90, got '500'" in text
    assert page.covered() > 0.05  # the good parameters are shown
    errors = page.close()
    # the server is still alive and a good link restores its state
    page = Page(browser, lab_url, "model=phong&shininess=4")
    assert page.state("shininess") == 4 and page.state("model") == "phong"
    assert page.page.locator("#lab-errors").count() == 0
    assert errors == [] and page.close() == []


def test_moving_the_shininess_control_shrinks_the_highlight(browser, lab_url):
    page = Page(browser, lab_url, "shininess=4&light=point&position=2,-3,4")
    before = page.view()
    broad = bright(before)
    thumb = page.page.locator("#ctl-shininess .v-slider-thumb")
    thumb.focus()
    thumb.press("End")  # the slider's maximum
    page.wait(lambda: page.state("shininess") >= 256, "shininess at the slider's maximum")
    page.wait(lambda: bright(page.view()) < broad, "the image to update")
    after = page.view()
    assert bright(after) < 0.5 * broad, (bright(after), broad)
    assert "shininess=256" in page.search()
    assert page.close() == []


def test_picked_point_lists_terms_that_sum_to_the_pixel(browser, lab_url):
    page = Page(browser, lab_url, "shininess=16&light=point&position=2,-3,4&global_ambient=0.2")
    box = page.page.locator("#view-left img").first.bounding_box()
    img = page.view()
    # a lit point off the centre of the sphere
    ys, xs = np.nonzero(img.min(axis=-1) > 0.35)
    i = len(xs) // 3
    cx, cy = int(xs[i]), int(ys[i])
    browser_pixel = img[cy, cx]
    page.page.mouse.click(box["x"] + cx + 0.5, box["y"] + cy + 0.5)
    page.wait(lambda: page.state("pick") is not None, "the picked point")
    picked = page.state("pick")
    rows = np.array([row["rgb"] for row in picked["rows"]])
    terms = [row["term"] for row in picked["rows"]]
    assert terms == ["global ambient", "light 1 ambient", "light 1 diffuse", "light 1 specular"]
    assert np.allclose(rows.sum(axis=0), picked["total"], atol=1e-5)
    # the terms sum to the pixel the server drew there, and to what the browser shows
    assert np.abs(np.clip(picked["total"], 0, 1) - picked["pixel"]).max() <= 3 / 255
    assert np.abs(np.array(picked["pixel"]) - browser_pixel).max() <= 12 / 255
    # the page lists the numbers and the formula with them substituted
    table = page.page.locator("#lab-terms").inner_text()
    assert "light 1 specular" in table and f"{picked['total'][0]:.4f}" in table
    formula = page.page.locator(".lab-formula").first.inner_text()
    assert "f_att = 1/(a + b d + c d^2)" in formula and "S = max(r.v, 0)^alpha" in formula
    # n, l, v, r, h are drawn at the point: the view changed around it
    page.wait(lambda: np.abs(page.view() - img).max() > 0.2, "the vectors drawn")
    assert page.close() == []


def test_glsl_panel_names_a_spot_light_once_one_is_added(browser, lab_url):
    page = Page(browser, lab_url, "light=point&light2=none&shininess=30")
    glsl = page.page.locator("#lab-glsl")
    first = glsl.inner_text()
    assert "light 0: point" in first and "spot" not in first
    # a value changes only uniforms: the source stays
    page.page.evaluate("window.trame.state.set('shininess', 12)")
    page.wait(lambda: "shininess=12" in page.search(), "the new shininess")
    assert glsl.inner_text() == first
    # a structural change: add a spot light through the page's control
    page.page.get_by_role("button", name="Light 2").click()  # open its panel
    page.page.locator("#ctl-light2 .v-field").click()
    page.page.get_by_role("option", name="spot", exact=True).click()
    page.wait(lambda: "spot" in glsl.inner_text(), "the GLSL of a spot light")
    text = glsl.inner_text()
    assert "light 1: spot" in text and "f_spot" in text
    assert page.close() == []


def test_side_by_side_views_share_one_camera_and_show_delta_e(browser, lab_url):
    page = Page(browser, lab_url, "compare=interpolation&resolution=10&shininess=60")
    page.wait(lambda: page.covered("right") > 0.05, "the right view")
    page.wait(lambda: "mean" in page.page.locator("#de-right").inner_text(), "ΔE")

    def masks():
        out = []
        for side in ("left", "right"):
            img = page.view(side)
            out.append(np.abs(img - np.median(img[:4].reshape(-1, 3), 0)).max(-1) > 0.05)
        return out

    # one camera: the silhouettes coincide (once the right view has its size and image)
    page.wait(lambda: (lambda m: m[0].shape == m[1].shape and (m[0] ^ m[1]).mean() < 0.02)(
        masks()), "the two views to show one camera")  # fmt: skip
    # Gouraud at resolution 10 misses the highlight Phong catches
    assert bright(page.view("left")) > 10 * max(bright(page.view("right")), 1)
    de = [page.page.locator(f"#de-{s}").inner_text() for s in ("left", "right")]
    mean = [float(t.split("mean ")[1].split(",")[0]) for t in de]
    assert mean[1] > mean[0]  # Gouraud is further from the exact sphere than Phong
    assert page.close() == []
