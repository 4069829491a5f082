// The log of commands (each with its reply: ok, or the error code and reason) and of events.
import { clock, el } from "./format.js";

const MAX_ENTRIES = 200;
const SLOW_MS = 2000; // a reply slower than this is flagged while it is awaited [ms]

export class CommandLog {
  constructor(listEl) {
    this.list = listEl;
  }

  add(entry) {
    this.list.prepend(entry);
    while (this.list.children.length > MAX_ENTRIES) this.list.lastElementChild.remove();
    return entry;
  }

  // A command sent: returns a function that shows its reply in the same line.
  command(type, fields) {
    const args = Object.entries(fields)
      .map(([k, v]) => `${k}=${typeof v === "string" ? v : JSON.stringify(v)}`)
      .join(" ");
    const outcome = el("span", { class: "outcome" }, "waiting…");
    const entry = this.add(
      el("li", { class: "cmd pending", dataset: { command: type } },
        el("time", {}, clock()), el("span", { class: "what" }, `${type}${args ? " " + args : ""}`), outcome),
    );
    const sent = performance.now();
    const slow = setInterval(() => {
      outcome.textContent = `waiting for the reply (${((performance.now() - sent) / 1000).toFixed(0)} s)…`;
    }, SLOW_MS);
    return (reply) => {
      clearInterval(slow);
      entry.classList.remove("pending");
      if (reply.ok) {
        entry.classList.add("ok");
        outcome.textContent = reply.state ? `ok, ${reply.state.replace(/_/g, " ")}` : "ok";
      } else {
        entry.classList.add("err");
        const e = reply.error || {};
        outcome.textContent = `${e.code || "error"}: ${e.reason || "no reason given"}`;
      }
      entry.title = outcome.textContent;
    };
  }

  // An event of the server, already worded; kind: safety, refused, trial, info, local-error.
  event(text, kind = "info") {
    this.add(el("li", { class: `evt evt-${kind}` }, el("time", {}, clock()), el("span", { class: "what" }, text)));
  }
}
