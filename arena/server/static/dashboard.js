// The arena dashboard: reads the floor from /api/arena, then polls /api/robots every 200 ms,
// /api/trails every second, the selected robot's windows and the offspring every 2 s.
"use strict";

import { poll, request } from "./api.js";
import { escapeHtml, fixed } from "./elements.js";
import { ArenaMap } from "./map.js";
import { EvaluationsView } from "./evaluations.js";
import { ReproductionView } from "./reproduction.js";

const ROBOT_PERIOD_MS = 200;
const TRAIL_PERIOD_MS = 1000;
const SLOW_PERIOD_MS = 2000;

const status = document.getElementById("status");
const tbody = document.querySelector("#robots tbody");
const evaluations = new EvaluationsView(document.getElementById("evaluations"));
const reproduction = new ReproductionView(document.getElementById("reproduction"));
let robots = [];
let selected = null;
let polls = 0;

function stale(text) {
  status.textContent = text;
  status.classList.add("stale");
}

function row(robot) {
  const p = robot.position, f = robot.fitness;
  const chosen = robot.marker === selected ? ' class="selected"' : "";
  return `<tr data-marker="${robot.marker}"${chosen}><td>${robot.marker}</td>` +
    `<td class="name">${escapeHtml(robot.name || "")}</td>` +
    `<td>${escapeHtml(robot.state || "")}</td>` +
    `<td>${p ? p.x.toFixed(3) : ""}</td><td>${p ? p.y.toFixed(3) : ""}</td>` +
    `<td>${p ? (p.heading * 180 / Math.PI).toFixed(0) : ""}</td>` +
    `<td>${fixed(f.path, 3)}</td><td>${fixed(f.displacement, 3)}</td>` +
    `<td>${fixed(f.online.fitness, 3)}</td><td>${p ? p.age.toFixed(1) : ""}</td></tr>`;
}

function select(marker) {
  selected = marker;
  evaluations.select(marker, robots.find((r) => r.marker === marker));
  request(`/api/robots/${marker}/evaluations`)
    .then((data) => { if (selected === marker) evaluations.draw(data); })
    .catch((error) => evaluations.failed(error));
}

function clicked(event) {
  const target = event.target.closest("[data-marker]");
  if (target) select(parseInt(target.dataset.marker, 10));
}

async function start() {
  let arena;
  try {
    arena = await request("/api/arena");
  } catch (error) {
    stale(`cannot read the arena: ${error.message}`);
    setTimeout(start, SLOW_PERIOD_MS);
    return;
  }
  const map = new ArenaMap(document.getElementById("arena"), arena);
  tbody.addEventListener("click", clicked);
  map.robotsLayer.addEventListener("click", clicked);
  evaluations.select(null, null);
  poll("/api/robots", ROBOT_PERIOD_MS, (data) => {
    robots = data.robots;
    map.drawRobots(robots, selected);
    tbody.innerHTML = robots.map(row).join("");
    polls += 1;
    status.dataset.polls = polls;
    status.classList.remove("stale");
    status.textContent = `${robots.length} robots · live`;
  }, () => stale("server unreachable"));
  poll("/api/trails", TRAIL_PERIOD_MS, (data) => map.drawTrails(data.trails), () => {});
  poll(() => (selected === null ? null : `/api/robots/${selected}/evaluations`), SLOW_PERIOD_MS,
    (data) => { if (data.marker === selected) evaluations.draw(data); },
    (error) => evaluations.failed(error));
  poll("/api/offspring", SLOW_PERIOD_MS, (data) => reproduction.draw(data),
    (error) => reproduction.failed(error));
}

start();
