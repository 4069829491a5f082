// Descriptive statistics against values computed by hand and R's known results (quantile type 7).
#include "armrehab/analysis/descriptive.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace armrehab::analysis {
namespace {

TEST(Summarize, MatchesHandComputedValues) {
  // x = 2 4 4 4 5 5 7 9: mean 5, sum of squared deviations 32, sd = sqrt(32 / 7).
  // Type 7, n = 8: h(0.25) = 1.75 -> 4 + 0.75 (4 - 4) = 4; h(0.5) = 3.5 -> 4.5;
  // h(0.75) = 5.25 -> 5 + 0.25 (7 - 5) = 5.5 (R: summary(c(2,4,4,4,5,5,7,9))).
  const std::vector<double> x = {9, 4, 2, 5, 4, 7, 4, 5};
  const Summary s = summarize(x);
  EXPECT_EQ(s.n, 8u);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_DOUBLE_EQ(s.sd, std::sqrt(32.0 / 7.0));
  EXPECT_DOUBLE_EQ(s.se, std::sqrt(32.0 / 7.0) / std::sqrt(8.0));
  EXPECT_DOUBLE_EQ(s.q1, 4.0);
  EXPECT_DOUBLE_EQ(s.median, 4.5);
  EXPECT_DOUBLE_EQ(s.q3, 5.5);
  EXPECT_DOUBLE_EQ(s.iqr, 1.5);
  EXPECT_DOUBLE_EQ(s.min, 2.0);
  EXPECT_DOUBLE_EQ(s.max, 9.0);
}

TEST(Summarize, MatchesRSummaryOfMtcarsMpg) {
  // R: summary(mtcars$mpg) -> 10.40 15.43 19.20 20.09 22.80 33.90; sd(mtcars$mpg) = 6.026948;
  // quantile(mtcars$mpg, 0.25) = 15.425.
  const std::vector<double> mpg = {21.0, 21.0, 22.8, 21.4, 18.7, 18.1, 14.3, 24.4, 22.8, 19.2, 17.8,
                                   16.4, 17.3, 15.2, 10.4, 10.4, 14.7, 32.4, 30.4, 33.9, 21.5, 15.5,
                                   15.2, 13.3, 19.2, 27.3, 26.0, 30.4, 15.8, 19.7, 15.0, 21.4};
  const Summary s = summarize(mpg);
  EXPECT_EQ(s.n, 32u);
  EXPECT_NEAR(s.mean, 20.090625, 1e-12);
  EXPECT_NEAR(s.sd, 6.026948, 5e-7);
  EXPECT_NEAR(s.q1, 15.425, 1e-12);
  EXPECT_NEAR(s.median, 19.2, 1e-12);
  EXPECT_NEAR(s.q3, 22.8, 1e-12);
  EXPECT_DOUBLE_EQ(s.min, 10.4);
  EXPECT_DOUBLE_EQ(s.max, 33.9);
}

TEST(Quantile, MatchesRType7OnKnownSamples) {
  // R: quantile(1:10) -> 1 3.25 5.5 7.75 10; quantile(1:4) -> 1 1.75 2.5 3.25 4;
  // quantile(c(7, 1, 3, 9, 15, 2), 0.1) -> 1.5.
  std::vector<double> ten(10);
  for (int i = 0; i < 10; ++i) ten[i] = i + 1;
  EXPECT_DOUBLE_EQ(quantile(ten, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile(ten, 0.25), 3.25);
  EXPECT_DOUBLE_EQ(quantile(ten, 0.5), 5.5);
  EXPECT_DOUBLE_EQ(quantile(ten, 0.75), 7.75);
  EXPECT_DOUBLE_EQ(quantile(ten, 1.0), 10.0);
  const std::vector<double> four = {4, 2, 3, 1};
  EXPECT_DOUBLE_EQ(quantile(four, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(quantile(four, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile(four, 0.75), 3.25);
  const std::vector<double> six = {7, 1, 3, 9, 15, 2};
  EXPECT_DOUBLE_EQ(quantile(six, 0.1), 1.5);
}

TEST(Quantile, HitsOrderStatisticsAndIsMonotoneOnRandomSamples) {
  // Type 7 puts x(k+1) at p = k / (n - 1) and interpolates linearly between.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(3.0, 2.0);
  for (int rep = 0; rep < 50; ++rep) {
    std::vector<double> x(2 + rep);
    for (double& v : x) v = g(rng);
    std::vector<double> s = x;
    std::sort(s.begin(), s.end());
    const double n1 = static_cast<double>(x.size() - 1);
    for (std::size_t k = 0; k < x.size(); ++k) {
      EXPECT_NEAR(quantile(x, static_cast<double>(k) / n1), s[k], 1e-12 * (1 + std::abs(s[k])));
    }
    double last = -std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 100; ++i) {
      const double q = quantile(x, i / 100.0);
      EXPECT_GE(q, last);
      last = q;
    }
  }
}

TEST(Summarize, SingleValueHasUndefinedSpread) {
  const std::vector<double> x = {3.5};
  const Summary s = summarize(x);
  EXPECT_EQ(s.n, 1u);
  EXPECT_DOUBLE_EQ(s.mean, 3.5);
  EXPECT_DOUBLE_EQ(s.median, 3.5);
  EXPECT_DOUBLE_EQ(s.q1, 3.5);
  EXPECT_DOUBLE_EQ(s.iqr, 0.0);
  EXPECT_TRUE(std::isnan(s.sd));
  EXPECT_TRUE(std::isnan(s.se));
}

TEST(Summarize, RejectsEmptyAndNonFiniteInput) {
  const std::vector<double> empty;
  EXPECT_THROW(summarize(empty), std::invalid_argument);
  EXPECT_THROW(mean_se(empty), std::invalid_argument);
  EXPECT_THROW(quantile(empty, 0.5), std::invalid_argument);
  const std::vector<double> nan = {1, std::numeric_limits<double>::quiet_NaN(), 3};
  EXPECT_THROW(summarize(nan), std::invalid_argument);
  const std::vector<double> inf = {1, std::numeric_limits<double>::infinity()};
  EXPECT_THROW(mean_se(inf), std::invalid_argument);
  const std::vector<double> ok = {1, 2};
  EXPECT_THROW(quantile(ok, 1.5), std::invalid_argument);
  EXPECT_THROW(quantile(ok, -0.1), std::invalid_argument);
}

TEST(MeanSe, AgreesWithSummarizeAndTheFormula) {
  // x = 1 2 3 4 5 6: mean 3.5, sd = sqrt(17.5 / 5), se = sd / sqrt(6).
  const std::vector<double> x = {1, 2, 3, 4, 5, 6};
  const MeanSe m = mean_se(x);
  EXPECT_EQ(m.n, 6u);
  EXPECT_DOUBLE_EQ(m.mean, 3.5);
  EXPECT_DOUBLE_EQ(m.se, std::sqrt(17.5 / 5.0) / std::sqrt(6.0));
  EXPECT_DOUBLE_EQ(m.se, summarize(x).se);
  const std::vector<double> one = {2};
  EXPECT_TRUE(std::isnan(mean_se(one).se));
}

TEST(Summarize, StableForALargeOffset) {
  // 1e9 + {4, 7, 13, 16}: sd is that of {4, 7, 13, 16} = sqrt(90 / 3) = sqrt(30).
  const std::vector<double> x = {1e9 + 4, 1e9 + 7, 1e9 + 13, 1e9 + 16};
  EXPECT_NEAR(summarize(x).sd, std::sqrt(30.0), 1e-9);
}

TEST(PercentChange, IsRelativeToTheMagnitudeOfFrom) {
  EXPECT_DOUBLE_EQ(percent_change(50, 75), 50.0);
  EXPECT_DOUBLE_EQ(percent_change(80, 60), -25.0);
  // From a negative value, an increase is positive: 100 (-1 - -2) / |-2| = 50.
  EXPECT_DOUBLE_EQ(percent_change(-2, -1), 50.0);
  EXPECT_THROW(percent_change(0, 1), std::invalid_argument);
  EXPECT_THROW(percent_change(1, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

}  // namespace
}  // namespace armrehab::analysis
