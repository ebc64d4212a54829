"""The documentation site's sources: every public name documented, every example a gallery
page with a figure, the gallery sections in order.

The build itself (``sphinx-build -W``) and the browser check of the built site
(``docs/check_site.py``) run in ``.ci/run`` after the tests; these tests catch what a
contributor forgets before that: a new public name without an API entry, an example without
a sphinx-gallery title, a section the gallery does not list.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import vislight as vl

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
EXAMPLES = ROOT / "examples"
SCRIPTS = sorted(EXAMPLES.glob("*/*.py"))


def autosummary_names(rst: str) -> set[str]:
    """The names listed under the ``.. autosummary::`` directives of an reST page."""
    names: set[str] = set()
    for block in re.split(r"\n\.\. ", "\n" + rst):
        if not block.startswith("autosummary::"):
            continue
        for line in block.splitlines()[1:]:
            item = line.strip()
            if item and not item.startswith(":") and line.startswith("   "):
                names.add(item)
    return names


def test_every_public_name_has_an_api_entry():
    listed = autosummary_names((DOCS / "api.rst").read_text())
    missing = sorted(set(vl.__all__) - listed)
    assert not missing, f"docs/api.rst lacks these public names: {missing}"
    stale = sorted(listed - set(vl.__all__))
    assert not stale, f"docs/api.rst lists names that vislight no longer exports: {stale}"


def test_the_public_modules_are_documented():
    rst = (DOCS / "api.rst").read_text()
    for module in ("vislight.apps.teach", "vislight.apps.study", "vislight.renderers"):
        assert f".. automodule:: {module}" in rst, module


def test_autosummary_reader_sees_a_missing_name():
    """The reader above is what the first test relies on: it must not see everything."""
    rst = ".. autosummary::\n   :toctree: generated/\n\n   shade\n   Lighting\n\nText\n"
    assert autosummary_names(rst) == {"shade", "Lighting"}


def gallery_sections() -> list[str]:
    """The sections docs/conf.py gives sphinx-gallery, in order."""
    tree = ast.parse((DOCS / "conf.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values, strict=True):
                if isinstance(key, ast.Constant) and key.value == "subsection_order":
                    names = value.generators[0].iter  # [f"../examples/{name}" for name in (...)]
                    return [elt.value for elt in names.elts]
    raise AssertionError("docs/conf.py has no subsection_order")


def test_every_example_folder_is_a_listed_gallery_section():
    folders = sorted(p.name for p in EXAMPLES.iterdir() if p.is_dir() and p.name[0] not in "._")
    assert sorted(gallery_sections()) == folders
    for folder in folders:
        header = EXAMPLES / folder / "GALLERY_HEADER.rst"
        assert header.is_file(), f"{folder} has no GALLERY_HEADER.rst"
        lines = header.read_text().splitlines()
        assert set(lines[1]) == {"-"} and len(lines[1]) >= len(lines[0]), header
    assert (EXAMPLES / "GALLERY_HEADER.rst").is_file()
    assert not list(EXAMPLES.glob("*.py")), "examples belong in a section folder"


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_example_is_a_gallery_page(script):
    """A title sphinx-gallery can read, prose between code cells, and no exit on success."""
    source = script.read_text()
    docstring = ast.get_docstring(ast.parse(source), clean=False)
    assert docstring, f"{script.name}: no module docstring"
    title, underline = docstring.splitlines()[:2]
    assert title.strip() and set(underline) == {"="} and len(underline) >= len(title), (
        f"{script.name}: the docstring must start with an reST title"
    )
    cells = re.findall(r"^# %%\n((?:#.*\n)+)", source, flags=re.M)
    assert len(cells) >= 2, f"{script.name}: needs prose between its code cells (# %%)"
    assert "sys.exit(teach.run_example(main, None))" not in source, (
        f"{script.name}: exit only on failure, or sphinx-gallery stops at SystemExit(0)"
    )
    assert "__doc__" not in source, f"{script.name}: sphinx-gallery runs the code without it"


def _toctree_entries(page: str) -> list[str]:
    """The documents a Markdown page's toctrees list (``Title <doc>`` or ``doc``)."""
    text = (DOCS / f"{page}.md").read_text()
    lines = "\n".join(re.findall(r"```\{toctree\}(.*?)```", text, flags=re.S)).splitlines()
    entries = [re.sub(r"^.*<(.*)>$", r"\1", x.strip()) for x in lines]
    return [x for x in entries if x and not x.startswith(":")]


def test_every_guide_page_is_in_the_site():
    # the top bar (index.md's toctree) holds short section labels; each section page
    # (getting-started, user-guide, development) lists its pages
    top = _toctree_entries("index")
    assert {"getting-started", "user-guide", "api", "development"} <= set(top)
    listed = set(top)
    for section in top:
        if (DOCS / f"{section}.md").exists():
            listed |= set(_toctree_entries(section))
    pages = {p.stem for p in DOCS.glob("*.md")} - {"index"}
    missing = sorted(pages - listed)
    assert not missing, f"no toctree of the site lists: {missing}"


def test_the_top_bar_has_short_labels():
    # PyVista's: Getting Started, User Guide, Examples, API Reference (one row)
    text = (DOCS / "index.md").read_text()
    labels = re.findall(r"^(.+?) <[^>]+>$", text, flags=re.M)
    assert labels[:4] == ["Getting Started", "User Guide", "Examples", "API Reference"]
    assert all(len(x) <= 16 for x in labels), labels


def test_the_site_check_reads_a_pages_anchors_from_its_html(tmp_path):
    """``docs/check_site.py`` takes a page's anchors from its HTML: ids and legacy names,
    not the text of other attributes, and none an empty value."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("check_site", DOCS / "check_site.py")
    check_site = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(check_site)
    page = tmp_path / "page.html"
    page.write_text(
        '<html><body><section id="usage"><h2 id="usage-two">x</h2></section>'
        '<a name="legacy"></a><a href="#not-an-anchor" title="id">y</a><p id="">z</p>'
        "</body></html>",
        encoding="utf-8",
    )
    assert check_site._anchors_of(page) == {"usage", "usage-two", "legacy"}
