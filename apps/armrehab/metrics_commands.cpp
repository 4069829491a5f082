// armrehab metrics smoothness, armrehab metrics reach: movement-quality metrics of a CSV recording.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "armrehab/analysis/metrics.hpp"
#include "commands.hpp"

namespace armrehab::app {
namespace {

// A CSV file split into trimmed fields; a first row that is not all numbers is the header.
struct Csv {
  std::string path;
  std::vector<std::string> header;  // empty without a header row
  std::vector<std::vector<std::string>> rows;
  std::vector<std::size_t> line;  // file line number of each row
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") + 1 - b);
}

std::optional<double> to_number(const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size()) return std::nullopt;
  return v;
}

Csv read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the file");
  Csv csv;
  csv.path = path;
  std::string text;
  for (std::size_t no = 1; std::getline(in, text); ++no) {
    if (trim(text).empty()) continue;
    std::vector<std::string> fields;
    std::size_t from = 0;
    for (;;) {
      const auto comma = text.find(',', from);
      fields.push_back(
          trim(text.substr(from, comma == std::string::npos ? std::string::npos : comma - from)));
      if (comma == std::string::npos) break;
      from = comma + 1;
    }
    const bool numeric = std::all_of(fields.begin(), fields.end(),
                                     [](const std::string& f) { return to_number(f).has_value(); });
    if (csv.rows.empty() && csv.header.empty() && !numeric) {
      csv.header = fields;
      continue;
    }
    if (!csv.rows.empty() && fields.size() != csv.rows.front().size()) {
      throw std::invalid_argument(path + ": line " + std::to_string(no) + " has " +
                                  std::to_string(fields.size()) + " fields, expected " +
                                  std::to_string(csv.rows.front().size()));
    }
    csv.rows.push_back(fields);
    csv.line.push_back(no);
  }
  if (csv.rows.empty()) throw std::invalid_argument(path + ": no data rows");
  if (!csv.header.empty() && csv.header.size() != csv.rows.front().size()) {
    throw std::invalid_argument(path + ": the header has " + std::to_string(csv.header.size()) +
                                " fields, the data " + std::to_string(csv.rows.front().size()));
  }
  return csv;
}

std::size_t column_index(const Csv& csv, const std::string& name) {
  if (csv.header.empty()) {
    throw std::invalid_argument(csv.path + ": column '" + name +
                                "' requested but the file has no header row");
  }
  const auto it = std::find(csv.header.begin(), csv.header.end(), name);
  if (it == csv.header.end())
    throw std::invalid_argument(csv.path + ": no column named '" + name + "'");
  return static_cast<std::size_t>(it - csv.header.begin());
}

// The finite numbers of column c; names the line and column of a bad value.
std::vector<double> column(const Csv& csv, std::size_t c) {
  std::vector<double> out;
  out.reserve(csv.rows.size());
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const std::string& f = csv.rows[r][c];
    const std::optional<double> v = to_number(f);
    if (!v || !std::isfinite(*v)) {
      throw std::invalid_argument(csv.path + ": line " + std::to_string(csv.line[r]) + " column " +
                                  std::to_string(c + 1) + ": '" + f + "' is not a finite number");
    }
    out.push_back(*v);
  }
  return out;
}

Vec3 parse_point(const std::string& option, const std::string& text) {
  const std::vector<double> v = parse_list(option, text);
  if (v.size() != 3) {
    throw std::invalid_argument(option + ": '" + text + "' must be three numbers x,y,z [m]");
  }
  return Vec3(v[0], v[1], v[2]);
}

struct SmoothnessOptions {
  std::string csv;
  double fs = 0;
  std::string column;
  double fc = 10.0;
  double amp_th = 0.05;
  int pad = 4;
};

void smoothness(const SmoothnessOptions& o) {
  const Csv csv = read_csv(o.csv);
  std::size_t c = 0;
  if (!o.column.empty()) {
    c = column_index(csv, o.column);
  } else if (csv.rows.front().size() != 1) {
    throw std::invalid_argument(o.csv + ": " + std::to_string(csv.rows.front().size()) +
                                " columns; name the speed column with --column");
  }
  const std::vector<double> v = column(csv, c);
  const double s = analysis::sparc(v, o.fs, o.fc, o.amp_th, o.pad);
  const double l = analysis::sal(v, o.fs, 20.0, o.pad);
  std::cout << nlohmann::json{{"sparc", s}, {"sal", l}}.dump() << "\n";
}

struct ReachOptions {
  std::string csv;
  std::string target;
  std::string home;
};

void reach(const ReachOptions& o) {
  const Vec3 target = parse_point("--target", o.target);
  const Csv csv = read_csv(o.csv);
  if (csv.header.empty())
    throw std::invalid_argument(o.csv + ": needs a header row with columns t,x,y,z");
  const std::vector<double> t = column(csv, column_index(csv, "t"));
  const std::vector<double> x = column(csv, column_index(csv, "x"));
  const std::vector<double> y = column(csv, column_index(csv, "y"));
  const std::vector<double> z = column(csv, column_index(csv, "z"));
  if (t.size() < analysis::kMinMetricSamples) {
    throw std::invalid_argument(o.csv + ": " + std::to_string(t.size()) +
                                " samples, need at least " +
                                std::to_string(analysis::kMinMetricSamples));
  }
  // fs from the mean step; every step within 1e-6 (relative) of it.
  const double dt = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  if (!(dt > 0)) throw std::invalid_argument(o.csv + ": the time column does not increase");
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    const double step = t[k + 1] - t[k];
    if (std::abs(step - dt) > 1e-6 * dt) {
      throw std::invalid_argument(o.csv + ": non-uniform sampling at line " +
                                  std::to_string(csv.line[k + 1]) + ": step " +
                                  std::to_string(step) + " s, mean step " + std::to_string(dt) +
                                  " s (tolerance 1e-6 relative)");
    }
  }
  analysis::Trajectory traj;
  traj.fs = 1.0 / dt;
  traj.t0 = t.front();
  for (std::size_t k = 0; k < t.size(); ++k) traj.p.emplace_back(x[k], y[k], z[k]);
  const Vec3 home = o.home.empty() ? traj.p.front() : parse_point("--home", o.home);

  const std::vector<double> v = analysis::speed(traj);
  const double t1 = traj.t0 + 1.0;
  nlohmann::json out = {{"peak_speed", analysis::peak_speed(traj)},
                        {"time_of_peak_speed", analysis::time_of_peak_speed(traj)},
                        {"sparc", analysis::sparc(v, traj.fs)},
                        {"sal", analysis::sal(v, traj.fs)},
                        {"curvature", analysis::curvature(traj, home, t1)},
                        {"accuracy", analysis::accuracy(traj, target, t1)}};
  std::cout << out.dump() << "\n";
}

}  // namespace

void register_metrics_commands(CLI::App& app) {
  auto* metrics = app.add_subcommand("metrics", "Movement-quality metrics of a CSV recording");
  metrics->require_subcommand(1);

  auto so = std::make_shared<SmoothnessOptions>();
  auto* sm = metrics->add_subcommand("smoothness",
                                     "SPARC and SAL of a speed profile: {\"sparc\", \"sal\"}");
  sm->add_option("--csv", so->csv, "CSV: one speed value per row, or a named column (header row)")
      ->required();
  sm->add_option("--fs", so->fs, "sampling rate [Hz]")->required();
  sm->add_option("--column", so->column, "name of the speed column (needs a header row)");
  sm->add_option("--fc", so->fc, "SPARC cut-off frequency [Hz]")->capture_default_str();
  sm->add_option("--amp-th", so->amp_th, "SPARC amplitude threshold, in (0, 1)")
      ->capture_default_str();
  sm->add_option("--pad", so->pad, "zero-padding level, nfft = 2^(ceil(log2 n) + pad), in [0, 10]")
      ->capture_default_str();
  sm->callback([so] { smoothness(*so); });

  auto ro = std::make_shared<ReachOptions>();
  auto* re = metrics->add_subcommand(
      "reach", "Peak speed, time of peak speed, SPARC, SAL, curvature, accuracy");
  re->add_option("--csv", ro->csv, "CSV with header and columns t,x,y,z [s, m], uniformly sampled")
      ->required();
  re->add_option("--target", ro->target, "target position x,y,z [m]")->required();
  re->add_option("--home", ro->home, "home position x,y,z [m] (default: the first sample)");
  re->callback([ro] { reach(*ro); });
}

}  // namespace armrehab::app
