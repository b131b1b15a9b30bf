// The arena map: the floor (x to the right, y up, metres), a scale bar, the mating area cut
// by the walls, robots and trails. Everything is drawn in map units (PX_PER_M per metre), so
// the scale bar stays true at any window size.
"use strict";

import { svgElement as make } from "./elements.js";

const PAD = 20;
const SCALE_SPACE = 26; // below the floor, for the scale bar
const PX_PER_M = 250;
const STATES = ["learning", "evaluating", "fertile", "mating", "cooldown"];
const TRAIL_COLOURS = ["#f94", "#4af", "#fd4", "#c6f", "#6f9", "#f6a", "#9cf", "#fc9"];
const DISC_POINTS = 180;

function stateClass(state) {
  return "state-" + (STATES.includes(state) ? state : "unknown");
}

function label(robot) {
  return robot.name ? `${robot.marker} ${robot.name}` : `${robot.marker}`;
}

// The longest of 1, 0.5, 0.2 and 0.1 m that fits in half the floor's width.
function scaleLength(sizeX) {
  return [1, 0.5, 0.2, 0.1].find((m) => m <= sizeX / 2) || 0.1;
}

export class ArenaMap {
  constructor(svg, arena) {
    this.svg = svg;
    this.sizeX = arena.size_x;
    this.sizeY = arena.size_y;
    this.robotsLayer = svg.querySelector("#robots-layer");
    this.trailsLayer = svg.querySelector("#trails");
    const w = this.sizeX * PX_PER_M, h = this.sizeY * PX_PER_M;
    svg.setAttribute("viewBox", `0 0 ${w + 2 * PAD} ${h + 2 * PAD + SCALE_SPACE}`);
    const floor = svg.querySelector("#floor");
    make("rect", { class: "floor", id: "floor-rect", x: PAD, y: PAD, width: w, height: h }, floor);
    const left = this.sx(0), right = this.sx(this.sizeX);
    const bottom = this.sy(0), top = this.sy(this.sizeY);
    for (let x = 0.5; x < this.sizeX; x += 0.5) {
      make("line", { class: "grid", x1: this.sx(x), y1: bottom, x2: this.sx(x), y2: top }, floor);
    }
    for (let y = 0.5; y < this.sizeY; y += 0.5) {
      make("line", { class: "grid", x1: left, y1: this.sy(y), x2: right, y2: this.sy(y) }, floor);
    }
    this.drawMatingArea(arena.mating_area, floor);
    this.drawScaleBar(floor);
  }

  sx(x) { return PAD + x * PX_PER_M; }
  sy(y) { return PAD + (this.sizeY - y) * PX_PER_M; }

  // The disc around the LEDs, clipped to the floor: points of the circle outside the walls
  // are moved onto them (exact for a centre on the floor, which arena.toml guarantees).
  drawMatingArea(area, parent) {
    const points = [];
    for (let i = 0; i < DISC_POINTS; i++) {
      const a = (2 * Math.PI * i) / DISC_POINTS;
      const x = Math.min(Math.max(area.x + area.radius * Math.cos(a), 0), this.sizeX);
      const y = Math.min(Math.max(area.y + area.radius * Math.sin(a), 0), this.sizeY);
      points.push(`${this.sx(x).toFixed(2)},${this.sy(y).toFixed(2)}`);
    }
    make("polygon", {
      class: "mating", id: "mating-corner", points: points.join(" "),
      "data-x": area.x, "data-y": area.y, "data-radius": area.radius,
    }, parent);
  }

  drawScaleBar(parent) {
    const metres = scaleLength(this.sizeX);
    const y = this.sy(0) + SCALE_SPACE / 2 + 4;
    const x0 = this.sx(0), x1 = this.sx(metres);
    const g = make("g", { class: "scale-bar", id: "scale-bar", "data-metres": metres }, parent);
    make("line", { class: "scale-line", x1: x0, y1: y, x2: x1, y2: y }, g);
    make("line", { x1: x0, y1: y - 5, x2: x0, y2: y + 5 }, g);
    make("line", { x1: x1, y1: y - 5, x2: x1, y2: y + 5 }, g);
    const text = make("text", { x: x1 + 8, y: y + 5 }, g);
    text.textContent = metres >= 1 ? `${metres} m` : `${Math.round(metres * 100)} cm`;
  }

  robotGroup(marker) {
    let g = this.robotsLayer.querySelector(`g.robot[data-marker="${marker}"]`);
    if (!g) {
      g = make("g", { class: "robot", "data-marker": marker }, this.robotsLayer);
      make("circle", { r: 12 }, g);
      make("line", { x1: 0, y1: 0, x2: 22, y2: 0 }, g);
      make("text", { x: 14, y: -12 }, g);
    }
    return g;
  }

  drawRobots(robots, selected) {
    const seen = new Set();
    for (const robot of robots) {
      const p = robot.position;
      if (!p) continue;
      seen.add(String(robot.marker));
      const g = this.robotGroup(robot.marker);
      g.setAttribute("data-x", p.x);
      g.setAttribute("data-y", p.y);
      g.setAttribute("data-name", robot.name || "");
      g.setAttribute("data-state", robot.state || "");
      g.classList.toggle("selected", robot.marker === selected);
      const deg = -p.heading * 180 / Math.PI;
      g.setAttribute("transform", `translate(${this.sx(p.x)},${this.sy(p.y)})`);
      g.querySelector("circle").setAttribute("class", stateClass(robot.state));
      g.querySelector("line").setAttribute("transform", `rotate(${deg})`);
      g.querySelector("text").textContent = label(robot);
      g.style.opacity = p.age > 2 ? 0.4 : 1;
    }
    for (const g of Array.from(this.robotsLayer.children)) {
      if (!seen.has(g.dataset.marker)) g.remove();
    }
  }

  drawTrails(trails) {
    this.trailsLayer.replaceChildren();
    let i = 0;
    for (const [marker, points] of Object.entries(trails)) {
      make("polyline", {
        class: "trail", "data-marker": marker,
        stroke: TRAIL_COLOURS[i++ % TRAIL_COLOURS.length],
        points: points.map(([x, y]) => `${this.sx(x).toFixed(1)},${this.sy(y).toFixed(1)}`)
          .join(" "),
      }, this.trailsLayer);
    }
  }
}
