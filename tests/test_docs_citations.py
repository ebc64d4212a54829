"""Every ``docs/model.md, "Section"`` the code cites names a heading of docs/model.md.

The contract is cited by its real path and section; a section renamed or removed in the
document, or a citation of one that never existed, fails here with the file and the name.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "docs" / "model.md"
#: ``docs/model.md, "Section"`` (the comma optional); the name may wrap onto a comment
#: line (``#`` / ``#:``).
CITATION = re.compile(r'docs/model\.md,?\s+(?:#:?\s+)?"([^"]+)"')
SOURCES = [
    p
    for d in ("vislight", "tests", "examples", "benchmarks")
    for p in sorted((ROOT / d).rglob("*.py"))
    if p != Path(__file__).resolve()
]


def headings(text: str) -> set[str]:
    """Markdown headings (outside code fences), and their part before ``:`` or `` (``."""
    names: set[str] = set()
    fenced = False
    for line in text.splitlines():
        if line.startswith("```"):
            fenced = not fenced
        m = None if fenced else re.match(r"#{1,6}\s+(.+?)\s*$", line)
        if m:
            title = m.group(1)
            names.add(title)
            names.add(re.split(r":| \(", title, maxsplit=1)[0])
    return names


def citations(text: str) -> list[str]:
    """The section names cited in ``text``, whitespace (line wraps) collapsed."""
    return [" ".join(re.sub(r"#:?", " ", m.group(1)).split()) for m in CITATION.finditer(text)]


def test_headings_and_citations_are_read_as_written():
    text = "# A\n## Hard cases: defined\n```\n# not a heading\n```\n### Depth\n"
    assert headings(text) == {"A", "Hard cases: defined", "Hard cases", "Depth"}
    cited = (
        'see (docs/model.md, "Normals under a\n    #: model-view matrix") and docs/model.md, "X"'
    )
    assert citations(cited) == ["Normals under a model-view matrix", "X"]


def test_the_code_cites_the_contract_by_section():
    """Citations exist at all (the pattern is not silently matching nothing)."""
    found = [name for p in SOURCES for name in citations(p.read_text(encoding="utf-8"))]
    assert len(found) > 50
    assert not [p for p in SOURCES if "MODEL.md" in p.read_text(encoding="utf-8")]


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_cited_section_exists(path):
    known = headings(MODEL.read_text(encoding="utf-8"))
    missing = [n for n in citations(path.read_text(encoding="utf-8")) if n not in known]
    assert not missing, f"{path.relative_to(ROOT)} cites sections docs/model.md lacks: {missing}"
