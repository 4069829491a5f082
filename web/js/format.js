// Small formatting and DOM helpers shared by the panels.

export const DEG_PER_RAD = 180 / Math.PI;

// A number with `digits` decimals, or "–" for null/undefined/non-finite.
export function fixed(x, digits = 2) {
  return typeof x === "number" && Number.isFinite(x) ? x.toFixed(digits) : "–";
}

// A compact number for parameter values and limits (no trailing zeros).
export function num(x) {
  if (typeof x !== "number" || !Number.isFinite(x)) return "–";
  return String(Number(x.toPrecision(6)));
}

// The local wall-clock time, hh:mm:ss, for the log.
export function clock(date = new Date()) {
  return date.toTimeString().slice(0, 8);
}

// Creates an element with attributes/properties and children (strings become text nodes).
export function el(tag, props = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(props)) {
    if (v == null || v === false) continue;
    if (k === "class") e.className = v;
    else if (k === "dataset") Object.assign(e.dataset, v);
    else if (k in e && typeof v !== "string") e[k] = v;
    else e.setAttribute(k, v === true ? "" : v);
  }
  for (const c of children.flat()) {
    if (c == null || c === false) continue;
    e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return e;
}

// The readable name of a safety state.
export function stateLabel(state) {
  return (state || "unknown").replace(/_/g, " ");
}
