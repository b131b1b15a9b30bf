// The arena dashboard: polls /api/robots every 200 ms and /api/trails every second,
// and draws the floor (x to the right, y up, metres), robots, trails and the mating corner.
"use strict";

(function () {
  const SVG = "http://www.w3.org/2000/svg";
  const ROBOT_PERIOD_MS = 200;
  const TRAIL_PERIOD_MS = 1000;
  const PAD = 20;
  const PX_PER_M = 250;
  const STATES = ["learning", "evaluating", "fertile", "mating", "cooldown"];
  const TRAIL_COLOURS = ["#f94", "#4af", "#fd4", "#c6f", "#6f9", "#f6a", "#9cf", "#fc9"];

  const svg = document.getElementById("arena");
  const sizeX = parseFloat(svg.dataset.sizeX);
  const sizeY = parseFloat(svg.dataset.sizeY);
  const status = document.getElementById("status");
  const robotsLayer = document.getElementById("robots-layer");
  const trailsLayer = document.getElementById("trails");
  const tbody = document.querySelector("#robots tbody");
  let polls = 0;

  function sx(x) { return PAD + x * PX_PER_M; }
  function sy(y) { return PAD + (sizeY - y) * PX_PER_M; }

  function make(tag, attrs, parent) {
    const el = document.createElementNS(SVG, tag);
    for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, v);
    if (parent) parent.appendChild(el);
    return el;
  }

  function drawFloor() {
    const w = sizeX * PX_PER_M, h = sizeY * PX_PER_M;
    svg.setAttribute("viewBox", `0 0 ${w + 2 * PAD} ${h + 2 * PAD}`);
    const floor = document.getElementById("floor");
    make("rect", { class: "floor", x: PAD, y: PAD, width: w, height: h }, floor);
    for (let x = 0.5; x < sizeX; x += 0.5) {
      make("line", { class: "grid", x1: sx(x), y1: sy(0), x2: sx(x), y2: sy(sizeY) }, floor);
    }
    for (let y = 0.5; y < sizeY; y += 0.5) {
      make("line", { class: "grid", x1: sx(0), y1: sy(y), x2: sx(sizeX), y2: sy(y) }, floor);
    }
    make("circle", {
      class: "mating", id: "mating-corner",
      cx: sx(parseFloat(svg.dataset.matingX)), cy: sy(parseFloat(svg.dataset.matingY)),
      r: parseFloat(svg.dataset.matingRadius) * PX_PER_M,
    }, floor);
  }

  function stateClass(state) {
    return "state-" + (STATES.includes(state) ? state : "unknown");
  }

  function label(robot) {
    return robot.name ? `${robot.marker} ${robot.name}` : `${robot.marker}`;
  }

  function robotGroup(marker) {
    let g = robotsLayer.querySelector(`g.robot[data-marker="${marker}"]`);
    if (!g) {
      g = make("g", { class: "robot", "data-marker": marker }, robotsLayer);
      make("circle", { r: 12 }, g);
      make("line", { x1: 0, y1: 0, x2: 22, y2: 0 }, g);
      make("text", { x: 14, y: -12 }, g);
    }
    return g;
  }

  function fixed(value, digits) {
    return value === null || value === undefined ? "" : value.toFixed(digits);
  }

  function drawRobots(data) {
    const seen = new Set();
    const rows = [];
    for (const robot of data.robots) {
      seen.add(String(robot.marker));
      const p = robot.position;
      const f = robot.fitness;
      rows.push(`<tr data-marker="${robot.marker}"><td>${robot.marker}</td>` +
        `<td class="name">${escapeHtml(robot.name || "")}</td>` +
        `<td>${escapeHtml(robot.state || "")}</td>` +
        `<td>${p ? p.x.toFixed(3) : ""}</td><td>${p ? p.y.toFixed(3) : ""}</td>` +
        `<td>${p ? (p.heading * 180 / Math.PI).toFixed(0) : ""}</td>` +
        `<td>${fixed(f.path, 3)}</td><td>${fixed(f.displacement, 3)}</td>` +
        `<td>${fixed(f.online.fitness, 3)}</td><td>${p ? p.age.toFixed(1) : ""}</td></tr>`);
      if (!p) continue;
      const g = robotGroup(robot.marker);
      g.setAttribute("data-x", p.x);
      g.setAttribute("data-y", p.y);
      g.setAttribute("data-name", robot.name || "");
      g.setAttribute("data-state", robot.state || "");
      const deg = -p.heading * 180 / Math.PI;
      g.setAttribute("transform", `translate(${sx(p.x)},${sy(p.y)})`);
      g.querySelector("circle").setAttribute("class", stateClass(robot.state));
      g.querySelector("line").setAttribute("transform", `rotate(${deg})`);
      g.querySelector("text").textContent = label(robot);
      g.style.opacity = p.age > 2 ? 0.4 : 1;
    }
    for (const g of Array.from(robotsLayer.children)) {
      if (!seen.has(g.dataset.marker)) g.remove();
    }
    tbody.innerHTML = rows.join("");
  }

  function escapeHtml(text) {
    return text.replace(/[&<>"']/g, (c) => `&#${c.charCodeAt(0)};`);
  }

  function drawTrails(data) {
    trailsLayer.replaceChildren();
    let i = 0;
    for (const [marker, points] of Object.entries(data.trails)) {
      make("polyline", {
        class: "trail", "data-marker": marker,
        stroke: TRAIL_COLOURS[i++ % TRAIL_COLOURS.length],
        points: points.map(([x, y]) => `${sx(x).toFixed(1)},${sy(y).toFixed(1)}`).join(" "),
      }, trailsLayer);
    }
  }

  function poll(url, period, draw) {
    const next = () => setTimeout(() => poll(url, period, draw), period);
    fetch(url, { cache: "no-store" })
      .then((r) => (r.ok ? r.json() : Promise.reject(new Error(r.status))))
      .then((data) => { draw(data); next(); })
      .catch(() => { status.textContent = "server unreachable"; status.classList.add("stale"); next(); });
  }

  drawFloor();
  poll("/api/robots", ROBOT_PERIOD_MS, (data) => {
    drawRobots(data);
    polls += 1;
    status.dataset.polls = polls;
    status.classList.remove("stale");
    status.textContent = `${data.robots.length} robots · live`;
  });
  poll("/api/trails", TRAIL_PERIOD_MS, drawTrails);
})();
