// Offspring and the kill switch: each child from /api/offspring with its canonical JSON
// genome (fetched as text when opened) and its build pack link; stop/start reproduction
// with the admin key, which stays in the page's password field (never in the URL or the
// browser's storage).
"use strict";

import { KEY_HEADER, request } from "./api.js";
import { htmlElement } from "./elements.js";

export class ReproductionView {
  constructor(section) {
    this.state = section.querySelector("#reproduction-state");
    this.message = section.querySelector("#reproduction-message");
    this.key = section.querySelector("#admin-key");
    this.buttons = section.querySelectorAll("#kill-switch button");
    this.tbody = section.querySelector("#offspring tbody");
    this.empty = section.querySelector("#offspring-empty");
    section.querySelector("#kill-switch").addEventListener("submit", (event) => {
      event.preventDefault();
      this.switch(event.submitter ? event.submitter.value : "stop");
    });
  }

  draw(data) {
    this.showState(data.reproduction);
    for (const button of this.buttons) button.disabled = false;
    this.empty.hidden = data.offspring.length > 0;
    for (const child of data.offspring) {
      if (!this.tbody.querySelector(`tr[data-id="${child.id}"]`)) this.addChild(child);
    }
  }

  failed(error) {
    this.state.textContent = error.status === 409 ? "mating server not running" : error.message;
    this.state.className = "unknown";
    delete this.state.dataset.running;
    for (const button of this.buttons) button.disabled = true;
  }

  showState(status) {
    this.state.textContent = (status.running ? "running" : "stopped") +
      ` · ${status.offspring} ${status.offspring === 1 ? "child" : "children"}, ` +
      `${status.waiting_halves} halves waiting, ` +
      `${status.held_pairs} pairs held`;
    this.state.className = status.running ? "running" : "stopped";
    this.state.dataset.running = status.running;
  }

  say(text, error) {
    this.message.textContent = text;
    this.message.className = error ? "error" : "";
  }

  async switch(action) {
    const key = this.key.value;
    if (!key) {
      this.say("enter the admin key first (arena-data/admin-key)", true);
      return;
    }
    try {
      const answer = await request(`/api/reproduction/${action}`, {
        method: "POST", headers: { [KEY_HEADER]: key },
      });
      this.showState(answer);
      const made = answer.made && answer.made.length ? `; ${answer.made.length} children made` : "";
      this.say(`reproduction ${action === "stop" ? "stopped" : "started"}${made}`, false);
    } catch (error) {
      const why = error.status === 401 || error.status === 403 ? "wrong admin key" : "failed";
      this.say(`${action}: ${why} (${error.status || "no answer"}: ${error.message})`, true);
    }
  }

  addChild(child) {
    const row = htmlElement("tr", { "data-id": child.id }, null, this.tbody);
    htmlElement("td", {}, String(child.id), row);
    htmlElement("td", { class: "name" }, child.name, row);
    htmlElement("td", {}, child.parents.join(" × "), row);
    htmlElement("td", {}, String(child.generation), row);
    htmlElement("td", {}, String(child.parts), row);
    const genome = htmlElement("td", { class: "genome" }, null, row);
    const details = htmlElement("details", {}, null, genome);
    htmlElement("summary", {}, "genome", details);
    const pre = htmlElement("pre", {}, null, details);
    const base = `/api/offspring/${child.id}`;
    htmlElement("a", { href: `${base}/genome.json`, class: "genome-link" }, "genome.json", details);
    details.addEventListener("toggle", () => {
      if (details.open && !pre.textContent) this.showGenome(child.id, pre);
    });
    const build = htmlElement("td", {}, null, row);
    const pack = { href: `${base}/build.zip`, class: "build-link", download: "" };
    htmlElement("a", pack, "build.zip", build);
  }

  async showGenome(id, pre) {
    try {
      pre.textContent = await request(`/api/offspring/${id}/genome.json`, {}, true);
    } catch (error) {
      pre.textContent = `cannot read the genome: ${error.message}`;
    }
  }
}
