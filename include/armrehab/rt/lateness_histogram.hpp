#pragma once
// Fixed-size histogram of tick lateness [ns], HDR-style, for percentiles without keeping samples.
//
// Bins: 1 ns wide below kLinearLimitNs = 1024 ns (exact); above, each octave [2^k, 2^(k+1)) is
// split into kSubBins = 64 equal bins of width 2^k / 64, so a bin's width is at most
// kRelativeResolution = 1/64 (1.6 %) of any value in it. Tracked range 0 .. 2^34 ns (17.2 s);
// larger values go to the last bin (max() stays exact). 2560 bins of uint64_t, 20 KiB, inside
// the object. Negative lateness (early ticks) is recorded as 0 and also counted in early().
//
// record() is O(1) (one bit_width and a shift), allocation-free and noexcept. Not thread-safe:
// one histogram per thread, merge() afterwards.

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>

namespace armrehab::rt {

class LatenessHistogram {
 public:
  static constexpr int kLinearBits = 10;
  static constexpr std::int64_t kLinearLimitNs = std::int64_t{1} << kLinearBits;  // exact below
  static constexpr int kSubBits = 6;
  static constexpr int kSubBins = 1 << kSubBits;       // bins per octave above kLinearLimitNs
  static constexpr int kTopBit = 34;                   // tracked range ends at 2^kTopBit ns
  static constexpr std::int64_t kMaxTrackableNs = (std::int64_t{1} << kTopBit) - 1;
  static constexpr double kRelativeResolution = 1.0 / kSubBins;
  static constexpr std::size_t kBins =
      static_cast<std::size_t>(kLinearLimitNs) + static_cast<std::size_t>(kTopBit - kLinearBits) * kSubBins;

  LatenessHistogram() = default;

  // Adds one lateness sample [ns]; negative clamps to 0 and counts in early().
  void record(std::int64_t ns) noexcept {
    if (ns < 0) {
      ++early_;
      ns = 0;
    }
    if (ns > max_) max_ = ns;
    ++count_;
    ++bins_[bin_index(ns)];
  }

  std::uint64_t count() const noexcept { return count_; }  // samples recorded, early ones included
  std::uint64_t early() const noexcept { return early_; }  // samples that were negative
  std::int64_t max() const noexcept { return max_; }       // largest sample [ns], exact; 0 if empty

  // Nearest-rank percentile p in [0, 100] [ns]: the upper edge of the bin holding the sample of
  // rank ceil(p / 100 * count()) (at least 1), capped at max(). It is >= the exact percentile and
  // exceeds it by less than one bin: exact below kLinearLimitNs, within kRelativeResolution above.
  // 0 if empty. Throws std::invalid_argument if p is outside [0, 100] or NaN. O(kBins).
  std::int64_t percentile(double p) const;

  // Adds other's samples to this one, as if they had all been recorded here.
  void merge(const LatenessHistogram& other) noexcept;

  // Forgets every sample. Real-time safe (a 20 KiB memset).
  void reset() noexcept;

  // Bin of a value ns >= 0: ns itself below kLinearLimitNs; else, with k = floor(log2 ns),
  // kLinearLimitNs + (k - kLinearBits) * kSubBins + (ns >> (k - kSubBits)) - kSubBins.
  static constexpr std::size_t bin_index(std::int64_t ns) noexcept {
    if (ns < kLinearLimitNs) return static_cast<std::size_t>(ns);
    if (ns > kMaxTrackableNs) return kBins - 1;
    const auto u = static_cast<std::uint64_t>(ns);
    const int k = std::bit_width(u) - 1;
    const auto sub = static_cast<std::size_t>(u >> (k - kSubBits)) - kSubBins;
    return static_cast<std::size_t>(kLinearLimitNs) +
           static_cast<std::size_t>(k - kLinearBits) * kSubBins + sub;
  }

  // Largest value that falls in bin index (the last bin also holds everything above it).
  static std::int64_t bin_upper(std::size_t index) noexcept;

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::uint64_t early_ = 0;
  std::int64_t max_ = 0;
};

}  // namespace armrehab::rt
