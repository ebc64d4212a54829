"""Check the built documentation site in a real browser (headless Chromium).

Run after ``sphinx-build``::

    python docs/check_site.py docs/_build/html

It fails (exit status 1, one line per problem) when:

- a public name of :mod:`vislight` (``vislight.__all__``) has no entry in the site's
  ``objects.inv``;
- an example of ``examples/`` has no gallery page, or its page shows no figure;
- a gallery figure shows no light (:func:`vislight.apps.teach.lightcheck.light_problems`:
  its best rendered panel has under 10% of its pixels lit; a light put out by a caster
  around it, as a marker sphere that casts shadows, gives about 0 to 3%);
- a page of the index, the gallery (every example) or the API (one page per public name)
  shows a broken image, links to a local page or file that does not exist, links to an
  anchor that the target page's HTML lacks, or fails to load one of its own resources.

External links (``http(s)://``) are listed but not fetched: the machines that build the site
reach no web. Chromium is Debian's (``/usr/bin/chromium``), driven by Playwright without a
browser download.
"""

from __future__ import annotations

import argparse
import sys
import zlib
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlparse

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM = "/usr/bin/chromium"


def inventory_names(html: Path) -> set[str]:
    """The object names of a Sphinx ``objects.inv``."""
    raw = (html / "objects.inv").read_bytes()
    header_end = 0
    for _ in range(4):  # four header lines, then the zlib stream
        header_end = raw.index(b"\n", header_end) + 1
    body = zlib.decompress(raw[header_end:]).decode()
    return {line.split(" ", 1)[0] for line in body.splitlines() if line}


def examples() -> list[Path]:
    """Every example script, by gallery section."""
    return sorted(p for p in (ROOT / "examples").glob("*/*.py") if not p.name.startswith("_"))


def static_problems(html: Path) -> list[str]:
    """What the built files alone show: missing API entries, examples without figures."""
    import vislight

    problems = []
    names = inventory_names(html)
    for name in vislight.__all__:
        if f"vislight.{name}" not in names:
            problems.append(f"api: vislight.{name} has no entry in objects.inv")
    for script in examples():
        page = html / "auto_examples" / script.parent.name / f"{script.stem}.html"
        if not page.is_file():
            problems.append(f"gallery: {script.relative_to(ROOT)} has no page ({page.name})")
        elif "sphx-glr-single-img" not in page.read_text() and "sphx-glr-multi-img" not in (
            page.read_text()
        ):
            problems.append(f"gallery: {script.relative_to(ROOT)} shows no figure")
    figures = {str(s.relative_to(ROOT)): gallery_images(html, s) for s in examples()}
    problems += light_problems(figures)
    return problems


def gallery_images(html: Path, script: Path) -> list[Path]:
    """The figures sphinx-gallery made of an example (``_images/sphx_glr_NAME_001.png``...;
    not the thumbnails)."""
    return sorted((html / "_images").glob(f"sphx_glr_{script.stem}_[0-9][0-9][0-9].png"))


def light_problems(images: dict[str, list[Path]]) -> list[str]:
    """One line per figure that shows no light; ``images`` maps an example's name to its
    figures (:func:`gallery_images`)."""
    from vislight.apps.teach.lightcheck import light_problems as problems_of

    out = []
    for name, pngs in sorted(images.items()):
        for png in pngs:
            out += [f"gallery: {name}: {problem}" for problem in problems_of(png)]
    return out


def pages_to_open(html: Path) -> list[Path]:
    """The index, the gallery and each example, and the API pages."""
    pages = [html / "index.html", html / "auto_examples" / "index.html", html / "api.html"]
    pages += sorted((html / "auto_examples").glob("*/*.html"))
    pages += sorted((html / "generated").glob("vislight.*.html"))
    return [p for p in pages if p.name != "sg_execution_times.html"]


_PAGE_SCRIPT = """() => ({
  images: Array.from(document.images).map(i => ({src: i.currentSrc || i.src,
                                                  ok: i.complete && i.naturalWidth > 0})),
  links: Array.from(document.querySelectorAll('a[href]')).map(a => a.href),
})"""


def browser_problems(html: Path) -> tuple[list[str], int, int]:
    """Open each page in headless Chromium; returns (problems, pages, external links)."""
    from playwright.sync_api import sync_playwright

    problems: list[str] = []
    external: set[str] = set()
    anchors: dict[Path, set[str]] = {}
    pages = pages_to_open(html)
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        page = browser.new_page()
        failed: list[str] = []
        page.on("requestfailed", lambda r: failed.append(r.url))
        for path in pages:
            failed.clear()
            rel = path.relative_to(html)
            page.goto(path.as_uri(), wait_until="load", timeout=30_000)
            found = page.evaluate(_PAGE_SCRIPT)
            for image in found["images"]:
                if not image["ok"]:
                    problems.append(f"{rel}: broken image {image['src']}")
            for url in failed:
                if url.startswith("file:"):
                    problems.append(f"{rel}: resource failed to load: {url}")
            for href in found["links"]:
                target = urlparse(href)
                if target.scheme in ("http", "https", "mailto"):
                    external.add(href)
                    continue
                if target.scheme != "file":
                    continue
                file = Path(unquote(target.path))
                if not file.exists():
                    problems.append(f"{rel}: link to a missing file {file}")
                elif target.fragment and file.suffix == ".html":
                    if file not in anchors:
                        anchors[file] = _anchors_of(file)
                    if unquote(target.fragment) not in anchors[file]:
                        problems.append(f"{rel}: link to a missing anchor {href}")
        browser.close()
    return problems, len(pages), len(external)


class _Anchors(HTMLParser):
    """The ids (and legacy names) of a page's elements, as its HTML defines them."""

    def __init__(self) -> None:
        super().__init__()
        self.found: set[str] = set()

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        for key, value in attrs:
            if key in ("id", "name") and value:
                self.found.add(value)


def _anchors_of(file: Path) -> set[str]:
    """The ids (and legacy names) that a page defines: read from its HTML, not opened in
    the browser (a site links to hundreds of anchors; Sphinx writes every id into the
    page, and an anchor only a script would add counts as missing)."""
    parser = _Anchors()
    parser.feed(file.read_text(encoding="utf-8", errors="replace"))
    return parser.found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("html", type=Path, help="the built site (sphinx-build's output folder)")
    args = parser.parse_args(argv)
    args.html = args.html.resolve()
    if not (args.html / "index.html").is_file():
        print(f"check_site: error: no built site at {args.html} (index.html missing)")
        return 2
    problems = static_problems(args.html)
    found, pages, external = browser_problems(args.html)
    problems += found
    for problem in problems:
        print(f"check_site: {problem}")
    print(
        f"check_site: {pages} pages opened in Chromium, {len(problems)} problems, "
        f"{external} external links not fetched"
    )
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
