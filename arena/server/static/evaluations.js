// The selected robot's fitness per evaluation window over its life, from
// /api/robots/<marker>/evaluations: a bar per window (displacement, m) and a table.
"use strict";

import { fixed, htmlElement, svgElement } from "./elements.js";

const CHART_W = 420, CHART_H = 150, LEFT = 40, BOTTOM = 18, TOP = 10;
const MIN_TOP_M = 0.05;

export class EvaluationsView {
  constructor(section) {
    this.title = section.querySelector("#evaluations-robot");
    this.note = section.querySelector("#evaluations-note");
    this.chart = section.querySelector("#evaluations-chart");
    this.tbody = section.querySelector("#evaluations-table tbody");
    this.chart.setAttribute("viewBox", `0 0 ${CHART_W} ${CHART_H}`);
  }

  // marker null: nothing selected; robot (if known) names it.
  select(marker, robot) {
    const name = robot && robot.name ? ` ${robot.name}` : "";
    this.title.textContent = marker === null ? "none" : `${marker}${name}`;
    this.clear(marker === null ? "click a robot (map or table) to see its windows" : "loading…");
  }

  clear(note) {
    this.note.textContent = note;
    this.chart.replaceChildren();
    this.tbody.replaceChildren();
  }

  failed(error) {
    this.clear(`cannot read the windows: ${error.message}`);
  }

  draw(data) {
    const windows = data.windows;
    this.note.textContent = `${data.total} windows` +
      (windows.length < data.total ? ` (the last ${windows.length} shown)` : "");
    this.drawChart(windows);
    this.drawTable(windows);
  }

  drawChart(windows) {
    const chart = this.chart;
    chart.replaceChildren();
    const top = Math.max(MIN_TOP_M, ...windows.map((w) => w.displacement || 0));
    const plotH = CHART_H - BOTTOM - TOP, plotW = CHART_W - LEFT - 4;
    const y = (m) => TOP + plotH * (1 - m / top);
    svgElement("line", { class: "axis", x1: LEFT, y1: y(0), x2: CHART_W - 2, y2: y(0) }, chart);
    svgElement("line", { class: "axis", x1: LEFT, y1: y(0), x2: LEFT, y2: TOP }, chart);
    const label = (x, at, anchor, text) => {
      svgElement("text", { class: "axis-label", x, y: at, "text-anchor": anchor }, chart)
        .textContent = text;
    };
    label(LEFT - 4, TOP + 8, "end", `${top.toFixed(2)} m`);
    label(LEFT - 4, y(0), "end", "0");
    label(LEFT, CHART_H - 4, "start", "displacement per window");
    const step = plotW / Math.max(windows.length, 1);
    windows.forEach((w, i) => {
      const value = w.displacement || 0;
      const kind = w.valid === false ? "invalid" : w.open ? "open" : "valid";
      const bar = svgElement("rect", {
        class: `bar ${kind}`, "data-index": w.index,
        x: (LEFT + 1 + i * step).toFixed(2), width: Math.max(step * 0.8, 0.5).toFixed(2),
        y: y(kind === "invalid" ? top : value).toFixed(2),
        height: Math.max(kind === "invalid" ? plotH : plotH * value / top, 0.5).toFixed(2),
      }, chart);
      const why = w.valid === false ? ` invalid: ${w.reason}` : w.open ? " (open)" : "";
      svgElement("title", {}, bar).textContent =
        `window ${w.index}: ${fixed(w.displacement, 3)} m in ${fixed(w.duration, 1)} s${why}`;
    });
  }

  drawTable(windows) {
    this.tbody.replaceChildren();
    for (const w of windows.slice().reverse()) {
      const kind = { "data-index": w.index, class: w.valid === false ? "invalid" : "" };
      const row = htmlElement("tr", kind, null, this.tbody);
      const speed = w.speed === null ? null : w.speed * 100;
      const cells = [
        w.index + (w.open ? " (open)" : ""), fixed(w.duration, 1), fixed(w.displacement, 3),
        fixed(w.path, 3), fixed(speed, 2), fixed(w.online_fitness, 3),
      ];
      for (const text of cells) htmlElement("td", {}, text, row);
      const valid = w.valid === null ? "?" : w.valid ? "yes" : `no: ${w.reason}`;
      htmlElement("td", { class: "reason" }, valid, row);
    }
  }
}
