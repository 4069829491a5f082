// Movement-quality metrics against closed forms, the reference implementation's published SPARC
// test value, and an independent direct-DFT computation of the spectral arc length.
#include "armrehab/analysis/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace armrehab::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// exp(-5 t^2) on t = -1, -0.99, ..., 0.99 (numpy: np.arange(-1, 1, 0.01)).
std::vector<double> gaussian_profile(double scale = 1.0) {
  std::vector<double> v;
  for (int k = 0; k < 200; ++k) {
    const double t = -1.0 + 0.01 * k;
    v.push_back(scale * std::exp(-5 * t * t));
  }
  return v;
}

// Minimum-jerk straight movement of length D along dir in T, sampled at fs, with `rest` s of rest
// before and after: x(s) = D (10 s^3 - 15 s^4 + 6 s^5), s = (t - rest) / T.
Trajectory min_jerk(double D, double T, double fs, double rest, const Vec3& dir) {
  Trajectory tr;
  tr.fs = fs;
  const int n = static_cast<int>(std::lround((T + 2 * rest) * fs)) + 1;
  for (int k = 0; k < n; ++k) {
    const double s = std::clamp((k / fs - rest) / T, 0.0, 1.0);
    tr.p.push_back(Vec3(0.1, -0.2, 0.3) +
                   D * (10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5)) *
                       dir.normalized());
  }
  return tr;
}

// Spectral arc length by a direct DFT sum, written from the paper's definition, independent of
// FFTW and of the library's band selection code. amp_th < 0 means none (SAL).
double direct_arc_length(const std::vector<double>& v, double fs, double fc, double amp_th,
                         int pad) {
  std::size_t nfft = 1;
  while (nfft < v.size()) nfft *= 2;
  nfft <<= pad;
  std::vector<double> f, m;
  double mmax = 0;
  for (std::size_t k = 0; k <= nfft / 2; ++k) {
    std::complex<double> X = 0;
    for (std::size_t j = 0; j < v.size(); ++j) {
      X += v[j] * std::polar(1.0, -2 * M_PI * double(k) * double(j) / double(nfft));
    }
    mmax = std::max(mmax, std::abs(X));
    if (double(k) * fs / double(nfft) <= fc) {
      f.push_back(double(k) * fs / double(nfft));
      m.push_back(std::abs(X));
    }
  }
  for (double& x : m) x /= mmax;
  std::size_t lo = 0, hi = m.size() - 1;
  if (amp_th > 0) {
    while (m[lo] < amp_th) ++lo;
    while (m[hi] < amp_th) --hi;
  }
  double arc = 0;
  for (std::size_t k = lo; k < hi; ++k) {
    arc += std::hypot((f[k + 1] - f[k]) / (f[hi] - f[lo]), m[k + 1] - m[k]);
  }
  return -arc;
}

TEST(Sparc, ReproducesReferenceGaussianTestValue) {
  // Balasubramanian et al., reference implementation (smoothness.py): SPARC of exp(-5 t^2),
  // t in [-1, 1) step 0.01, fs = 100 Hz, is -1.41403 (5 significant digits published).
  EXPECT_NEAR(sparc(gaussian_profile(), 100.0), -1.41403, 1e-5);
}

TEST(Sparc, MatchesDirectDftForSeveralParameters) {
  const std::vector<double> g = gaussian_profile();
  std::vector<double> bumpy = g;
  for (std::size_t k = 0; k < bumpy.size(); ++k) bumpy[k] *= 1 + 0.3 * std::sin(0.4 * double(k));
  for (const auto& v : {g, bumpy}) {
    EXPECT_NEAR(sparc(v, 100.0), direct_arc_length(v, 100.0, 10.0, 0.05, 4), 1e-9);
    EXPECT_NEAR(sparc(v, 100.0, 6.0, 0.1, 2), direct_arc_length(v, 100.0, 6.0, 0.1, 2), 1e-9);
    EXPECT_NEAR(sparc(v, 100.0, 50.0, 0.01, 0), direct_arc_length(v, 100.0, 50.0, 0.01, 0), 1e-9);
    EXPECT_NEAR(sal(v, 100.0), direct_arc_length(v, 100.0, 20.0, -1, 4), 1e-9);
    EXPECT_NEAR(sal(v, 100.0, 8.0, 3), direct_arc_length(v, 100.0, 8.0, -1, 3), 1e-9);
  }
}

TEST(Sparc, TremorIsLessSmoothThanSinglePeak) {
  const std::vector<double> g = gaussian_profile();
  std::vector<double> tremor = g;
  // 6 Hz tremor at 20 % of the envelope (fs = 100 Hz, sample spacing 0.01 s).
  for (std::size_t k = 0; k < tremor.size(); ++k)
    tremor[k] *= 1 + 0.2 * std::sin(2 * M_PI * 6 * 0.01 * double(k));
  EXPECT_LT(sparc(tremor, 100.0), sparc(g, 100.0) - 0.1);
  EXPECT_LT(sal(tremor, 100.0), sal(g, 100.0) - 0.1);
}

TEST(Sparc, IsInvariantToAmplitudeScaling) {
  for (double scale : {1e-3, 0.37, 42.0}) {
    EXPECT_NEAR(sparc(gaussian_profile(scale), 100.0), sparc(gaussian_profile(), 100.0), 1e-12);
    EXPECT_NEAR(sal(gaussian_profile(scale), 100.0), sal(gaussian_profile(), 100.0), 1e-12);
  }
}

TEST(Sparc, RejectsDegenerateInputAndParameters) {
  const std::vector<double> g = gaussian_profile();
  const std::vector<double> few = {0.1, 0.2, 0.1};
  const std::vector<double> zeros(100, 0.0);
  std::vector<double> with_nan = g;
  with_nan[17] = kNaN;
  std::vector<double> with_inf = g;
  with_inf[3] = kInf;
  EXPECT_THROW(sparc(few, 100.0), std::invalid_argument);
  EXPECT_THROW(sparc(zeros, 100.0), std::invalid_argument);
  EXPECT_THROW(sparc(with_nan, 100.0), std::invalid_argument);
  EXPECT_THROW(sal(with_inf, 100.0), std::invalid_argument);
  EXPECT_THROW(sparc(g, 0.0), std::invalid_argument);
  EXPECT_THROW(sparc(g, -100.0), std::invalid_argument);
  EXPECT_THROW(sparc(g, kNaN), std::invalid_argument);
  EXPECT_THROW(sparc(g, 100.0, 0.0), std::invalid_argument);
  EXPECT_THROW(sparc(g, 100.0, -1.0), std::invalid_argument);
  EXPECT_THROW(sparc(g, 100.0, 60.0), std::invalid_argument);  // above Nyquist
  EXPECT_THROW(sparc(g, 100.0, 10.0, 0.0), std::invalid_argument);
  EXPECT_THROW(sparc(g, 100.0, 10.0, 1.0), std::invalid_argument);
  EXPECT_THROW(sparc(g, 100.0, 10.0, kNaN), std::invalid_argument);
  EXPECT_THROW(sparc(g, 100.0, 10.0, 0.05, -1), std::invalid_argument);
  EXPECT_THROW(sparc(g, 100.0, 10.0, 0.05, 11), std::invalid_argument);
  EXPECT_THROW(sal(g, 100.0, 20.0, 11), std::invalid_argument);
  EXPECT_THROW(sal(g, 100.0, 0.001), std::invalid_argument);  // one bin in the band
  try {
    sparc(g, 100.0, 10.0, 1.5);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("amp_th = 1.5 is outside (0, 1)"), std::string::npos)
        << e.what();
  }
}

TEST(PeakSpeed, MinimumJerkMatchesClosedFormWithinDerivedBound) {
  // v(t) = D/T (30 s^2 - 60 s^3 + 30 s^4), peak 1.875 D/T at T/2, v''(T/2) = -30 D/T^3, v''' = 0
  // there and v'''' = 720 D/T^5 > 0. An Euler difference is the mean of v over its interval of
  // width h, centred within h/2 of T/2, so 0 <= 1.875 D/T - max_k v_k <= |v''|/2 (h^2/4 + h^2/12)
  // = 5 D h^2 / T^3.
  for (double fs : {200.0, 1000.0}) {
    const double D = 0.3, T = 0.8, h = 1 / fs;
    const Trajectory tr = min_jerk(D, T, fs, 0.1, Vec3(1, 2, -0.5));
    const double peak = peak_speed(tr);
    EXPECT_LE(peak, 1.875 * D / T + 1e-12);
    EXPECT_GE(peak, 1.875 * D / T - 5 * D * h * h / (T * T * T));
  }
}

TEST(TimeOfPeakSpeed, MinimumJerkMatchesClosedForm) {
  // Start: v(s) = 0.05 * 1.875 D/T -> s^2 (1 - s)^2 = 0.003125 -> s0 = (1 - sqrt(1 - 4
  // sqrt(0.003125))) / 2. Peak at s = 1/2; rest before the movement must not matter. Discrete
  // samples: within 2 h.
  const double D = 0.25, T = 1.0, fs = 1000.0;
  const double s0 = (1 - std::sqrt(1 - 4 * std::sqrt(0.003125))) / 2;
  for (double rest : {0.0, 0.37}) {
    const Trajectory tr = min_jerk(D, T, fs, rest, Vec3(0, 0, 1));
    EXPECT_NEAR(time_of_peak_speed(tr), T * (0.5 - s0), 2 / fs);
  }
}

TEST(Speed, IsEulerDifferenceStampedAtMidpoint) {
  Trajectory tr{
      10.0, {Vec3(0, 0, 0), Vec3(0.3, 0.4, 0), Vec3(0.3, 0.4, 1), Vec3(0.3, 0.4, 1)}, 2.0};
  const std::vector<double> v = speed(tr);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_DOUBLE_EQ(v[0], 5.0);
  EXPECT_DOUBLE_EQ(v[1], 10.0);
  EXPECT_DOUBLE_EQ(v[2], 0.0);
  EXPECT_DOUBLE_EQ(speed_time(tr, 0), 2.05);
  EXPECT_DOUBLE_EQ(speed_time(tr, 2), 2.25);
  EXPECT_EQ(movement_start(v, 0.6), 1u);
  EXPECT_EQ(movement_start(v, 0.4), 0u);
}

// Semicircle of radius R from (R, 0, 0) to (-R, 0, 0), theta = pi t / T, constant speed.
Trajectory semicircle(double R, double T, double fs, double extra = 0.0) {
  Trajectory tr;
  tr.fs = fs;
  const int n = static_cast<int>(std::lround((T + extra) * fs)) + 1;
  for (int k = 0; k < n; ++k) {
    const double th = M_PI * (k / fs) / T;
    tr.p.push_back(Vec3(R * std::cos(th), R * std::sin(th), 0.5));
  }
  return tr;
}

TEST(Curvature, StraightLineIsZero) {
  const Trajectory tr = min_jerk(0.3, 0.9, 500.0, 0.2, Vec3(1, 1, 1));
  EXPECT_NEAR(curvature(tr, tr.p.front()), 0.0, 1e-14);
  EXPECT_NEAR(curvature(tr, tr.p.front(), 1.0, CurvatureMeasure::kPathLength), 0.0, 1e-14);
}

TEST(Curvature, SemicircleMatchesClosedFormOverTimeAndPath) {
  // Distance from the chord (the diameter) is d = R sin(theta), theta = pi t / T, T = 1 s:
  //   over time:  int_0^T R sin(pi t/T) dt = 2 R T / pi  [m s]
  //   over path:  int_0^pi R sin(theta) R dtheta = 2 R^2  [m^2].
  // Trapezoid error over time <= T h^2/12 max|d''| = R pi^2 h^2 / (12 T). Over the path the
  // trapezoid in theta (<= pi dth^2/12 R^2) is multiplied by the chord/arc ratio
  // 2 sin(dth/2)/dth >= 1 - dth^2/24, so error <= R^2 dth^2 (pi/12 + 1/12).
  // The exact discrete sums are R h cot(dth/2) and 2 R^2 cos(dth/2) (sum of sin(k dth)).
  const double R = 0.15, T = 1.0, fs = 250.0, h = 1 / fs, dth = M_PI * h / T;
  const Trajectory tr = semicircle(R, T, fs, 0.2);
  const double ct = curvature(tr, tr.p.front());
  const double cs = curvature(tr, tr.p.front(), 1.0, CurvatureMeasure::kPathLength);
  EXPECT_NEAR(ct, 2 * R * T / M_PI, R * M_PI * M_PI * h * h / (12 * T));
  EXPECT_NEAR(cs, 2 * R * R, R * R * dth * dth * (M_PI + 1) / 12);
  EXPECT_NEAR(ct, R * h / std::tan(dth / 2), 1e-12);
  EXPECT_NEAR(cs, 2 * R * R * std::cos(dth / 2), 1e-12);
}

TEST(Curvature, CutsTheLastIntervalAtOneSecond) {
  // fs = 2.5 Hz: samples at 0, 0.4, 0.8, 1.2 s, so t = 1 s falls halfway through the third
  // interval. p: (0,0), (1,1), (2,1), (3,0), ... home (0,0), p(1 s) = (2.5, 0.5); line y = x / 5.
  Trajectory tr{2.5, {Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(2, 1, 0), Vec3(3, 0, 0)}, 0.0};
  const Vec3 home(0, 0, 0);
  const double s = std::sqrt(26.0);
  const auto d = [&](double x, double y) { return std::abs(x - 5 * y) / s; };
  const double h = 1 / 2.5;
  const double expect =
      h * (d(0, 0) + d(1, 1)) / 2 + h * (d(1, 1) + d(2, 1)) / 2 + 0.5 * h * (d(2, 1) + 0.0) / 2;
  EXPECT_NEAR(curvature(tr, home), expect, 1e-14);
  const double expect_s = std::sqrt(2.0) * (d(0, 0) + d(1, 1)) / 2 + 1.0 * (d(1, 1) + d(2, 1)) / 2 +
                          std::hypot(0.5, 0.5) * (d(2, 1) + 0.0) / 2;
  EXPECT_NEAR(curvature(tr, home, 1.0, CurvatureMeasure::kPathLength), expect_s, 1e-14);
}

TEST(Accuracy, InterpolatesAtOneSecond) {
  Trajectory tr{
      4.0, {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(3, 0, 0), Vec3(4, 2, 0)}, 0.0};
  // t = 1 s is the last sample (4, 2, 0).
  EXPECT_NEAR(accuracy(tr, Vec3(4, 2, 1)), 1.0, 1e-15);
  // t = 0.875 s: halfway between (3,0,0) and (4,2,0) -> (3.5, 1, 0).
  EXPECT_NEAR(accuracy(tr, Vec3(3.5, 1, 0), 0.875), 0.0, 1e-15);
  tr.t0 = 10.0;
  EXPECT_NEAR(accuracy(tr, Vec3(3.5, 1, 0), 10.875), 0.0, 1e-15);
}

TEST(Metrics, RejectDegenerateTrajectories) {
  const Trajectory good = min_jerk(0.3, 1.0, 100.0, 0.1, Vec3(1, 0, 0));
  Trajectory few{100.0, {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)}, 0.0};
  Trajectory still{100.0, std::vector<Vec3>(200, Vec3(0.1, 0.2, 0.3)), 0.0};
  Trajectory nan = good;
  nan.p[50].y() = kNaN;
  Trajectory inf = good;
  inf.p[0].z() = kInf;
  Trajectory bad_fs = good;
  bad_fs.fs = 0;
  Trajectory short_rec = good;
  short_rec.p.resize(90);  // 0.89 s
  for (const Trajectory* t : {&few, &still, &nan, &inf, &bad_fs}) {
    EXPECT_THROW(peak_speed(*t), std::invalid_argument);
    EXPECT_THROW(time_of_peak_speed(*t), std::invalid_argument);
    EXPECT_THROW(curvature(*t, Vec3::Zero()), std::invalid_argument);
    EXPECT_THROW(accuracy(*t, Vec3::Zero()), std::invalid_argument);
  }
  EXPECT_THROW(curvature(short_rec, short_rec.p.front()), std::invalid_argument);
  EXPECT_THROW(accuracy(short_rec, Vec3::Zero()), std::invalid_argument);
  EXPECT_THROW(curvature(good, good.p.front(), 0.0), std::invalid_argument);
  EXPECT_THROW(time_of_peak_speed(good, 0.0), std::invalid_argument);
  EXPECT_THROW(time_of_peak_speed(good, 1.0), std::invalid_argument);
  // Home equal to p(1 s): no line.
  EXPECT_THROW(curvature(good, position_at(good, 1.0)), std::invalid_argument);
  EXPECT_THROW(accuracy(good, Vec3(kNaN, 0, 0)), std::invalid_argument);
  try {
    accuracy(short_rec, Vec3::Zero());
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("t = 1 s lies outside the recording [0, 0.89] s"),
              std::string::npos)
        << e.what();
  }
  try {
    peak_speed(nan);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 50 coordinate y"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace armrehab::analysis
