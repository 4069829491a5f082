#include "armrehab/analysis/metrics.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <complex>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <fftw3.h>

namespace armrehab::analysis {
namespace {

// Shortest round-trip text of x (1.5, 0.89, nan).
std::string num(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

[[noreturn]] void fail(const char* who, const std::string& what) {
  throw std::invalid_argument(std::string(who) + ": " + what);
}

void check_fs(const char* who, double fs) {
  if (!std::isfinite(fs) || fs <= 0) fail(who, "fs = " + num(fs) + " Hz must be finite and > 0");
}

void check_speed(const char* who, std::span<const double> v, std::size_t min_n) {
  if (v.size() < min_n) {
    fail(who, std::to_string(v.size()) + " speed samples, need at least " + std::to_string(min_n));
  }
  bool any_nonzero = false;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (!std::isfinite(v[k])) {
      fail(who, "speed sample " + std::to_string(k) + " = " + num(v[k]) + " is not finite");
    }
    any_nonzero = any_nonzero || v[k] != 0.0;
  }
  if (!any_nonzero) fail(who, "the speed profile is zero everywhere (no movement)");
}

// FFTW's planner is not thread-safe; plan creation and destruction are serialised here.
std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

// |FFT(v zero-padded to nfft)| for bins 0 .. nfft/2 (real input: the rest mirrors these).
std::vector<double> magnitude_spectrum(std::span<const double> v, std::size_t nfft) {
  std::vector<double> in(nfft, 0.0);
  std::copy(v.begin(), v.end(), in.begin());
  std::vector<std::complex<double>> out(nfft / 2 + 1);
  auto* out_ptr = reinterpret_cast<fftw_complex*>(out.data());
  fftw_plan plan = nullptr;
  {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    plan = fftw_plan_dft_r2c_1d(static_cast<int>(nfft), in.data(), out_ptr, FFTW_ESTIMATE);
  }
  if (plan == nullptr)
    throw std::runtime_error("spectrum: FFTW could not plan an FFT of length " +
                             std::to_string(nfft));
  fftw_execute(plan);
  {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    fftw_destroy_plan(plan);
  }
  std::vector<double> mag(out.size());
  for (std::size_t k = 0; k < out.size(); ++k) mag[k] = std::abs(out[k]);
  return mag;
}

// The spectral arc length shared by SPARC (amp_th set) and SAL (no threshold).
double spectral_arc_length(const char* who, std::span<const double> v, double fs, double fc,
                           std::optional<double> amp_th, int pad_level) {
  check_fs(who, fs);
  check_speed(who, v, kMinMetricSamples);
  if (!std::isfinite(fc) || fc <= 0 || fc > fs / 2) {
    fail(who, "fc = " + num(fc) + " Hz is outside (0, fs/2 = " + num(fs / 2) + "] Hz");
  }
  if (amp_th && !(*amp_th > 0 && *amp_th < 1)) {
    fail(who, "amp_th = " + num(*amp_th) + " is outside (0, 1)");
  }
  if (pad_level < 0 || pad_level > 10) {
    fail(who, "pad_level = " + std::to_string(pad_level) + " is outside [0, 10]");
  }
  // nfft = 2^(ceil(log2 n) + pad_level).
  const std::size_t base = std::bit_ceil(v.size());
  if (base > (kMaxSpectrumLength >> pad_level)) {
    fail(who, "the padded FFT length 2^(ceil(log2 " + std::to_string(v.size()) + ") + " +
                  std::to_string(pad_level) + ") exceeds " + std::to_string(kMaxSpectrumLength));
  }
  const std::size_t nfft = base << pad_level;

  // M(f) = |FFT| / max |FFT|.
  std::vector<double> mag = magnitude_spectrum(v, nfft);
  const double peak = *std::max_element(mag.begin(), mag.end());
  if (!(peak > 0)) fail(who, "the magnitude spectrum is zero");
  for (double& m : mag) m /= peak;

  // Bins with f_k = k fs / nfft <= fc (fc <= fs/2, so all within 0 .. nfft/2).
  const auto f = [&](std::size_t k) {
    return static_cast<double>(k) * fs / static_cast<double>(nfft);
  };
  std::size_t last = 0;
  while (last + 1 < mag.size() && f(last + 1) <= fc) ++last;
  std::size_t first = 0;
  // SPARC: from the first to the last bin within fc with M >= amp_th.
  if (amp_th) {
    std::optional<std::size_t> lo, hi;
    for (std::size_t k = 0; k <= last; ++k) {
      if (mag[k] >= *amp_th) {
        if (!lo) lo = k;
        hi = k;
      }
    }
    if (!lo)
      fail(who, "no spectral bin below fc = " + num(fc) + " Hz reaches amp_th = " + num(*amp_th));
    first = *lo;
    last = *hi;
  }
  if (last <= first) {
    fail(who, "the selected band holds one bin (fc = " + num(fc) + " Hz, bin width " +
                  num(fs / static_cast<double>(nfft)) + " Hz); need at least two");
  }

  // -sum sqrt((df / (f_last - f_first))^2 + dM^2).
  const double span_f = f(last) - f(first);
  double arc = 0;
  for (std::size_t k = first; k < last; ++k) {
    const double df = (f(k + 1) - f(k)) / span_f;
    const double dm = mag[k + 1] - mag[k];
    arc += std::sqrt(df * df + dm * dm);
  }
  return -arc;
}

// Fractional sample index of time t, clamped onto [0, n - 1] within 1e-9 of a sample.
double sample_index(const char* who, const Trajectory& traj, double t) {
  const double last = static_cast<double>(traj.p.size() - 1);
  const double u = (t - traj.t0) * traj.fs;
  constexpr double kTol = 1e-9;
  if (!std::isfinite(t) || u < -kTol || u > last + kTol) {
    fail(who, "t = " + num(t) + " s lies outside the recording [" + num(traj.t0) + ", " +
                  num(traj.t0 + last / traj.fs) + "] s");
  }
  return std::clamp(u, 0.0, last);
}

Vec3 interpolate(const Trajectory& traj, double u) {
  const std::size_t n = traj.p.size();
  const auto k = std::min(static_cast<std::size_t>(std::floor(u)), n - 2);
  const double a = u - static_cast<double>(k);
  return (1 - a) * traj.p[k] + a * traj.p[k + 1];
}

}  // namespace

void validate(const Trajectory& traj) {
  check_fs("trajectory", traj.fs);
  if (!std::isfinite(traj.t0)) fail("trajectory", "t0 = " + num(traj.t0) + " s is not finite");
  if (traj.p.size() < kMinMetricSamples) {
    fail("trajectory", std::to_string(traj.p.size()) + " samples, need at least " +
                           std::to_string(kMinMetricSamples));
  }
  bool moves = false;
  for (std::size_t k = 0; k < traj.p.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(traj.p[k][i])) {
        fail("trajectory", "sample " + std::to_string(k) + " coordinate " + "xyz"[i] + " = " +
                               num(traj.p[k][i]) + " is not finite");
      }
    }
    moves = moves || traj.p[k] != traj.p[0];
  }
  if (!moves) fail("trajectory", "the position is constant (no movement)");
}

std::vector<double> speed(const Trajectory& traj) {
  validate(traj);
  // v_k = |p_{k+1} - p_k| fs.
  std::vector<double> v(traj.p.size() - 1);
  for (std::size_t k = 0; k + 1 < traj.p.size(); ++k)
    v[k] = (traj.p[k + 1] - traj.p[k]).norm() * traj.fs;
  return v;
}

double speed_time(const Trajectory& traj, std::size_t k) {
  check_fs("speed_time", traj.fs);
  return traj.t0 + (static_cast<double>(k) + 0.5) / traj.fs;
}

std::size_t movement_start(std::span<const double> v, double fraction) {
  check_speed("movement_start", v, kMinMetricSamples - 1);
  if (!(fraction > 0 && fraction < 1)) {
    fail("movement_start", "threshold fraction = " + num(fraction) + " is outside (0, 1)");
  }
  // First k with v_k > fraction max(v).
  const double th = fraction * *std::max_element(v.begin(), v.end());
  std::size_t k = 0;
  while (!(v[k] > th)) ++k;
  return k;
}

double peak_speed(const Trajectory& traj) {
  const std::vector<double> v = speed(traj);
  return *std::max_element(v.begin(), v.end());
}

double time_of_peak_speed(const Trajectory& traj, double start_fraction) {
  const std::vector<double> v = speed(traj);
  const std::size_t start = movement_start(v, start_fraction);
  const auto peak = static_cast<std::size_t>(std::max_element(v.begin(), v.end()) - v.begin());
  // (k_peak - k_start) / fs; the peak exceeds the threshold, so k_peak >= k_start.
  return static_cast<double>(peak - start) / traj.fs;
}

double sparc(std::span<const double> speed, double fs, double fc, double amp_th, int pad_level) {
  return spectral_arc_length("sparc", speed, fs, fc, amp_th, pad_level);
}

double sal(std::span<const double> speed, double fs, double fc, int pad_level) {
  return spectral_arc_length("sal", speed, fs, fc, std::nullopt, pad_level);
}

Vec3 position_at(const Trajectory& traj, double t) {
  validate(traj);
  return interpolate(traj, sample_index("position_at", traj, t));
}

double curvature(const Trajectory& traj, const Vec3& home, double t_end, CurvatureMeasure measure) {
  validate(traj);
  if (!home.allFinite()) fail("curvature", "home position is not finite");
  const double u_end = sample_index("curvature", traj, t_end);
  if (!(u_end > 0))
    fail("curvature", "t_end = " + num(t_end) + " s must be after t0 = " + num(traj.t0) + " s");
  const Vec3 end = interpolate(traj, u_end);
  const double chord = (end - home).norm();
  if (!(chord > 0)) {
    fail("curvature", "home and the position at t_end = " + num(t_end) + " s coincide (no line)");
  }
  const Vec3 dir = (end - home) / chord;
  // d(p) = |(p - home) x dir|, the distance from the line through home and end.
  const auto dist = [&](const Vec3& p) { return (p - home).cross(dir).norm(); };
  // Trapezoid over the full intervals, then the partial one ending at p(t_end).
  const auto full = static_cast<std::size_t>(std::floor(u_end));
  double integral = 0;
  const auto segment = [&](const Vec3& a, const Vec3& b, double du) {
    const double w = measure == CurvatureMeasure::kTime ? du / traj.fs : (b - a).norm();
    integral += 0.5 * (dist(a) + dist(b)) * w;
  };
  for (std::size_t k = 0; k < full; ++k) segment(traj.p[k], traj.p[k + 1], 1.0);
  const double rest = u_end - static_cast<double>(full);
  if (rest > 0) segment(traj.p[full], end, rest);
  return integral;
}

double accuracy(const Trajectory& traj, const Vec3& target, double t) {
  if (!target.allFinite()) fail("accuracy", "target position is not finite");
  return (position_at(traj, t) - target).norm();
}

}  // namespace armrehab::analysis
