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
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1320px; padding: 0 1em;
       color: #222; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 1.8em; border-bottom: 1px solid #ccc; }
h3 { font-size: 1.05em; margin-top: 1.2em; }
table { border-collapse: collapse; font-size: 0.8em; margin: 0.6em 0; max-width: 100%; }
th, td { border: 1px solid #ccc; padding: 2px 6px; text-align: right; overflow-wrap: break-word; }
th { background: #f2f2f2; font-weight: 600; vertical-align: bottom; }
td:first-child, th:first-child { text-align: left; }
.table { max-width: 100%; } .text td { text-align: left; } img { max-width: 100%; height: auto; }
p.note { color: #444; font-size: 0.9em; max-width: 75em; }
"""

Item = str | pd.DataFrame | Path | tuple[str, pd.DataFrame]


def image_tag(path: str | Path, alt: str = "") -> str:
    """An ``<img>`` with the PNG inlined."""
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


def table_tag(df: pd.DataFrame, float_format: str = "{:.4g}") -> str:
    """An HTML table of ``df`` (numbers with 4 significant digits) that wraps its cells
    rather than scrolling sideways."""
    body = df.to_html(index=False, na_rep="", border=0, escape=True,
                      float_format=lambda v: float_format.format(v))
    text = not any(pd.api.types.is_numeric_dtype(df[c]) for c in df.columns)  # words: left
    return f'<div class="table{" text" if text else ""}">{body}</div>'


def write_html(path: str | Path, title: str, sections: Sequence[tuple[str, Sequence[Item]]]) -> Path:
    """Write the page.

    Parameters
    ----------
    path : str or Path
        HTML file to write.
    title : str
        Page title.
    sections : sequence of (heading, items)
        Each item is text (a paragraph, escaped), a DataFrame (a table), a ``Path`` to a PNG,
        or a ``(heading, DataFrame)`` pair (a sub-heading over its table).
    """
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>",
             f"<style>{STYLE}</style></head><body><h1>{html.escape(title)}</h1>"]
    for heading, items in sections:
        parts.append(f"<h2>{html.escape(heading)}</h2>")
        for item in items:
            if isinstance(item, tuple):
                parts.append(f"<h3>{html.escape(item[0])}</h3>")
                parts.append(table_tag(item[1]))
            elif isinstance(item, pd.DataFrame):
                parts.append(table_tag(item))
            elif isinstance(item, Path):
                parts.append(f"<p>{image_tag(item, item.stem)}</p>")
            else:
                parts.append(f"<p class='note'>{html.escape(str(item))}</p>")
    parts.append("</body></html>")
    path = Path(path)
    path.write_text("\n".join(parts), encoding="utf-8")
    return path
