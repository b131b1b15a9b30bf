"""assembly.html: the drawing as inline SVG, then the sheet's sections."""

from __future__ import annotations

import html

from production.drawing import Outline, extent, light
from production.sheet import Section

_MARGIN_MM = 10.0


def svg_top_view(outlines: list[Outline], width_px: int = 720) -> str:
    """The top view as an SVG element (world +y up the page)."""
    x0, y0, x1, y1 = extent(outlines)
    w = x1 - x0 + 2 * _MARGIN_MM
    h = y1 - y0 + 2 * _MARGIN_MM
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width_px}" '
        f'height="{round(width_px * h / w)}" viewBox="0 0 {w:.1f} {h:.1f}">'
    ]
    for o in outlines:
        pts = " ".join(f"{x - x0 + _MARGIN_MM:.2f},{y1 - y + _MARGIN_MM:.2f}" for x, y in o.polygon)
        r, g, b = light(o.rgb)
        parts.append(
            f'<polygon points="{pts}" fill="rgb({r},{g},{b})" stroke="#333" stroke-width="0.4"/>'
        )
    for o in outlines:
        cx, cy = o.centre[0] - x0 + _MARGIN_MM, y1 - o.centre[1] + _MARGIN_MM
        parts.append(
            f'<text x="{cx:.2f}" y="{cy:.2f}" font-size="3.5" text-anchor="middle" '
            f'dominant-baseline="middle" font-family="sans-serif">{html.escape(o.part_id)}</text>'
        )
    parts.append("</svg>")
    return "\n".join(parts)


def _section(s: Section) -> str:
    out = [f"<h2>{html.escape(s.title)}</h2>"]
    out += [f"<p>{html.escape(p)}</p>" for p in s.paragraphs]
    if s.numbered:
        out.append("<ol>" + "".join(f"<li>{html.escape(t)}</li>" for t in s.numbered) + "</ol>")
    if s.table:
        head = "".join(f"<th>{html.escape(c)}</th>" for c in s.table.header)
        rows = "".join(
            "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>"
            for row in s.table.rows
        )
        out.append(f"<table><tr>{head}</tr>{rows}</table>")
    return "\n".join(out)


def assembly_html(
    title: str,
    intro: str,
    outlines: list[Outline],
    sections: list[Section],
    marker_png: str,
    marker_mm: float,
) -> str:
    """The whole page."""
    style = (
        "body{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}"
        "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #999;padding:2px 6px;"
        "font-size:0.9em;text-align:left}svg{border:1px solid #ccc}"
    )
    body = "\n".join(_section(s) for s in sections)
    return (
        f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
        f"<style>{style}</style></head><body>\n<h1>{html.escape(title)}</h1>\n"
        f"<p>{html.escape(intro)}</p>\n"
        "<h2>The robot from above (rest pose, front = -y at the bottom)</h2>\n"
        f"{svg_top_view(outlines)}\n{body}\n"
        f"<h2>Marker</h2><img src='{html.escape(marker_png)}' "
        f"style='width:{marker_mm:.0f}mm' alt='marker'>\n"
        "</body></html>\n"
    )
