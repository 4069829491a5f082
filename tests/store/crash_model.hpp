#pragma once
// The deterministic multi-trial run shared by the crash writer (tests/store/crash_writer.cpp) and
// the crash-safety test (tests/store/crash_test.cpp): the test re-derives every sample and every
// gain from the trial index alone and compares them bit for bit with what the store holds.

#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include "armrehab/store/study_store.hpp"

namespace armrehab::store::crash {

inline constexpr int kTrials = 200;
inline constexpr int kChannels = 20;
inline constexpr int kSamples = 2000;
inline constexpr const char* kSubject = "S1";
inline constexpr const char* kJobKey = "S1/crash";
inline constexpr const char* kRobot = "able";
inline constexpr const char* kStrategy = "aan";

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Sample i of channel c of trial k: any binary64 bit pattern, NaNs and infinities included.
inline std::vector<double> samples(int k, int c) {
  std::vector<double> v(kSamples);
  const std::uint64_t base = (static_cast<std::uint64_t>(k) << 40) ^ (static_cast<std::uint64_t>(c) << 24);
  for (int i = 0; i < kSamples; ++i) v[i] = std::bit_cast<double>(splitmix64(base ^ static_cast<std::uint64_t>(i)));
  return v;
}

struct Gains {
  std::vector<double> kp, kd;
};

inline Gains initial_gains() { return {{30.0, 25.0, 20.0, 10.0}, {2.0, 2.0, 1.0, 1.0}}; }

// The adaptation of trial k from the gains after trial k - 1:
//   Kp_k[j] = 0.97 Kp_{k-1}[j] + 1 + 1e-3 ((7k + j) mod 11)
//   Kd_k[j] = 0.99 Kd_{k-1}[j] + 0.05 + 1e-4 ((k + 3j) mod 5)
inline Gains next_gains(const Gains& g, int k) {
  Gains n = g;
  for (std::size_t j = 0; j < g.kp.size(); ++j) {
    n.kp[j] = g.kp[j] * 0.97 + 1.0 + 1e-3 * static_cast<double>((7 * k + static_cast<int>(j)) % 11);
    n.kd[j] = g.kd[j] * 0.99 + 0.05 + 1e-4 * static_cast<double>((k + 3 * static_cast<int>(j)) % 5);
  }
  return n;
}

// The gains after trial k, computed from scratch.
inline Gains gains_after(int k) {
  Gains g = initial_gains();
  for (int i = 1; i <= k; ++i) g = next_gains(g, i);
  return g;
}

// Trial k of the run: kChannels signals of kSamples, two metrics and one safety event.
inline TrialRecord make_trial(std::int64_t session_id, int k, const Gains& g) {
  TrialRecord t;
  t.session_id = session_id;
  t.index = k;
  t.phase = "active";
  t.condition = "crash";
  t.t_start = 2.0 * (k - 1);
  t.t_end = 2.0 * k;
  t.metrics = {{"k", static_cast<double>(k)}, {"kp0", g.kp[0]}};
  for (int c = 0; c < kChannels; ++c) t.signals.push_back({"ch" + std::to_string(c), "rad", 1000.0, samples(k, c)});
  t.events.push_back({0.5, "enabled", "protective_stop", "velocity_limit", k % 4, static_cast<double>(k), 1.5});
  return t;
}

}  // namespace armrehab::store::crash
