"""The page of the report: number formatting, HTML tables, inline images, CSS, the
template of ``index.html`` and the CSV tables."""

from __future__ import annotations

import base64
import csv
import html
import io
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .context import Section

__all__ = [
    "CSS",
    "abs_pct",
    "fixed",
    "fmt",
    "html_table",
    "inline_png",
    "page_html",
    "pct",
    "write_csv",
]

DASH = "&ndash;"


def fmt(v: Any) -> str:
    """A table cell: ``None`` as a dash, booleans as yes/no, floats to 4 significant
    digits (scientific below 1e-3 and from 1e5), dicts and lists as short JSON."""
    if v is None:
        return DASH
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e5):
            return f"{v:.3e}"
        return f"{v:.4g}"
    if isinstance(v, dict | list):
        return html.escape(json.dumps(v)[:80])
    return html.escape(str(v))


def fixed(x: float | None, nd: int = 3) -> str:
    """``x`` with ``nd`` decimals; ``None`` as a dash."""
    return DASH if x is None else f"{x:.{nd}f}"


def pct(x: float | None) -> str:
    """A relative difference as a signed percentage (``+1.2%``); ``None`` as a dash."""
    return DASH if x is None else f"{100 * x:+.1f}%"


def abs_pct(x: float | None) -> str:
    """The magnitude of a relative error as a percentage; ``None``/nan as a dash."""
    return DASH if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * abs(x):.2f}%"


def html_table(rows: list[dict], columns: Sequence[str] | None = None) -> str:
    """An HTML table of ``rows`` (columns: the keys in order of appearance)."""
    if not rows:
        return "<p>(no rows)</p>"
    if columns is None:
        columns = tuple(dict.fromkeys(k for r in rows for k in r))
    head = "".join(f"<th>{html.escape(c)}</th>" for c in columns)

    def cell(v):
        long = isinstance(v, str) and len(v) > 40
        return f"<td class='long'>{fmt(v)}</td>" if long else f"<td>{fmt(v)}</td>"

    body = "".join("<tr>" + "".join(cell(r.get(c)) for c in columns) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def inline_png(path: str | Path) -> str:
    """A PNG file as a ``data:`` URI (the page is self-contained)."""
    return "data:image/png;base64," + base64.b64encode(Path(path).read_bytes()).decode()


CSS = """
body{font-family:system-ui,sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;
color:#222;line-height:1.4}
table{border-collapse:collapse;margin:0.6em 0 1.2em;font-size:0.82em;display:block;
max-width:100%;overflow-x:auto}
th,td{border:1px solid #ccc;padding:3px 6px;text-align:right;vertical-align:top}
td.long{text-align:left;min-width:26em;font-size:0.92em}
th{background:#f0f3f7} td:first-child{text-align:left}
img{max-width:100%;border:1px solid #eee;margin:0.4em 0}
figure{display:inline-block;margin:0.4em;max-width:32%} figcaption{font-size:0.8em}
h2{border-bottom:2px solid #4a6fa5;padding-bottom:0.2em;margin-top:2em}
code{background:#f4f4f4;padding:0 3px}
.failed{color:#a00000;text-align:left} div.failed{border:2px solid #a00000;padding:0 1em}
pre{white-space:pre-wrap;background:#f8f8f8;padding:0.5em}
.meta{color:#666;font-size:0.85em}
"""


def page_html(sections: Sequence[Section], runtime: float, quick: bool, fe: bool) -> str:
    """``index.html``: the title, a line on how it was made [runtime in s], the table of
    contents and every section in order."""
    body = "".join(f"<h2 id='{s.key}'>{s.title}</h2>" + "".join(s.html) for s in sections)
    toc = " &middot; ".join(f"<a href='#{s.key}'>{s.title}</a>" for s in sections)
    return (
        "<!DOCTYPE html><html><head><meta charset='utf-8'>"
        "<title>Kresling modules: bar-hinge vs shell FE vs experiment</title>"
        f"<style>{CSS}</style></head><body>"
        "<h1>Kresling modules: bar-hinge model against shell FE and experiment</h1>"
        f"<p class='meta'>Kaufmann &amp; Li, bistable Kresling modules. Generated in "
        f"{runtime:.1f} s ({'quick' if quick else 'full'} report; shell FE "
        f"{'on' if fe else 'off'}). Every number is in <code>results.json"
        "</code>; tables as CSV beside this page; meshes and deformed shapes in "
        f"<code>vtk/</code>.</p><p>{toc}</p>{body}</body></html>"
    )


def write_csv(path: Path, rows: list[dict]) -> None:
    """``rows`` as CSV (columns: the keys in order of appearance; dicts and lists as
    JSON)."""
    columns = list(dict.fromkeys(k for r in rows for k in r))
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({k: (json.dumps(v) if isinstance(v, dict | list) else v) for k, v in r.items()})
    from meshes.files import errors_naming

    with errors_naming(path):  # a full disk names the file
        path.write_text(buf.getvalue())
