"""A single self-contained HTML page: headings, text, tables and PNG figures embedded as data.

The page needs no other file and no network: figures are inlined as base64 ``data:`` URIs and
the style sheet is in the page.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #222; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 1.8em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; font-size: 0.82em; margin: 0.6em 0; }
th, td { border: 1px solid #ccc; padding: 2px 6px; text-align: right; }
th { background: #f2f2f2; } td:first-child, th:first-child { text-align: left; }
.scroll { overflow-x: auto; } img { max-width: 100%; } p.note { color: #555; font-size: 0.9em; }
"""

Item = str | pd.DataFrame | Path


def image_tag(path: str | Path, alt: str = "") -> str:
    """An ``<img>`` with the PNG inlined."""
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


def table_tag(df: pd.DataFrame, float_format: str = "{:.4g}") -> str:
    """A scrollable HTML table of ``df`` (numbers with 4 significant digits)."""
    body = df.to_html(index=False, na_rep="", border=0, escape=True,
                      float_format=lambda v: float_format.format(v))
    return f'<div class="scroll">{body}</div>'


def write_html(path: str | Path, title: str, sections: Sequence[tuple[str, Sequence[Item]]]) -> Path:
    """Write the page.

    Parameters
    ----------
    path : str or Path
        HTML file to write.
    title : str
        Page title.
    sections : sequence of (heading, items)
        Each item is text (a paragraph, escaped), a DataFrame (a table) or a ``Path`` to a PNG.
    """
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>",
             f"<style>{STYLE}</style></head><body><h1>{html.escape(title)}</h1>"]
    for heading, items in sections:
        parts.append(f"<h2>{html.escape(heading)}</h2>")
        for item in items:
            if isinstance(item, pd.DataFrame):
                parts.append(table_tag(item))
            elif isinstance(item, Path):
                parts.append(f"<p>{image_tag(item, item.stem)}</p>")
            else:
                parts.append(f"<p class='note'>{html.escape(str(item))}</p>")
    parts.append("</body></html>")
    path = Path(path)
    path.write_text("\n".join(parts), encoding="utf-8")
    return path
