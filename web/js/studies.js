// The study browser: the studies of the server's database (GET /api/studies) and their reports
// (under /reports/, when the server has --reports).
import { authHeaders } from "./connection.js";
import { el } from "./format.js";

// A study's name: meta.study, else the database file's name without ".db".
function studyName(s) {
  if (s.meta && s.meta.study) return s.meta.study;
  const base = String(s.path || "study").split("/").pop();
  return base.replace(/\.db$/, "");
}

// True if GET would find `path` (a HEAD request with the same token).
async function exists(path, token) {
  try {
    const r = await fetch(path, { method: "HEAD", headers: authHeaders(token), cache: "no-store" });
    return r.ok;
  } catch {
    return false;
  }
}

function sessionsTable(sessions) {
  const head = el("tr", {}, ["id", "subject", "robot", "controller", "condition", "trials"].map((h) => el("th", {}, h)));
  const rows = sessions.map((s) =>
    el("tr", {},
      el("td", {}, s.id), el("td", {}, s.subject_id), el("td", {}, s.robot), el("td", {}, s.controller),
      el("td", {}, s.condition || "–"), el("td", { class: "num" }, s.completed_trials)),
  );
  return el("table", { class: "sessions" }, el("thead", {}, head), el("tbody", {}, rows));
}

function claimsList(claims) {
  const held = claims.filter((c) => c.holds).length;
  return el("details", { class: "claims" },
    el("summary", {}, `claims: ${held} of ${claims.length} hold`),
    el("ul", {}, claims.map((c) =>
      el("li", { class: c.holds ? "holds" : "fails" }, `${c.holds ? "✓" : "✗"} ${c.statement}`,
        c.value != null ? el("span", { class: "muted" }, ` (${c.value})`) : null))));
}

export async function loadStudies(container, token) {
  container.replaceChildren(el("p", { class: "muted" }, "loading…"));
  let body;
  try {
    const r = await fetch("/api/studies", { headers: authHeaders(token), cache: "no-store" });
    if (!r.ok) {
      container.replaceChildren(el("p", { class: "error" }, `/api/studies answered ${r.status}`));
      return;
    }
    body = await r.json();
  } catch (e) {
    container.replaceChildren(el("p", { class: "error" }, `cannot load /api/studies: ${e.message}`));
    return;
  }
  const studies = Array.isArray(body.studies) ? body.studies : [];
  const allReports = el("a", { href: "/reports/", target: "_blank", rel: "noopener" }, "all reports");
  const parts = [];
  if (studies.length === 0) {
    parts.push(el("p", { class: "muted" }, "No study database: start the server with --db PATH to browse one."));
  }
  for (const s of studies) {
    const name = studyName(s);
    const report = `/reports/${encodeURIComponent(name)}/`;
    const link = el("span", { class: "muted" }, "report: checking…");
    exists(report, token).then((ok) =>
      link.replaceWith(ok
        ? el("a", { href: report, target: "_blank", rel: "noopener" }, "open report")
        : el("span", { class: "muted" }, "no report served (--reports)")));
    const sessions = Array.isArray(s.sessions) ? s.sessions : [];
    const claims = Array.isArray(s.claims) ? s.claims : [];
    parts.push(el("article", { class: "study" },
      el("h3", {}, name, " ", link),
      s.meta?.description ? el("p", {}, s.meta.description) : null,
      el("p", { class: "muted" }, `${s.path} · schema ${s.schema_version}` +
        (s.meta?.software_version ? ` · armrehab ${s.meta.software_version}` : "")),
      sessions.length
        ? el("details", { class: "sessions-box", open: sessions.length <= 6 },
          el("summary", {}, `${sessions.length} sessions`), sessionsTable(sessions))
        : null,
      claims.length ? claimsList(claims) : null));
  }
  parts.push(el("p", { class: "muted" }, allReports, " (served with --reports DIR)"));
  container.replaceChildren(...parts);
}
