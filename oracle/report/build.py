"""Write the pages of a report folder: index.html and one NAME.html per scene."""

from __future__ import annotations

from pathlib import Path

from oracle.report.data import load
from oracle.report.index_page import index_page
from oracle.report.scene_page import scene_page
from vpt_common.atomic_write import write_text_atomic


def build_report(root: Path) -> list[Path]:
    """Pages built only from the files in ``root``; returns their paths, the index first."""
    data = load(root)
    pages = [Path(root) / "index.html"]
    write_text_atomic(pages[0], index_page(data))
    for name in data.scene_names():
        path = Path(root) / f"{name}.html"
        write_text_atomic(path, scene_page(data, name))
        pages.append(path)
    return pages
