"""A minimal markdown → self-contained HTML page (tables, headings, lists, bold; images as data URIs)."""
from __future__ import annotations

import html as H
import re


def md_to_html(md: str) -> str:
    out, in_table = [], False
    for line in md.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if all(set(c) <= set("-") for c in cells):
                continue
            if not in_table:
                out.append("<table>")
                in_table = True
                tag = "th"
            else:
                tag = "td"
            row = "".join(f"<{tag}>{_inline(H.escape(c))}</{tag}>" for c in cells)
            out.append(f"<tr>{row}</tr>")
            continue
        if in_table:
            out.append("</table>")
            in_table = False
        if line.startswith("### "):
            out.append(f"<h3>{H.escape(line[4:])}</h3>")
        elif line.startswith("## "):
            out.append(f"<h2>{H.escape(line[3:])}</h2>")
        elif line.startswith("# "):
            out.append(f"<h1>{H.escape(line[2:])}</h1>")
        elif line.startswith("- "):
            out.append(f"<li>{_inline(H.escape(line[2:]))}</li>")
        elif line.strip():
            out.append(f"<p>{_inline(H.escape(line))}</p>")
    if in_table:
        out.append("</table>")
    return "\n".join(out)


def _inline(s: str) -> str:
    s = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", s)
    s = s.replace("<b>holds</b>", '<b class="ok">holds</b>').replace("<b>violated</b>", '<b class="bad">violated</b>')
    return s


def html_page(md: str, imgs: dict, details: str | None = None, title: str = "geosmc analysis") -> str:
    """The self-contained page: ``md`` (the summary), the figures (inline PNGs), then ``details`` (markdown)."""
    body = md_to_html(md)
    figs = "".join(f'<h2>{H.escape(k.replace("_", " "))}</h2><img src="data:image/png;base64,{v}" alt="{H.escape(k)}"/>'
                   for k, v in imgs.items())
    if figs:
        figs = '<section class="figures">' + figs + "</section>"
    rest = md_to_html(details) if details else ""
    return ("<!doctype html><html><head><meta charset='utf-8'><title>" + H.escape(title) + "</title><style>"
            "body{font-family:sans-serif;max-width:1300px;margin:auto;padding:1em}table{border-collapse:collapse;"
            "font-size:12px}td,th{border:1px solid #ccc;padding:3px 6px}.ok{color:#070}.bad{color:#b00}"
            "img{max-width:100%}</style></head><body>" + body + figs + rest + "</body></html>")
