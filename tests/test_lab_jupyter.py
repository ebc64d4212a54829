"""The lab as Jupyter runs it: started as a task of a running event loop, shown in an iframe.

In a notebook, ``await lab.ui.ready`` starts the trame server as a task of the
kernel's event loop and ``lab.ui`` displays an iframe of ``lab.ui.url``. This
test does the same from ``asyncio.run`` and loads that URL in headless Chromium.
"""

from __future__ import annotations

import asyncio
import io
import sys

import numpy as np
import pytest
from test_lab_browser import CHROMIUM, _require_browser

pytestmark = pytest.mark.timeout(240)


def test_lab_inside_a_running_event_loop_as_in_jupyter(monkeypatch):
    _require_browser()
    from PIL import Image
    from playwright.async_api import async_playwright

    from vislight.apps.lab.app import Lab

    monkeypatch.setattr(sys, "argv", ["ipykernel_launcher"])  # trame reads the command line

    async def notebook() -> float:
        lab = Lab("shininess=8&mesh=torus", size=(240, 180))
        try:
            await asyncio.wait_for(lab.ui.ready, 60)  # what `await lab.ui.ready` does
            url = lab.ui.url  # the iframe's source that `lab.ui` displays
            assert f":{lab.server.port}/" in url
            async with async_playwright() as p:
                browser = await p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
                page = await browser.new_page(viewport={"width": 1100, "height": 800})
                await page.goto(url, timeout=30_000)
                await page.wait_for_function(
                    "() => window.trame?.state?.get('lab_query') === 'mesh=torus&shininess=8'",
                    timeout=30_000,
                )
                await page.wait_for_selector("#view-left img", state="attached")
                covered = 0.0
                for _ in range(50):
                    png = await page.locator("#view-left img").first.screenshot()
                    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), float)[:-2]
                    bg = np.median(img[:4].reshape(-1, 3), axis=0)
                    covered = float((np.abs(img - bg).max(axis=-1) > 12).mean())
                    if covered > 0.03:
                        break
                    await asyncio.sleep(0.3)
                await browser.close()
            return covered
        finally:
            await lab.server.stop()
            lab.close()

    covered = asyncio.run(asyncio.wait_for(notebook(), 180))
    assert covered > 0.03  # the torus is drawn in the notebook's view
