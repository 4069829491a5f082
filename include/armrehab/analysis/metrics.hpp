#pragma once
// Movement-quality metrics of a wrist position trajectory sampled at a fixed rate: peak speed,
// time of peak speed from movement start, smoothness (SPARC, Balasubramanian et al. 2015, and
// SAL, Balasubramanian et al. 2012, with the reference implementation's semantics), curvature
// and end-point accuracy. docs/metrics.md gives definitions, conventions, units and error cases.
//
// Every function validates its input and throws std::invalid_argument naming the offending
// value and the allowed range; none returns a number for degenerate input.

#include <cstddef>
#include <span>
#include <vector>

#include "armrehab/model/types.hpp"

namespace armrehab::analysis {

// Fewest samples accepted by any metric (positions for a trajectory, values for a speed profile).
inline constexpr std::size_t kMinMetricSamples = 4;
// Largest zero-padded FFT length accepted by sparc()/sal() (2^24 points).
inline constexpr std::size_t kMaxSpectrumLength = std::size_t{1} << 24;

// Positions p[k] sampled at t_k = t0 + k / fs.
struct Trajectory {
  double fs = 0;        // sampling rate [Hz], finite and > 0
  std::vector<Vec3> p;  // positions [m] (n >= kMinMetricSamples, finite, not all equal)
  double t0 = 0;        // time of p[0] [s]
};

// Throws std::invalid_argument if fs is not finite and > 0, there are fewer than
// kMinMetricSamples positions, any coordinate is not finite, or all positions are equal.
void validate(const Trajectory& traj);

// Speed by first-order forward (Euler) differences,
//   v_k = |p_{k+1} - p_k| fs,  k = 0 .. n - 2   [m/s] (n - 1),
// each time-stamped at the midpoint of its interval, t_k + 1 / (2 fs) (see speed_time()).
std::vector<double> speed(const Trajectory& traj);

// Time stamp of speed sample k: t0 + (k + 1/2) / fs [s].
double speed_time(const Trajectory& traj, std::size_t k);

// Index of the movement start in a speed profile: the first k with v_k > fraction * max(v).
// fraction in (0, 1). Throws on fewer than kMinMetricSamples - 1 values, non-finite values,
// an all-zero profile or fraction outside (0, 1).
std::size_t movement_start(std::span<const double> v, double fraction = 0.05);

// max_k v_k [m/s].
double peak_speed(const Trajectory& traj);

// Time from movement start to peak speed [s]: (k_peak - k_start) / fs, both speed samples
// stamped at interval midpoints; k_start from movement_start(v, start_fraction), k_peak the
// first index of the maximum.
double time_of_peak_speed(const Trajectory& traj, double start_fraction = 0.05);

// Spectral arc length SPARC (Balasubramanian et al. 2015), reference algorithm:
//   nfft = 2^(ceil(log2 n) + pad_level); M(f_k) = |FFT(v, nfft)|_k / max_k |FFT|_k, f_k = k
//   fs/nfft; keep f_k <= fc, then the bins from the first to the last with M >= amp_th; SPARC =
//   -sum_k sqrt( ((f_{k+1} - f_k) / (f_last - f_first))^2 + (M_{k+1} - M_k)^2 ).
// Dimensionless, <= 0; less negative is smoother. Invariant to scaling of v.
// Requires n >= kMinMetricSamples finite values not all zero, fs > 0, fc in (0, fs/2],
// amp_th in (0, 1), pad_level in [0, 10], nfft <= kMaxSpectrumLength and at least two bins kept.
double sparc(std::span<const double> speed, double fs, double fc = 10.0, double amp_th = 0.05,
             int pad_level = 4);

// Spectral arc length SAL (Balasubramanian et al. 2012): as sparc() with the fixed cut-off fc and
// no amplitude threshold (all bins with f_k <= fc). Same requirements except amp_th.
double sal(std::span<const double> speed, double fs, double fc = 20.0, int pad_level = 4);

// What curvature() integrates the distance over.
enum class CurvatureMeasure {
  kTime,        // integral of d dt [m s] (default)
  kPathLength,  // integral of d ds along the path [m^2]
};

// Position at time t [m], linear interpolation between samples. Throws if t lies outside
// [t0, t0 + (n - 1) / fs] (a relative tolerance of 1e-9 of a sample is accepted at the ends).
Vec3 position_at(const Trajectory& traj, double t);

// Curvature: the integral, from t0 to t_end, of the distance d of the trajectory from the straight
// line through home and p(t_end), by the trapezoid rule over the samples (the last interval cut at
// t_end with p(t_end) interpolated). Throws if t_end <= t0 or outside the recording, or if home
// and p(t_end) coincide (no line).
double curvature(const Trajectory& traj, const Vec3& home, double t_end = 1.0,
                 CurvatureMeasure measure = CurvatureMeasure::kTime);

// Accuracy: |p(t) - target| [m] with p(t) interpolated; throws if t lies outside the recording.
double accuracy(const Trajectory& traj, const Vec3& target, double t = 1.0);

}  // namespace armrehab::analysis
