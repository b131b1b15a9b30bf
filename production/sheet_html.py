"""assembly.html: the drawing as inline SVG at its printed size, then the sheet's sections
with a picture per build step."""

from __future__ import annotations

import html

from production.drawing import TopView, arrow_head, light
from production.sheet import Section

AXIS_RGB = "#b0001e"
PASSIVE_AXIS_RGB = "#666"
FONT = "Helvetica, Arial, sans-serif"


def _points(points: tuple[tuple[float, float], ...]) -> str:
    return " ".join(f"{x:.2f},{y:.2f}" for x, y in points)


def svg_top_view(view: TopView) -> str:
    """The top view as an SVG element, in millimetres of the printed page."""
    size = view.label_mm
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" class="top-view" width="{view.width_mm:.1f}mm" '
        f'height="{view.height_mm:.1f}mm" viewBox="0 0 {view.width_mm:.2f} {view.height_mm:.2f}">'
    ]
    for o in view.outlines:
        r, g, b = light(o.rgb)
        parts.append(
            f'<polygon points="{_points(o.polygon)}" fill="rgb({r},{g},{b})" stroke="#333" '
            'stroke-width="0.2"/>'
        )
    for axis in view.axes:
        colour = AXIS_RGB if axis.active else PASSIVE_AXIS_RGB
        kind = "active" if axis.active else "passive"
        (x0, y0), (x1, y1) = axis.ends
        if axis.vertical:
            parts.append(
                f'<circle class="hinge-axis {kind}" cx="{x0:.2f}" cy="{y0:.2f}" r="1.8" '
                f'fill="none" stroke="{colour}" stroke-width="0.35"/>'
                f'<circle cx="{x0:.2f}" cy="{y0:.2f}" r="0.45" fill="{colour}"/>'
            )
        else:
            dash = "2.4 0.8" if axis.active else "1.0 0.8"
            parts.append(
                f'<line class="hinge-axis {kind}" x1="{x0:.2f}" y1="{y0:.2f}" x2="{x1:.2f}" '
                f'y2="{y1:.2f}" stroke="{colour}" stroke-width="0.35" '
                f'stroke-dasharray="{dash}"/>'
            )
    for label in view.labels:
        x, y = label.at
        if label.at != label.anchor:
            ax, ay = label.anchor
            parts.append(
                f'<line class="leader" x1="{ax:.2f}" y1="{ay:.2f}" x2="{x:.2f}" y2="{y:.2f}" '
                'stroke="#333" stroke-width="0.2"/>'
                f'<circle cx="{ax:.2f}" cy="{ay:.2f}" r="0.5" fill="#333"/>'
            )
        bx, by, bw, bh = label.box(size)
        parts.append(
            f'<rect x="{bx:.2f}" y="{by:.2f}" width="{bw:.2f}" height="{bh:.2f}" rx="0.6" '
            'fill="#fff" fill-opacity="0.8"/>'
        )
        n = len(label.lines)
        for i, line in enumerate(label.lines):
            dy = (i - (n - 1) / 2) * size * 1.2
            parts.append(
                f'<text class="label" x="{x:.2f}" y="{y + dy:.2f}" font-size="{size:.3f}" '
                f'text-anchor="middle" dominant-baseline="central" font-family="{FONT}">'
                f"{html.escape(line)}</text>"
            )
    tail, head = view.arrow
    parts.append(
        f'<line class="front-arrow" x1="{tail[0]:.2f}" y1="{tail[1]:.2f}" x2="{head[0]:.2f}" '
        f'y2="{head[1] - 2.5:.2f}" stroke="#000" stroke-width="0.6"/>'
        f'<polygon points="{_points(arrow_head(tail, head))}" fill="#000"/>'
        f'<text x="{head[0] + 2.5:.2f}" y="{head[1] - 1.5:.2f}" font-size="{size:.3f}" '
        f'font-family="{FONT}" font-weight="bold">front</text>'
    )
    parts.append("</svg>")
    return "\n".join(parts)


def _section(s: Section) -> str:
    out = [f"<h2>{html.escape(s.title)}</h2>"]
    out += [f"<p>{html.escape(p)}</p>" for p in s.paragraphs]
    if s.numbered:
        items = []
        for i, text in enumerate(s.numbered):
            picture = (
                f"<br><img class='step' src='{html.escape(s.pictures[i])}' "
                f"alt='step {i + 1}: the part it adds in orange'>"
                if s.pictures
                else ""
            )
            items.append(f"<li>{html.escape(text)}{picture}</li>")
        out.append("<ol>" + "".join(items) + "</ol>")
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
    view: TopView,
    sections: list[Section],
    marker_png: str,
    marker_mm: float,
    preview_glb: str,
) -> str:
    """The whole page; printed at 100 % on A4 the drawing has its stated size."""
    style = (
        "body{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}"
        "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #999;padding:2px 6px;"
        "font-size:0.9em;text-align:left}svg{border:1px solid #ccc}"
        "img.step{width:120mm;margin:0.3em 0 0.8em}li{break-inside:avoid}"
        "@page{size:A4;margin:15mm}@media print{body{max-width:none;margin:0}}"
    )
    body = "\n".join(_section(s) for s in sections)
    return (
        f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
        f"<style>{style}</style></head><body>\n<h1>{html.escape(title)}</h1>\n"
        f"<p>{html.escape(intro)}</p>\n"
        f"<p>3D preview: <a href='{html.escape(preview_glb)}'>{html.escape(preview_glb)}</a> "
        "(the assembled robot at rest, glTF; open it in any glTF viewer, e.g. Blender or a "
        "browser viewer).</p>\n"
        "<h2>The robot from above (rest pose, front at the bottom)</h2>\n"
        f"{svg_top_view(view)}\n<p class='caption'>{html.escape(view.caption())}</p>\n{body}\n"
        f"<h2>Marker</h2><img src='{html.escape(marker_png)}' "
        f"style='width:{marker_mm:.0f}mm' alt='marker'>\n"
        "</body></html>\n"
    )
