#include "armrehab/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "armrehab/analysis/descriptive.hpp"
#include "text.hpp"
#include "units.hpp"

namespace armrehab::report {
namespace {

namespace fs = std::filesystem;
using detail::html_escape;

constexpr const char* kCss = R"css(
:root { --fg: #1f2328; --muted: #59636e; --line: #d1d9e0; --bg-alt: #f6f8fa;
        --yes: #1a7f37; --yes-bg: #dafbe1; --no: #cf222e; --no-bg: #ffebe9; }
* { box-sizing: border-box; }
body { margin: 0 auto; max-width: 1100px; padding: 24px 32px 64px; color: var(--fg);
       font: 16px/1.5 system-ui, -apple-system, "Segoe UI", "DejaVu Sans", sans-serif; }
h1 { font-size: 1.8em; margin: 0 0 4px; }
h2 { font-size: 1.3em; margin: 36px 0 12px; padding-bottom: 4px; border-bottom: 1px solid var(--line); }
.subtitle { color: var(--muted); margin: 0 0 8px; }
table { border-collapse: collapse; width: 100%; font-size: 0.95em; }
th, td { text-align: left; vertical-align: top; padding: 6px 10px; border-bottom: 1px solid var(--line); }
th { background: var(--bg-alt); font-weight: 600; }
table.facts { width: auto; }
table.facts th { background: none; color: var(--muted); font-weight: 500; padding-right: 24px; }
td.id, td.value { white-space: nowrap; font-variant-numeric: tabular-nums; }
td.holds { white-space: nowrap; font-weight: 600; text-align: center; }
td.yes { color: var(--yes); background: var(--yes-bg); }
td.no { color: var(--no); background: var(--no-bg); }
.tally { color: var(--muted); margin: 8px 0 0; }
figure { margin: 0 0 32px; }
figure img { display: block; width: 100%; height: auto; border: 1px solid var(--line); }
figcaption { margin-top: 6px; color: var(--muted); }
figcaption a { margin-left: 10px; }
ul.studies li { margin: 4px 0; }
a { color: #0969da; }
)css";

std::string page_head(const std::string& title) {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
         html_escape(title) + "</title>\n<style>" + kCss + "</style>\n</head>\n<body>\n";
}

// The claims table with a tally; one shared table for a study's page and the combined index.
std::string claims_table(const std::vector<store::Claim>& claims) {
  if (claims.empty()) return "<p>No claims are recorded.</p>\n";
  std::string h =
      "<table class=\"claims\">\n<thead><tr><th>id</th><th>statement</th><th>source</th>"
      "<th>our value</th><th>holds</th></tr></thead>\n<tbody>\n";
  std::size_t held = 0;
  for (const store::Claim& c : claims) {
    held += c.holds ? 1 : 0;
    h += "<tr><td class=\"id\">" + html_escape(c.id) + "</td><td>" + html_escape(c.statement) +
         "</td><td>" + html_escape(c.source) + "</td><td class=\"value\">" + html_escape(c.value) +
         "</td>" +
         (c.holds ? "<td class=\"holds yes\">&#10003; yes</td>"
                  : "<td class=\"holds no\">&#10007; no</td>") +
         "</tr>\n";
  }
  h += "</tbody>\n</table>\n<p class=\"tally\">" + std::to_string(held) + " of " +
       std::to_string(claims.size()) + " claims hold.</p>\n";
  return h;
}

void ensure_dir(const fs::path& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create directory " + dir.string() + ": " + ec.message());
}

// "name [unit]" when the unit is known or already in the name, else a visible note.
std::string metric_axis_label(const store::StudyStore& store, const std::string& metric) {
  if (metric.find('[') != std::string::npos) return metric;
  if (auto u = detail::metric_unit(store, metric)) return metric + " [" + *u + "]";
  return metric + " (unit not recorded)";
}

std::string trim(const std::string& text) {
  const auto b = text.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return text.substr(b, text.find_last_not_of(" \t\r\n") + 1 - b);
}

}  // namespace

std::optional<std::string> created_text(const store::StudyStore& store) {
  if (auto v = store.meta("created")) return trim(*v);
  const auto unix_text = store.meta("created_unix");
  if (!unix_text) return std::nullopt;
  char* end = nullptr;
  const double t = std::strtod(unix_text->c_str(), &end);
  if (end == unix_text->c_str() || !std::isfinite(t)) return *unix_text;
  // Seconds since the epoch as UTC ISO 8601.
  const std::time_t tt = static_cast<std::time_t>(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return std::string(buf);
}

void write_report(const ReportPage& page, const std::string& dir) {
  std::set<std::string> names;
  for (const Figure& f : page.figures) {
    if (!names.insert(f.name).second) {
      throw std::invalid_argument("report '" + page.title + "': two figures are named '" + f.name +
                                  "'");
    }
  }
  ensure_dir(dir);
  for (const Figure& f : page.figures) render_figure(f, dir);

  std::string h = page_head(page.title);
  h += "<header>\n<h1>" + html_escape(page.title) + "</h1>\n";
  if (!page.subtitle.empty()) h += "<p class=\"subtitle\">" + html_escape(page.subtitle) + "</p>\n";
  h += "</header>\n";
  if (!page.facts.empty()) {
    h += "<h2>Facts</h2>\n<table class=\"facts\">\n<tbody>\n";
    for (const auto& [what, value] : page.facts) {
      h += "<tr><th>" + html_escape(what) + "</th><td>" + html_escape(value) + "</td></tr>\n";
    }
    h += "</tbody>\n</table>\n";
  }
  h += "<h2>Claims</h2>\n" + claims_table(page.claims);
  h += "<h2>Figures</h2>\n";
  if (page.figures.empty()) h += "<p>No figures.</p>\n";
  // Figure names are restricted to [A-Za-z0-9_.-], so they are safe in a URL as they are.
  for (const Figure& f : page.figures) {
    const std::string n = html_escape(f.name);
    h += "<figure id=\"" + n + "\">\n<img src=\"" + n + ".svg\" alt=\"" + html_escape(f.title) +
         "\">\n<figcaption>" + html_escape(f.title) + " <a href=\"" + n +
         ".png\">PNG</a><a href=\"" + n + ".csv\">CSV</a><a href=\"" + n +
         ".gp\">gnuplot script</a></figcaption>\n</figure>\n";
  }
  h += "</body>\n</html>\n";
  detail::write_file((fs::path(dir) / "index.html").string(), h);
}

ReportPage default_report(const store::StudyStore& store) {
  ReportPage page;
  page.title = store.meta("name").value_or(
      store.meta("study").value_or(fs::path(store.path()).filename().string()));
  page.subtitle = trim(store.meta("description").value_or(""));
  page.claims = store.claims();

  // metric -> condition -> trial index -> one value per session.
  std::map<std::string, std::map<std::string, std::map<int, std::vector<double>>>> data;
  std::map<std::string, int> sessions_per_condition;
  std::size_t complete = 0, aborted = 0;
  const std::vector<store::SessionRecord> sessions = store.sessions();
  for (const store::SessionRecord& s : sessions) {
    ++sessions_per_condition[s.condition];
    for (const store::TrialRecord& t : store.trials(s.id)) {
      if (t.status == store::TrialStatus::kAborted) {
        ++aborted;
        continue;
      }
      ++complete;
      const std::string& condition = t.condition.empty() ? s.condition : t.condition;
      for (const auto& [metric, value] : t.metrics) {
        if (std::isfinite(value)) data[metric][condition][t.index].push_back(value);
      }
    }
  }

  // One figure per metric: mean +- SE over sessions at each trial index, a series per condition.
  std::set<std::string> used;
  for (const auto& [metric, by_condition] : data) {
    Figure f;
    std::string name = "metric_" + sanitize_name(metric);
    for (int k = 2; !used.insert(name).second; ++k) {
      name = "metric_" + sanitize_name(metric) + "_" + std::to_string(k);
    }
    f.name = name;
    f.xlabel = "trial";
    f.ylabel = metric_axis_label(store, metric);
    std::size_t n_lo = std::numeric_limits<std::size_t>::max(), n_hi = 0;
    for (const auto& [condition, by_index] : by_condition) {
      Series s;
      s.label = condition.empty() ? "(no condition)" : condition;
      s.style = by_index.size() <= 40 ? "linespoints" : "lines";
      for (const auto& [index, values] : by_index) {
        const analysis::MeanSe m = analysis::mean_se(values);
        s.x.push_back(index);
        s.y.push_back(m.mean);
        s.se.push_back(m.se);
        n_lo = std::min(n_lo, m.n);
        n_hi = std::max(n_hi, m.n);
      }
      f.series.push_back(std::move(s));
    }
    const std::string n_text =
        n_lo == n_hi ? std::to_string(n_lo) : std::to_string(n_lo) + "-" + std::to_string(n_hi);
    f.title = n_hi == 1
                  ? metric + " (one session per condition, no SE)"
                  : metric + ": mean \xC2\xB1 SE over sessions (n = " + n_text + " per point)";
    page.figures.push_back(std::move(f));
  }

  page.facts.emplace_back("study file", fs::path(store.path()).filename().string());
  page.facts.emplace_back("schema version", std::to_string(store.schema_version()));
  if (auto v = store.meta("software_version")) page.facts.emplace_back("software version", *v);
  if (auto v = created_text(store)) page.facts.emplace_back("created", *v);
  page.facts.emplace_back("subjects", std::to_string(store.subjects().size()));
  std::string per;
  for (const auto& [condition, n] : sessions_per_condition) {
    per += (per.empty() ? "" : ", ") + (condition.empty() ? "(no condition)" : condition) + " " +
           std::to_string(n);
  }
  page.facts.emplace_back("sessions",
                          std::to_string(sessions.size()) + (per.empty() ? "" : " (" + per + ")"));
  page.facts.emplace_back("trials complete", std::to_string(complete));
  page.facts.emplace_back("trials aborted",
                          std::to_string(aborted) + (aborted ? " (left out of the figures)" : ""));
  page.facts.emplace_back("summary metrics", std::to_string(data.size()));
  return page;
}

void write_combined_index(const std::vector<std::pair<std::string, std::string>>& study_links,
                          const std::vector<store::Claim>& all_claims, const std::string& path) {
  ensure_dir(fs::path(path).parent_path());
  std::string h = page_head("armrehab studies");
  h += "<header>\n<h1>armrehab studies</h1>\n<p class=\"subtitle\">" +
       std::to_string(study_links.size()) + " studies, " + std::to_string(all_claims.size()) +
       " claims</p>\n</header>\n<h2>Studies</h2>\n";
  if (study_links.empty()) {
    h += "<p>No studies.</p>\n";
  } else {
    h += "<ul class=\"studies\">\n";
    for (const auto& [label, href] : study_links) {
      h += "<li><a href=\"" + html_escape(href) + "\">" + html_escape(label) + "</a></li>\n";
    }
    h += "</ul>\n";
  }
  h += "<h2>Claims</h2>\n" + claims_table(all_claims);
  h += "</body>\n</html>\n";
  detail::write_file(path, h);
}

}  // namespace armrehab::report
