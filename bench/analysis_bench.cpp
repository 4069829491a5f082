// The five metrics of a 1000-sample movement (a 2 s minimum-jerk reach at 500 Hz), and the
// Wilcoxon test on 50 pairs.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "armrehab/analysis/metrics.hpp"
#include "armrehab/analysis/wilcoxon.hpp"

namespace {

using namespace armrehab;

analysis::Trajectory reach() {
  analysis::Trajectory t;
  t.fs = 500;
  const double T = 1.0, D = 0.3;
  for (int k = 0; k < 1000; ++k) {
    const double tau = std::min(1.0, k / t.fs / T);
    const double s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
    t.p.push_back(Vec3(D * s, 0.02 * std::sin(3.14159 * s), -0.1 * s));
  }
  return t;
}

void BM_ReachMetrics1000(benchmark::State& state) {
  const analysis::Trajectory t = reach();
  const Vec3 home = t.p.front(), target(0.3, 0, -0.1);
  for (auto _ : state) {
    const std::vector<double> v = analysis::speed(t);
    double x = analysis::peak_speed(t) + analysis::time_of_peak_speed(t);
    x += analysis::sparc(v, t.fs) + analysis::sal(v, t.fs);
    x += analysis::curvature(t, home) + analysis::accuracy(t, target);
    benchmark::DoNotOptimize(x);
  }
}
BENCHMARK(BM_ReachMetrics1000)->Unit(benchmark::kMicrosecond);

void BM_Sparc1000(benchmark::State& state) {
  const analysis::Trajectory t = reach();
  const std::vector<double> v = analysis::speed(t);
  for (auto _ : state) benchmark::DoNotOptimize(analysis::sparc(v, t.fs));
}
BENCHMARK(BM_Sparc1000)->Unit(benchmark::kMicrosecond);

void BM_Wilcoxon50(benchmark::State& state) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0, 1);
  std::vector<double> x(50), y(50);
  for (int i = 0; i < 50; ++i) {
    x[i] = n(rng);
    y[i] = x[i] + 0.3 + n(rng);
  }
  for (auto _ : state) benchmark::DoNotOptimize(analysis::wilcoxon_signed_rank(x, y).p_value);
}
BENCHMARK(BM_Wilcoxon50)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
