// armrehab stats wilcoxon
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "armrehab/analysis/wilcoxon.hpp"
#include "commands.hpp"

namespace armrehab::app {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(trim(item));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// Two columns of paired samples with a header row; blank lines are skipped.
void read_pairs(const std::string& path, std::vector<double>& x, std::vector<double>& y) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("--csv " + path + ": cannot open the file");
  std::string line;
  std::size_t line_no = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const std::vector<std::string> fields = split_fields(line);
    if (fields.size() != 2) {
      throw std::invalid_argument(path + ":" + std::to_string(line_no) +
                                  ": expected 2 columns, got " + std::to_string(fields.size()));
    }
    if (!header) {
      header = true;
      continue;
    }
    for (std::size_t c = 0; c < 2; ++c) {
      std::size_t used = 0;
      double v = 0;
      try {
        v = std::stod(fields[c], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != fields[c].size() || !std::isfinite(v)) {
        throw std::invalid_argument(path + ":" + std::to_string(line_no) + ": column " +
                                    std::to_string(c + 1) + " value '" + fields[c] +
                                    "' is not a finite number");
      }
      (c == 0 ? x : y).push_back(v);
    }
  }
  if (!header) throw std::invalid_argument(path + ": empty file, expected a header row and pairs");
  if (x.empty()) throw std::invalid_argument(path + ": no data rows after the header");
}

void stats_wilcoxon(const std::string& path, bool exact, bool no_correction) {
  std::vector<double> x, y;
  read_pairs(path, x, y);
  const analysis::WilcoxonResult r =
      analysis::wilcoxon_signed_rank(x, y, {.exact = exact, .correct = !no_correction});
  nlohmann::json out = {{"n", r.n},
                        {"v", r.v},
                        {"p_value", r.p_value},
                        {"method", r.method},
                        {"correction", r.correction}};
  std::cout << out.dump() << "\n";
}

}  // namespace

void register_stats_commands(CLI::App& app) {
  auto* stats = app.add_subcommand("stats", "Statistical tests on recorded data, as JSON");
  stats->require_subcommand(1);
  auto* wil = stats->add_subcommand(
      "wilcoxon", "Paired two-sided Wilcoxon signed-rank test (R's wilcox.test conventions)");
  static std::string csv;
  static bool exact = false, no_correction = false;
  wil->add_option("--csv", csv, "CSV with a header row and two columns of paired samples")
      ->required();
  wil->add_flag("--exact", exact,
                "force an exact p-value (sign-flip permutation with ties or zeros)");
  wil->add_flag("--no-correction", no_correction,
                "no continuity correction in the normal approximation");
  wil->callback([] { stats_wilcoxon(csv, exact, no_correction); });
}

}  // namespace armrehab::app
