#include "armrehab/analysis/descriptive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace armrehab::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_sample(std::span<const double> x, const char* who) {
  if (x.empty()) throw std::invalid_argument(std::string(who) + ": empty sample");
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      throw std::invalid_argument(std::string(who) + ": value " + std::to_string(x[i]) +
                                  " at position " + std::to_string(i) + " is not finite");
    }
  }
}

// Type-7 quantile of an already sorted, checked sample.
double sorted_quantile(const std::vector<double>& s, double p) {
  const double h = static_cast<double>(s.size() - 1) * p;
  const double lo = std::floor(h);
  const auto j = static_cast<std::size_t>(lo);
  if (j + 1 >= s.size()) return s.back();
  return s[j] + (h - lo) * (s[j + 1] - s[j]);
}

// Two-pass mean and sum of squared deviations (stable for large offsets).
void mean_ss(std::span<const double> x, double& mean, double& ss) {
  double sum = 0;
  for (double v : x) sum += v;
  mean = sum / static_cast<double>(x.size());
  ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
}

}  // namespace

double quantile(std::span<const double> x, double p) {
  check_sample(x, "quantile");
  if (!(p >= 0 && p <= 1)) {
    throw std::invalid_argument("quantile: p = " + std::to_string(p) + " is outside [0, 1]");
  }
  std::vector<double> s(x.begin(), x.end());
  std::sort(s.begin(), s.end());
  return sorted_quantile(s, p);
}

MeanSe mean_se(std::span<const double> x) {
  check_sample(x, "mean_se");
  MeanSe r;
  r.n = x.size();
  double ss = 0;
  mean_ss(x, r.mean, ss);
  // se = sd / sqrt(n), sd = sqrt(ss / (n - 1)).
  r.se = r.n < 2 ? kNaN : std::sqrt(ss / static_cast<double>(r.n - 1) / static_cast<double>(r.n));
  return r;
}

Summary summarize(std::span<const double> x) {
  check_sample(x, "summarize");
  Summary r;
  r.n = x.size();
  double ss = 0;
  mean_ss(x, r.mean, ss);
  r.sd = r.n < 2 ? kNaN : std::sqrt(ss / static_cast<double>(r.n - 1));
  r.se = r.n < 2 ? kNaN : r.sd / std::sqrt(static_cast<double>(r.n));
  // Order statistics from one sorted copy.
  std::vector<double> s(x.begin(), x.end());
  std::sort(s.begin(), s.end());
  r.min = s.front();
  r.max = s.back();
  r.q1 = sorted_quantile(s, 0.25);
  r.median = sorted_quantile(s, 0.5);
  r.q3 = sorted_quantile(s, 0.75);
  r.iqr = r.q3 - r.q1;
  return r;
}

double percent_change(double from, double to) {
  if (!std::isfinite(from) || !std::isfinite(to)) {
    throw std::invalid_argument("percent_change: from = " + std::to_string(from) +
                                ", to = " + std::to_string(to) + ": both must be finite");
  }
  if (from == 0) throw std::invalid_argument("percent_change: from = 0, the change is undefined");
  return 100.0 * (to - from) / std::abs(from);
}

}  // namespace armrehab::analysis
