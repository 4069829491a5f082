#include "armrehab/report/sweep_report.hpp"

#include <cmath>
#include <cstdio>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <set>
#include <stdexcept>

#include "armrehab/protocol/aan_patients.hpp"
#include "armrehab/protocol/aan_study.hpp"
#include "armrehab/protocol/arm_support_study.hpp"
#include "armrehab/protocol/interaction_study.hpp"
#include "armrehab/protocol/transparency_study.hpp"
#include "armrehab/report/figure.hpp"
#include "armrehab/report/study_report.hpp"
#include "armrehab/report/study_run.hpp"
#include "armrehab/store/merge.hpp"
#include "armrehab/store/study_sink.hpp"
#include "gnuplot.hpp"
#include "html.hpp"
#include "text.hpp"

namespace armrehab::report {
namespace {

using detail::html_escape;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// The axes a claim's heat map draws (x, y) and the ones its panels stand for: the axes with more
// than one value, in the file's order; -1 where there is none.
struct Layout {
  int x = -1, y = -1;
  std::vector<int> panels;
};

Layout layout(const protocol::SweepSpec& spec) {
  Layout l;
  for (int a = 0; a < static_cast<int>(spec.axes.size()); ++a) {
    if (spec.axes[a].values.size() < 2) continue;
    if (l.x < 0) l.x = a;
    else if (l.y < 0) l.y = a;
    else l.panels.push_back(a);
  }
  return l;
}

int index_of(const protocol::SweepAxis& axis, const std::string& value) {
  for (std::size_t i = 0; i < axis.values.size(); ++i)
    if (axis.values[i] == value) return static_cast<int>(i);
  return -1;
}

std::string tics(const protocol::SweepAxis& axis) {
  std::string t = "(";
  for (std::size_t i = 0; i < axis.values.size(); ++i) {
    t += (i ? ", " : "") + detail::gp_string(axis.values[i]) + " " + std::to_string(i);
  }
  return t + ")";
}

// One claim's heat map: data file (one block per panel) and script, rendered to PNG and SVG.
void heat_map(const protocol::SweepSpec& spec, const std::vector<std::vector<store::Claim>>& claims,
              const std::string& id, const std::string& name, const std::string& dir) {
  const Layout l = layout(spec);
  // Panels: every combination of the panel axes' values, in point order.
  std::vector<std::string> panel_keys;
  std::map<std::string, int> panel_of;
  std::ofstream dat(dir + "/" + name + ".csv");
  std::vector<std::string> blocks;
  for (std::size_t p = 0; p < spec.points.size(); ++p) {
    std::string key;
    for (int a : l.panels) key += (key.empty() ? "" : ", ") + spec.axes[a].key + " = " + spec.points[p].values[a];
    if (!panel_of.count(key)) {
      panel_of[key] = static_cast<int>(panel_keys.size());
      panel_keys.push_back(key);
      blocks.emplace_back("# x,y,value,holds,label (x, y: indices of the axes' values)\n");
    }
    const store::Claim* c = nullptr;
    for (const auto& x : claims[p])
      if (x.id == id) c = &x;
    const int xi = l.x >= 0 ? index_of(spec.axes[l.x], spec.points[p].values[l.x]) : 0;
    const int yi = l.y >= 0 ? index_of(spec.axes[l.y], spec.points[p].values[l.y]) : 0;
    const double v = c != nullptr ? claim_number(c->value) : NAN;
    const std::string label = c == nullptr ? "missing" : (c->holds ? "holds" : "FAILS") +
                                                             (std::isfinite(v) ? " " + num(v) : "");
    blocks[panel_of[key]] += std::to_string(xi) + "," + std::to_string(yi) + "," +
                             (std::isfinite(v) ? num(v) : "NaN") + "," + (c != nullptr && c->holds ? "1" : "0") +
                             ",\"" + label + "\"\n";
  }
  for (std::size_t b = 0; b < blocks.size(); ++b) dat << blocks[b] << (b + 1 < blocks.size() ? "\n\n" : "");
  dat.close();

  const int panels = static_cast<int>(panel_keys.size());
  const int cols = panels <= 3 ? panels : 3, rows = (panels + cols - 1) / cols;
  const int nx = l.x >= 0 ? static_cast<int>(spec.axes[l.x].values.size()) : 1;
  const int ny = l.y >= 0 ? static_cast<int>(spec.axes[l.y].values.size()) : 1;
  std::string body;
  body += "set multiplot layout " + std::to_string(rows) + "," + std::to_string(cols) + " title " +
          detail::gp_string("claim " + id + ": headline value (colour) and verdict, " + spec.study + " sweep") + "\n";
  for (int p = 0; p < panels; ++p) {
    body += "set title " + detail::gp_string(panel_keys[p]) + "\n";
    body += "plot data index " + std::to_string(p) +
            " using 1:2:(0.5):(0.5):3 with boxxyerror fs solid 1.0 lc palette notitle, \\\n"
            "     data index " + std::to_string(p) + " using 1:2:5 with labels tc rgb '#000000' notitle\n";
  }
  body += "unset multiplot\n";
  std::string g = "# " + spec.study + " sweep (" + spec.file + "): claim " + id + "\n";
  g += "data = '" + name + ".csv'\nset datafile separator ','\n";
  g += "set xlabel " + detail::gp_string(l.x >= 0 ? spec.axes[l.x].key : "") + "\n";
  g += "set ylabel " + detail::gp_string(l.y >= 0 ? spec.axes[l.y].key : "") + "\n";
  g += "set xrange [-0.5:" + num(nx - 0.5) + "]\nset yrange [-0.5:" + num(ny - 0.5) + "]\n";
  g += l.x >= 0 ? "set xtics " + tics(spec.axes[l.x]) + "\n" : "set xtics ('' 0)\n";
  g += l.y >= 0 ? "set ytics " + tics(spec.axes[l.y]) + "\n" : "set ytics ('' 0)\n";
  g += "set cblabel 'headline value'\nset palette defined (0 '#440154', 1 '#31688e', 2 '#35b779', 3 '#fde725')\n";
  g += "set style fill solid\nset datafile missing 'NaN'\n";
  const std::string size = std::to_string(520 * cols + 120) + "," + std::to_string(420 * rows + 80);
  g += "set terminal pngcairo size " + size + " noenhanced font 'DejaVu Sans,12' background rgb 'white'\n";
  g += "set output '" + name + ".png'\n" + body;
  g += "set terminal svg size " + size + " dynamic noenhanced font 'DejaVu Sans,12' background rgb 'white'\n";
  g += "set output '" + name + ".svg'\n" + body + "unset output\n";
  std::ofstream(dir + "/" + name + ".gp") << g;
  detail::run_gnuplot("sweep report", dir, name);
}

std::string csv_field(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

std::vector<store::Claim> point_claims(const store::StudyStore& sweep_store, const protocol::SweepPoint& point,
                                       const PointStudy& study) {
  store::StudyStore mem(":memory:");
  store::CopyOptions o;
  o.prefix = point.tag + "/";
  o.strip_prefix = true;
  o.signals = study.signals_for_claims;
  store::copy_sessions(sweep_store, mem, o);
  return store::to_claims(study.claims(mem));
}

double claim_number(const std::string& text) {
  // After a label ("mean Kp used in trial 26 -> 31: EEB 187.9"), the number is the label's value.
  const std::size_t colon = text.find(": ");
  const std::string value = colon == std::string::npos ? text : text.substr(colon + 2);
  for (std::size_t i = 0; i < value.size(); ++i) {
    const char c = value[i];
    const bool starts = (c >= '0' && c <= '9') ||
                        ((c == '-' || c == '+' || c == '.') && i + 1 < value.size() &&
                         ((value[i + 1] >= '0' && value[i + 1] <= '9') || value[i + 1] == '.'));
    // A digit inside a word ("S1", "kp2") is not a number.
    const bool in_word = i > 0 && (std::isalpha(static_cast<unsigned char>(value[i - 1])) || value[i - 1] == '_');
    if (!starts || in_word) continue;
    char* end = nullptr;
    const double v = std::strtod(value.c_str() + i, &end);
    if (end != value.c_str() + i && std::isfinite(v)) return v;
  }
  return NAN;
}

void write_sweep_report(const protocol::SweepSpec& spec, const std::vector<std::vector<store::Claim>>& claims,
                        const std::string& dir) {
  if (claims.size() != spec.points.size()) throw std::invalid_argument("sweep report: one claims list per point");
  detail::ensure_dir(dir);
  // The claims in the order the first point that has them lists them.
  std::vector<std::string> ids;
  std::map<std::string, std::string> statement;
  for (const auto& list : claims) {
    for (const auto& c : list) {
      if (statement.count(c.id)) continue;
      ids.push_back(c.id);
      statement[c.id] = c.statement + " (" + c.source + ")";
    }
  }
  std::ofstream csv(dir + "/sweep_claims.csv");
  csv << "claim";
  for (const auto& a : spec.axes) csv << "," << csv_field(a.key);
  csv << ",holds,headline_value,value\n";

  std::string h = detail::page_head(spec.study + " sweep: " + spec.file);
  h += "<h1>" + html_escape(spec.study) + " sweep</h1>\n<p>Sweep file <code>" + html_escape(spec.file) +
       "</code>, base configuration <code>" + html_escape(spec.base) + "</code>, " +
       std::to_string(spec.points.size()) + " points. Axes: ";
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    h += (a ? "; " : "") + std::string("<code>") + html_escape(spec.axes[a].key) + "</code>" +
         (spec.axes[a].config_key.empty() ? "" : " (" + html_escape(spec.axes[a].config_key) + ")") + " = ";
    for (std::size_t i = 0; i < spec.axes[a].values.size(); ++i) h += (i ? ", " : "") + html_escape(spec.axes[a].values[i]);
  }
  h += ".</p>\n";
  for (const std::string& id : ids) {
    const std::string name = "sweep_" + sanitize_name(id);
    int held = 0, present = 0;
    std::string rows;
    for (std::size_t p = 0; p < spec.points.size(); ++p) {
      const store::Claim* c = nullptr;
      for (const auto& x : claims[p])
        if (x.id == id) c = &x;
      rows += "<tr>";
      for (const auto& v : spec.points[p].values) rows += "<td>" + html_escape(v) + "</td>";
      csv << csv_field(id);
      for (const auto& v : spec.points[p].values) csv << "," << csv_field(v);
      if (c == nullptr) {
        rows += "<td>(not checked)</td><td></td></tr>\n";
        csv << ",,,\n";
        continue;
      }
      ++present;
      held += c->holds;
      const double v = claim_number(c->value);
      rows += "<td>" + html_escape(c->value) + "</td>" + detail::verdict_cell(c->holds) + "</tr>\n";
      csv << "," << (c->holds ? 1 : 0) << "," << (std::isfinite(v) ? num(v) : "") << "," << csv_field(c->value) << "\n";
    }
    heat_map(spec, claims, id, name, dir);
    h += "<h2 id=\"" + html_escape(name) + "\">" + html_escape(id) + "</h2>\n<p>" + html_escape(statement[id]) +
         " &mdash; holds at " + std::to_string(held) + " of " + std::to_string(present) + " points.</p>\n";
    h += "<table class=\"claims\">\n<thead><tr>";
    for (const auto& a : spec.axes) h += "<th>" + html_escape(a.key) + "</th>";
    h += "<th>ours</th><th>verdict</th></tr></thead>\n<tbody>\n" + rows + "</tbody>\n</table>\n";
    h += detail::figure_html(name, "claim " + id + " over the axes",
                             "Colour: the claim's headline value (the first number of its value text after its first colon); label: the verdict.");
  }
  h += "</body>\n</html>\n";
  std::ofstream(dir + "/index.html") << h;
}

}  // namespace armrehab::report
