// The arena API from the page: JSON requests whose failures carry the server's message.
"use strict";

export const KEY_HEADER = "X-Arena-Key";

export class ApiFailure extends Error {
  constructor(status, message) {
    super(message);
    this.status = status; // 0: the server did not answer
  }
}

// The answer of a request, parsed as JSON (or as text: big integers such as seeds stay
// exact); an ApiFailure with the status and the server's error otherwise.
export async function request(url, options = {}, asText = false) {
  let response;
  try {
    response = await fetch(url, { cache: "no-store", ...options });
  } catch (error) {
    throw new ApiFailure(0, "server unreachable");
  }
  const text = await response.text();
  let body = null;
  try {
    body = JSON.parse(text);
  } catch (error) {
    body = null;
  }
  if (!response.ok) {
    const message = body && typeof body.error === "string" ? body.error : response.statusText;
    throw new ApiFailure(response.status, message);
  }
  return asText ? text : body;
}

// Fetch target (a URL, or a function giving one or null to skip) every periodMs for ever:
// draw(answer) on success, failed(error) otherwise.
export function poll(target, periodMs, draw, failed) {
  const url = typeof target === "function" ? target() : target;
  const again = () => setTimeout(() => poll(target, periodMs, draw, failed), periodMs);
  if (url === null) {
    again();
    return;
  }
  request(url).then(draw).catch(failed).finally(again);
}
