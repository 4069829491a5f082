#include "armrehab/rt/lateness_histogram.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace armrehab::rt {

std::int64_t LatenessHistogram::bin_upper(std::size_t index) noexcept {
  // Linear region: one value per bin.
  if (index < static_cast<std::size_t>(kLinearLimitNs)) return static_cast<std::int64_t>(index);
  // Log region: octave k, sub-bin s covers [(kSubBins + s) << (k - kSubBits), + 2^(k - kSubBits)).
  const std::size_t j = std::min(index, kBins - 1) - static_cast<std::size_t>(kLinearLimitNs);
  const int k = kLinearBits + static_cast<int>(j / kSubBins);
  const auto s = static_cast<std::int64_t>(j % kSubBins);
  const int shift = k - kSubBits;
  return ((kSubBins + s) << shift) + (std::int64_t{1} << shift) - 1;
}

std::int64_t LatenessHistogram::percentile(double p) const {
  if (!(p >= 0.0 && p <= 100.0)) {
    throw std::invalid_argument("LatenessHistogram::percentile: p = " + std::to_string(p) +
                                " is outside [0, 100]");
  }
  if (count_ == 0) return 0;
  // Nearest rank, 1-based: ceil(p / 100 * n), at least 1.
  const double n = static_cast<double>(count_);
  auto rank = static_cast<std::uint64_t>(std::ceil(p / 100.0 * n));
  rank = std::clamp<std::uint64_t>(rank, 1, count_);
  // First bin whose cumulative count reaches the rank; its upper edge, capped at the true max.
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kBins; ++i) {
    seen += bins_[i];
    if (seen >= rank) return i == kBins - 1 ? max_ : std::min(bin_upper(i), max_);
  }
  return max_;
}

void LatenessHistogram::merge(const LatenessHistogram& other) noexcept {
  // Bin-wise sum; the totals add and the max is the larger one.
  for (std::size_t i = 0; i < kBins; ++i) bins_[i] += other.bins_[i];
  count_ += other.count_;
  early_ += other.early_;
  max_ = std::max(max_, other.max_);
}

void LatenessHistogram::reset() noexcept {
  bins_.fill(0);
  count_ = 0;
  early_ = 0;
  max_ = 0;
}

}  // namespace armrehab::rt
