// Creating SVG and HTML elements with attributes (text always as text, never as markup).
"use strict";

const SVG = "http://www.w3.org/2000/svg";

export function svgElement(tag, attrs, parent) {
  const el = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, v);
  if (parent) parent.appendChild(el);
  return el;
}

export function htmlElement(tag, attrs, text, parent) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, v);
  if (text !== undefined && text !== null) el.textContent = text;
  if (parent) parent.appendChild(el);
  return el;
}

export function fixed(value, digits) {
  return value === null || value === undefined ? "" : value.toFixed(digits);
}

export function escapeHtml(text) {
  return text.replace(/[&<>"']/g, (c) => `&#${c.charCodeAt(0)};`);
}
