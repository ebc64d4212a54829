"""sphinx-gallery hooks for vislight's examples.

Each example is a script that writes its figure(s) as PNG files into the current folder
(``teach.finish``), exactly as a reader running it does. sphinx-gallery runs the scripts
with the example's own folder as the current folder; :func:`png_scraper` moves every PNG
that a code block wrote there into the gallery's image slots, so the source tree stays
clean and each figure appears under the block that made it.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

#: Each example's arguments in the gallery: the scripts' defaults, MSAA on.
ARGV: dict[str, list[str]] = {}


def reset_argv(gallery_conf: dict[str, Any], script_vars: dict[str, Any]) -> list[str]:
    """The command line an example gets in the gallery (its defaults unless listed above)."""
    return list(ARGV.get(Path(script_vars["src_file"]).stem, []))


def png_scraper(block: Any, block_vars: dict[str, Any], gallery_conf: dict[str, Any]) -> str:
    """Collect the PNGs a block wrote into the example's folder and show them.

    Returns the reST that sphinx-gallery places under the block.
    """
    from sphinx_gallery.scrapers import figure_rst

    folder = Path(block_vars["src_file"]).parent
    seen: set[Path] = block_vars.setdefault("vislight_seen_pngs", set())
    written = sorted(
        (p for p in folder.glob("*.png") if p not in seen), key=lambda p: p.stat().st_mtime
    )
    image_paths = []
    images = block_vars["image_path_iterator"]
    for png, target in zip(written, images, strict=False):
        shutil.move(str(png), target)
        image_paths.append(target)
    return figure_rst(image_paths, gallery_conf["src_dir"])
