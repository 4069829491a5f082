#include "armrehab/report/figure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "text.hpp"

namespace armrehab::report {
namespace {

namespace fs = std::filesystem;
using detail::csv_field;
using detail::format_number;

// Okabe-Ito colours (distinguishable with colour-vision deficiency); after these, dashes.
constexpr const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                    "#E69F00", "#56B4E9", "#000000"};
constexpr int kNumColours = 7;

bool valid_name(const std::string& name) {
  return !name.empty() && name.front() != '.' && sanitize_name(name) == name;
}

// A gnuplot single-quoted string: no escapes inside, a quote is written twice.
std::string gp_string(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'')
      out += "''";
    else if (c == '\n' || c == '\r')
      out += ' ';
    else
      out += c;
  }
  return out + "'";
}

// A POSIX-shell single-quoted word.
std::string shell_word(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

void validate(const Figure& f) {
  const std::string who = "figure '" + f.name + "'";
  if (!valid_name(f.name)) {
    throw std::invalid_argument(who +
                                ": the name must be letters, digits, '_', '-' or '.', not "
                                "starting with '.' (sanitize_name() makes one)");
  }
  if (f.xlabel.empty() || f.ylabel.empty()) {
    throw std::invalid_argument(who + ": both axis labels are required, with their units");
  }
  if (f.series.empty()) throw std::invalid_argument(who + ": has no series");
  for (const Series& s : f.series) {
    const std::string ws = who + ", series '" + s.label + "'";
    if (s.x.empty()) throw std::invalid_argument(ws + ": has no points");
    if (s.y.size() != s.x.size()) {
      throw std::invalid_argument(ws + ": " + std::to_string(s.x.size()) + " x but " +
                                  std::to_string(s.y.size()) + " y values");
    }
    if (!s.se.empty() && s.se.size() != s.x.size()) {
      throw std::invalid_argument(ws + ": " + std::to_string(s.se.size()) + " se values for " +
                                  std::to_string(s.x.size()) + " points (want 0 or the same)");
    }
    if (s.style != "lines" && s.style != "linespoints" && s.style != "points") {
      throw std::invalid_argument(ws + ": style '" + s.style +
                                  "' is not one of lines, linespoints, points");
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || std::isinf(s.y[i]) || (!s.se.empty() && std::isinf(s.se[i]))) {
        throw std::invalid_argument(ws + ": point " + std::to_string(i) +
                                    " has a non-finite x or an infinite y or se");
      }
    }
  }
}

std::string make_csv(const Figure& f) {
  std::string out;
  // Header: "<label>: <xlabel>", "<label>: <ylabel>", "<label>: SE of <ylabel>".
  bool first = true;
  auto cell = [&](const std::string& text) {
    if (!first) out += ',';
    out += text;
    first = false;
  };
  std::size_t rows = 0;
  for (const Series& s : f.series) {
    cell(csv_field(s.label + ": " + f.xlabel));
    cell(csv_field(s.label + ": " + f.ylabel));
    if (!s.se.empty()) cell(csv_field(s.label + ": SE of " + f.ylabel));
    rows = std::max(rows, s.x.size());
  }
  out += '\n';
  // One row per point; a series shorter than the longest leaves empty cells.
  for (std::size_t r = 0; r < rows; ++r) {
    first = true;
    for (const Series& s : f.series) {
      const bool has = r < s.x.size();
      cell(has ? format_number(s.x[r]) : "");
      cell(has ? format_number(s.y[r]) : "");
      if (!s.se.empty()) cell(has ? format_number(s.se[r]) : "");
    }
    out += '\n';
  }
  return out;
}

// Integral x everywhere (e.g. trial indices): integer tics at a round step, at most ~12 of them.
std::string integer_xtics(const Figure& f) {
  double lo = INFINITY, hi = -INFINITY;
  for (const Series& s : f.series) {
    for (double x : s.x) {
      if (x != std::round(x)) return "";
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  }
  double step = 1;
  for (int k = 0; (hi - lo) / step > 12 && k < 30; ++k) step *= (k % 3 == 1) ? 2.5 : 2;
  char buf[96];
  std::snprintf(buf, sizeof buf, "set xtics %s\nset format x '%%.0f'\n",
                format_number(step).c_str());
  return buf;
}

std::string make_script(const Figure& f) {
  const std::string& n = f.name;
  std::string g;
  g += "# " + f.title + "\n";
  g += "# Written by armrehab. Reads " + n + ".csv beside it and writes " + n + ".png and " + n +
       ".svg;\n# restyle at will and re-run from this directory: gnuplot " + n + ".gp\n\n";
  g += "set datafile separator ','\n";
  g += "set encoding utf8\n";
  g += "set title " + gp_string(f.title) + " font ',16'\n";
  g += "set xlabel " + gp_string(f.xlabel) + "\n";
  g += "set ylabel " + gp_string(f.ylabel) + "\n";
  g += "set key outside right top vertical Left reverse samplen 2.5 spacing 1.3 width 1\n";
  g += "set style line 100 lc rgb '#dcdcdc' lw 1 dt 1\n";
  g += "set grid xtics ytics ls 100, ls 100\n";
  g += "set border 3 lw 1.2\n";
  g += "set tics nomirror out\n";
  g += "set autoscale xfix\n";
  g += "set offsets graph 0.02, graph 0.02, graph 0.05, graph 0.05\n";
  g += integer_xtics(f);
  g += "set style fill transparent solid 0.22 noborder\n";
  for (std::size_t i = 0; i < f.series.size(); ++i) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "set linetype %zu lc rgb '%s' lw 2.5 dt %zu pt 7 ps 1.1\n",
                  i + 1, kColours[i % kNumColours], 1 + i / kNumColours);
    g += buf;
  }
  g += "data = '" + n + ".csv'\n\n";

  // Bands first so that every line is drawn over them; columns x, y (, se) per series.
  std::vector<std::string> bands, lines;
  int col = 1;
  for (std::size_t i = 0; i < f.series.size(); ++i) {
    const Series& s = f.series[i];
    const int cx = col, cy = col + 1, cse = col + 2;
    const std::string lt = std::to_string(i + 1);
    char buf[256];
    if (!s.se.empty()) {
      std::snprintf(buf, sizeof buf,
                    "data skip 1 using %d:($%d-$%d):($%d+$%d) with filledcurves lc %s notitle", cx,
                    cy, cse, cy, cse, lt.c_str());
      bands.push_back(buf);
    }
    std::snprintf(buf, sizeof buf, "data skip 1 using %d:%d with %s lt %s title ", cx, cy,
                  s.style.c_str(), lt.c_str());
    lines.push_back(buf + gp_string(s.label));
    col += s.se.empty() ? 2 : 3;
  }
  std::string plot = "plot ";
  bool first = true;
  for (const auto* list : {&bands, &lines}) {
    for (const std::string& p : *list) {
      plot += (first ? "" : ", \\\n     ") + p;
      first = false;
    }
  }
  g += "set terminal pngcairo size 1200,750 noenhanced font 'DejaVu Sans,14' background "
       "rgb 'white'\n";
  g += "set output '" + n + ".png'\n";
  g += plot + "\n\n";
  g += "set terminal svg size 1200,750 dynamic noenhanced font 'DejaVu Sans,14' background "
       "rgb 'white'\n";
  g += "set output '" + n + ".svg'\n";
  g += "replot\n";
  g += "unset output\n";
  return g;
}

}  // namespace

std::string sanitize_name(const std::string& text) {
  if (text.empty()) return "_";
  std::string out = text;
  for (char& c : out) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) c = '_';
  }
  if (out.front() == '.') out.front() = '_';
  return out;
}

void render_figure(const Figure& figure, const std::string& dir) {
  validate(figure);
  const std::string who = "figure '" + figure.name + "'";
  const fs::path base = fs::path(dir) / figure.name;
  const std::string png = base.string() + ".png", svg = base.string() + ".svg";
  detail::write_file(base.string() + ".csv", make_csv(figure));
  detail::write_file(base.string() + ".gp", make_script(figure));
  // Old images must not pass for new ones.
  std::error_code ec;
  fs::remove(png, ec);
  fs::remove(svg, ec);

  // Run the script from its directory, as a user would, collecting gnuplot's messages.
  const std::string cmd =
      "cd " + shell_word(dir) + " && gnuplot " + shell_word(figure.name + ".gp") + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) throw std::runtime_error(who + ": cannot start gnuplot");
  std::string messages;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) {
    if (messages.size() < 2000) messages += buf;
  }
  const int status = ::pclose(p);
  while (!messages.empty() && (messages.back() == '\n' || messages.back() == ' ')) {
    messages.pop_back();
  }
  for (char& c : messages) {
    if (c == '\n') c = ' ';
  }
  if (status != 0) {
    throw std::runtime_error(who + ": gnuplot failed on " + base.string() + ".gp (status " +
                             std::to_string(status) + ")" +
                             (messages.empty() ? "" : ": " + messages));
  }
  for (const std::string& out : {png, svg}) {
    if (!fs::exists(out) || fs::file_size(out) == 0) {
      throw std::runtime_error(who + ": gnuplot produced no or an empty " + out +
                               (messages.empty() ? "" : ": " + messages));
    }
  }
}

}  // namespace armrehab::report
