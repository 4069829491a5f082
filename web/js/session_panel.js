// The session panel: controller and strategy, enable/disable, trials and protocols, the active
// law's parameters (within the ranges of the description) and its support level.
import { el, fixed, num } from "./format.js";

const SUPPORT = "support_level";

const $ = (id) => document.getElementById(id);

export class SessionPanel {
  // run(type, fields): sends a command and logs it (app.js).
  constructor(run) {
    this.run = run;
    this.description = null;
    this.activeIndex = -1; // the active law's index in description.controllers
    this.builtFor = null; // the description the parameter rows were built from
    this.frame = null; // the latest telemetry frame
    this.connected = false;
    this.paramRows = new Map(); // name -> { input, now, set, spec }

    $("controller").addEventListener("change", () => this.fillStrategies());
    $("select-controller").addEventListener("click", () => this.selectController());
    $("enable").addEventListener("click", () => this.run("enable"));
    $("disable").addEventListener("click", () => this.run("disable"));
    $("start-trial").addEventListener("click", () => {
      const duration = this.number("trial-duration");
      if (duration != null) this.run("start_trial", { duration });
    });
    $("stop-trial").addEventListener("click", () => this.run("stop_trial"));
    $("start-protocol").addEventListener("click", () => {
      const trials = this.number("protocol-trials", true);
      const duration = this.number("protocol-duration");
      const rest = this.number("protocol-rest");
      if (trials != null && duration != null && rest != null) {
        this.run("start_protocol", { trials, duration, rest });
      }
    });
    $("stop-protocol").addEventListener("click", () => this.run("stop_protocol"));
    for (const id of ["trial-duration", "protocol-trials", "protocol-duration", "protocol-rest", "support-level"]) {
      $(id).addEventListener("input", () => $(id).classList.remove("invalid"));
    }
    $("set-support").addEventListener("click", () => {
      const level = this.number("support-level");
      if (level != null) this.run("set_support", { level });
    });
    $("support-range").addEventListener("input", () => ($("support-level").value = $("support-range").value));
    $("support-level").addEventListener("input", () => ($("support-range").value = $("support-level").value));
  }

  // The value of a number input, or null (the input marked, the log told) outside its range.
  number(id, integer = false) {
    const input = $(id);
    const x = input.valueAsNumber;
    const min = Number(input.min);
    const max = Number(input.max);
    if (!Number.isFinite(x) || x < min || x > max || (integer && !Number.isInteger(x))) {
      input.classList.add("invalid");
      const name = input.labels?.[0]?.textContent.trim() || id;
      this.run.localError(`${name}: ${input.value || "empty"} is outside [${min}, ${max}]${integer ? " or not a whole number" : ""}`);
      return null;
    }
    input.classList.remove("invalid");
    return x;
  }

  // The description of hello or get_state: robot, controllers and their parameters.
  describe(d) {
    this.description = d;
    $("robot").textContent = `${d.robot}, ${d.n} joints`;
    $("loop").textContent = `${rate(d.inner_rate_hz)} inner, ${rate(d.outer_rate_hz)} outer`;
    $("subject").textContent = d.subject ? String(d.subject) : "virtual subject (simulated arm)";
    const names = [...new Set(d.controllers.map((c) => c.name))];
    const select = $("controller");
    const chosen = select.value;
    select.replaceChildren(...names.map((n) => el("option", { value: n }, n)));
    const active = d.controllers[d.active_controller];
    select.value = names.includes(chosen) && this.activeIndex >= 0 ? chosen : active?.name ?? names[0];
    this.fillStrategies(active?.strategy);
    this.setActive(d.active_controller);
  }

  // The strategies of the chosen controller name (hidden when it has none).
  fillStrategies(preferred) {
    const d = this.description;
    if (!d) return;
    const name = $("controller").value;
    const strategies = d.controllers.filter((c) => c.name === name && c.strategy).map((c) => c.strategy);
    const select = $("strategy");
    const previous = preferred ?? select.value;
    select.replaceChildren(...strategies.map((s) => el("option", { value: s }, s)));
    if (strategies.includes(previous)) select.value = previous;
    $("strategy-row").hidden = strategies.length === 0;
  }

  selectController() {
    const fields = { controller: $("controller").value };
    if (!$("strategy-row").hidden && $("strategy").value) fields.strategy = $("strategy").value;
    this.run("select_controller", fields).then((reply) => {
      // Refresh the description: the parameters' current values and the active law.
      if (reply.ok) this.run("get_state").then((r) => r.ok && r.result && this.describe(r.result));
    });
  }

  // The active controller changed (hello, get_state, or telemetry's controller.index).
  setActive(index) {
    if (index === this.activeIndex && this.builtFor === this.description) return;
    this.activeIndex = index;
    this.builtFor = this.description;
    const c = this.description?.controllers[index];
    $("active-controller").textContent = c ? c.name + (c.strategy ? ` (${c.strategy})` : "") : "–";
    this.buildParameters(c ? c.parameters : []);
  }

  // One row per parameter: a number input bounded by the parameter's range, its live value.
  buildParameters(parameters) {
    const body = $("params");
    this.paramRows.clear();
    const rows = [];
    let support = null;
    for (const p of parameters) {
      if (p.name === SUPPORT) {
        support = p;
        continue;
      }
      const input = el("input", {
        type: "number", min: p.min, max: p.max, step: stepOf(p), value: num(p.value),
        "aria-label": `${p.name} [${p.unit}]`,
      });
      const now = el("span", { class: "now" }, num(p.value));
      const set = el("button", { type: "button", class: "small" }, "Set");
      const send = () => {
        const value = input.valueAsNumber;
        if (!Number.isFinite(value) || value < p.min || value > p.max) {
          input.classList.add("invalid");
          const u = unitText(p.unit, " ");
          this.run.localError(`${p.name} = ${input.value || "empty"}${u} is outside [${num(p.min)}, ${num(p.max)}]${u}`);
          return;
        }
        input.classList.remove("invalid");
        input.dataset.edited = "";
        this.run("set_parameter", { name: p.name, value });
      };
      set.addEventListener("click", send);
      input.addEventListener("input", () => {
        input.dataset.edited = "1";
        input.classList.remove("invalid");
      });
      input.addEventListener("keydown", (e) => e.key === "Enter" && send());
      rows.push(el("tr", { dataset: { param: p.name } }, el("th", {}, p.name), el("td", {}, input), el("td", {}, now),
        el("td", { class: "unit" }, `${unitText(p.unit, "", " ")}[${num(p.min)}, ${num(p.max)}]`), el("td", {}, set)));
      this.paramRows.set(p.name, { input, now, set, spec: p });
    }
    body.replaceChildren(...rows);
    $("params-empty").hidden = rows.length > 0;

    // The support level, when the law has one (set_support).
    $("support-box").hidden = !support;
    if (support) {
      for (const id of ["support-range", "support-level"]) {
        Object.assign($(id), { min: support.min, max: support.max, step: stepOf(support) });
        $(id).value = support.value;
      }
      $("support-range-text").textContent = `(range ${num(support.min)} to ${num(support.max)}${unitText(support.unit, " ")})`;
      $("support-now").textContent = num(support.value);
    }
  }

  setConnected(connected) {
    this.connected = connected;
    this.refreshButtons();
  }

  // A telemetry frame: the live parameter values, the trial and the protocol.
  telemetry(f) {
    this.frame = f;
    if (f.controller && f.controller.index !== this.activeIndex && this.description) this.setActive(f.controller.index);
    const params = f.parameters || {};
    for (const [name, row] of this.paramRows) {
      if (!(name in params)) continue;
      row.now.textContent = num(params[name]);
      // Follow the live value unless the operator is typing a new one.
      if (!row.input.dataset.edited && document.activeElement !== row.input) row.input.value = num(params[name]);
    }
    if (SUPPORT in params) $("support-now").textContent = num(params[SUPPORT]);

    const t = f.trial || {};
    const progress = $("trial-progress");
    if (t.running) {
      progress.value = t.duration > 0 ? Math.min(1, t.elapsed / t.duration) : 0;
      $("trial-status").textContent = `trial ${t.index} running: ${fixed(t.elapsed, 1)} / ${fixed(t.duration, 1)} s`;
    } else {
      progress.value = 0;
      $("trial-status").textContent = t.index
        ? `trial ${t.index} ${t.last_complete ? "complete" : "aborted"} (${t.completed} done, ${t.aborted} aborted)`
        : "no trial yet";
    }
    $("protocol-status").textContent = protocolText(f.protocol);
    this.refreshButtons();
  }

  // Buttons follow the connection and the state; the server checks every command anyway.
  refreshButtons() {
    const f = this.frame;
    const on = this.connected;
    const state = f?.state;
    const running = !!f?.trial?.running;
    const protocolActive = f?.protocol && (f.protocol.state === "running" || f.protocol.state === "resting");
    const set = (id, enabled) => ($(id).disabled = !enabled);
    set("select-controller", on && !running && !protocolActive);
    set("enable", on && state === "disabled");
    set("disable", on && state === "enabled");
    set("start-trial", on && state === "enabled" && !running && !protocolActive);
    set("stop-trial", on && running);
    set("start-protocol", on && state === "enabled" && !running && !protocolActive);
    set("stop-protocol", on && protocolActive);
    set("set-support", on);
    for (const row of this.paramRows.values()) row.set.disabled = !on;
  }
}

// A parameter's unit with the given spacing, or "" for a dimensionless one ("1" or none).
function unitText(unit, before = "", after = "") {
  return unit && unit !== "1" ? `${before}${unit}${after}` : "";
}

// "10 kHz", "1 kHz", "500 Hz".
function rate(hz) {
  return hz >= 1000 ? `${num(hz / 1000)} kHz` : `${num(hz)} Hz`;
}

// The step of a parameter's input: about a thousandth of its range, at least 0.001.
function stepOf(p) {
  const span = p.max - p.min;
  if (!(span > 0)) return "any";
  const step = 10 ** Math.floor(Math.log10(span / 1000));
  return String(Math.max(step, 0.001));
}

export function protocolText(p) {
  if (!p) return "idle";
  switch (p.state) {
    case "running":
      return `running: trial ${p.current} of ${p.trials}, ${p.completed} complete (${num(p.duration)} s each, ${num(p.rest)} s rest)`;
    case "resting":
      return `resting after trial ${p.current} of ${p.trials}, ${p.completed} complete`;
    case "complete":
      return `complete: ${p.completed} of ${p.trials} trials`;
    case "aborted":
      return `aborted after ${p.completed} of ${p.trials} trials${p.reason ? ": " + p.reason : ""}`;
    default:
      return "idle";
  }
}
