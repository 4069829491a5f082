#pragma once
// Descriptive statistics of a sample: mean, standard deviation and standard error, and the
// quartiles by R's default definition (quantile type 7), so that numbers in our reports can be
// checked against R, numpy (method "linear") and MATLAB's prctile with the same method.

#include <cstddef>
#include <span>

namespace armrehab::analysis {

struct Summary {
  std::size_t n = 0;
  double mean = 0;
  double sd = 0;      // sample standard deviation, divisor n - 1; NaN when n == 1
  double se = 0;      // standard error of the mean, sd / sqrt(n); NaN when n == 1
  double median = 0;  // quantile(0.5)
  double q1 = 0;      // quantile(0.25)
  double q3 = 0;      // quantile(0.75)
  double iqr = 0;     // q3 - q1
  double min = 0;
  double max = 0;
};

struct MeanSe {
  std::size_t n = 0;
  double mean = 0;
  double se = 0;  // sd / sqrt(n) with sd on n - 1; NaN when n == 1
};

// Quantile p in [0, 1] of x by R's type 7: with the sorted sample x(1) <= ... <= x(n),
//   h = (n - 1) p,  Q(p) = x(floor h + 1) + (h - floor h) (x(floor h + 2) - x(floor h + 1)).
// Throws std::invalid_argument on empty or non-finite x or p outside [0, 1].
double quantile(std::span<const double> x, double p);

// n, mean, sd (n - 1), se, median, quartiles (type 7), IQR, min and max.
// Throws std::invalid_argument on empty input or a non-finite value (naming its position).
Summary summarize(std::span<const double> x);

// Mean and standard error only; same errors as summarize().
MeanSe mean_se(std::span<const double> x);

// Percent change from `from` to `to`: 100 (to - from) / |from|.
// Throws std::invalid_argument when from == 0 or either value is not finite.
double percent_change(double from, double to);

}  // namespace armrehab::analysis
