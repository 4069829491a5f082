// hw::BusEffectsHardware, each effect against its closed form (hw/bus_effects.hpp) on a scripted
// backend: the one-period delay, the counts and their backward difference, the per-mille torque;
// the list's parsing, and no allocation on the ticks.
#include "armrehab/hw/bus_effects.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"

namespace armrehab::hw {
namespace {

// A backend whose joint i reads q = a_i sin(w t) + b_i, with the plant's own velocity a w cos(w t),
// and keeps the last torque written.
class Scripted final : public rt::HardwareInterface {
 public:
  static constexpr double kT = 1e-3;
  int n() const override { return 2; }
  bool absolute_encoders() const override { return true; }
  double period() const override { return kT; }
  rt::ReadStatus read(rt::HardwareState& s) override {
    const double t = k_ * kT;
    s.t = t;
    s.sample = static_cast<std::uint64_t>(k_ + 1);
    s.q.resize(2);  // in place: no allocation after the first read
    s.dq.resize(2);
    s.tau_measured.setZero(2);
    s.q[0] = 0.3 * std::sin(7 * t) + 0.1;
    s.q[1] = -0.2 * std::sin(7 * t);
    s.dq[0] = 2.1 * std::cos(7 * t);
    s.dq[1] = -1.4 * std::cos(7 * t);
    return rt::ReadStatus::kOk;
  }
  void write(const VecN& tau) override {
    last = tau;
    ++k_;
  }
  static VecN q(double t) { return VecN((VecN(2) << 0.3 * std::sin(7 * t) + 0.1, -0.2 * std::sin(7 * t)).finished()); }
  static VecN dq(double t) { return VecN((VecN(2) << 2.1 * std::cos(7 * t), -1.4 * std::cos(7 * t)).finished()); }
  VecN last = VecN::Zero(2);

 private:
  long k_ = 0;
};

CanopenConfig two_drives() {
  CanopenConfig c;
  c.joints.resize(2);
  c.joints[0] = {1, 4096, 20, 1, 810, 3000, 0};
  c.joints[1] = {2, 2048, 100, -1, 60, 3000, 0};
  return c;
}

TEST(BusEffects, ParsesTheListAndNamesAnUnknownEffect) {
  EXPECT_FALSE(parse_bus_effects("").any());
  EXPECT_FALSE(parse_bus_effects("none").any());
  const BusEffects e = parse_bus_effects("quantise,rate");
  EXPECT_TRUE(e.rate && e.quantise && !e.delay && !e.velocity);
  EXPECT_EQ(to_string(e), "rate,quantise");
  EXPECT_EQ(to_string(parse_bus_effects("all")), "rate,delay,velocity,quantise");
  EXPECT_FALSE(parse_bus_effects("rate").on_the_ticks());
  try {
    (void)parse_bus_effects("rate,jitter");
    FAIL();
  } catch (const std::invalid_argument& x) {
    EXPECT_STREQ(x.what(), "bus_effects: 'jitter' is not rate, delay, velocity or quantise (or all, none)");
  }
}

TEST(BusEffects, DelayReturnsTheSampleOfTheTickBefore) {
  Scripted inner;
  BusEffectsHardware h(inner, two_drives(), parse_bus_effects("delay"));
  rt::HardwareState s;
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(h.read(s), rt::ReadStatus::kOk);
    const int from = std::max(0, k - 1);  // the first tick has only its own sample
    EXPECT_DOUBLE_EQ(s.t, from * Scripted::kT);
    EXPECT_EQ(s.q, Scripted::q(from * Scripted::kT));
    EXPECT_EQ(s.dq, Scripted::dq(from * Scripted::kT));
    h.write(VecN::Zero(2));
  }
}

TEST(BusEffects, VelocityIsTheBackwardDifferenceOfWholeCounts) {
  Scripted inner;
  const CanopenConfig d = two_drives();
  BusEffectsHardware h(inner, d, parse_bus_effects("velocity"));
  rt::HardwareState s;
  VecN prev;
  for (int k = 0; k < 6; ++k) {
    ASSERT_EQ(h.read(s), rt::ReadStatus::kOk);
    const VecN q = Scripted::q(k * Scripted::kT);
    for (int i = 0; i < 2; ++i) {
      // counts = s q c G / (2 pi), rounded; back to radians.
      const JointDrive& j = d.joints[static_cast<std::size_t>(i)];
      const double counts = std::round(j.sign * q[i] * j.counts_per_rev * j.gear / (2 * M_PI));
      const double qc = j.sign * 2 * M_PI * counts / (j.counts_per_rev * j.gear);
      EXPECT_DOUBLE_EQ(s.q[i], qc);
      EXPECT_LE(std::abs(s.q[i] - q[i]), 0.5 * 2 * M_PI / (j.counts_per_rev * j.gear) + 1e-15);
      EXPECT_DOUBLE_EQ(s.dq[i], k == 0 ? 0.0 : (qc - prev[i]) / Scripted::kT);
    }
    prev = s.q;
    h.write(VecN::Zero(2));
  }
}

TEST(BusEffects, QuantiseRoundsTheTorqueToThePerMilleStep) {
  Scripted inner;
  const CanopenConfig d = two_drives();
  BusEffectsHardware h(inner, d, parse_bus_effects("quantise"));
  // Joint 0: step 20 x 0.81 / 1000 = 0.0162 N m; joint 1: 100 x 0.06 / 1000 = 0.006 N m.
  h.write(VecN((VecN(2) << 1.0, -0.0031).finished()));
  EXPECT_NEAR(inner.last[0], 62 * 0.0162, 1e-12);  // 1.0 / 0.0162 = 61.7 -> 62
  EXPECT_NEAR(inner.last[1], -0.006, 1e-12);       // -0.0031 / 0.006 = -0.52 -> -1
  // Clamped to the drive's maximum, 3000 per mille: 3 x 20 x 0.81 = 48.6 N m.
  h.write(VecN((VecN(2) << 100.0, 0.0).finished()));
  EXPECT_NEAR(inner.last[0], 48.6, 1e-12);
  // Without the effect the torque passes as it is.
  BusEffectsHardware plain(inner, d, parse_bus_effects("delay"));
  plain.write(VecN((VecN(2) << 1.0, -0.0031).finished()));
  EXPECT_EQ(inner.last[0], 1.0);
}

TEST(BusEffects, RefusesADriveCountOtherThanTheBackendsJoints) {
  Scripted inner;
  CanopenConfig d = two_drives();
  d.joints.resize(3);
  EXPECT_THROW(BusEffectsHardware(inner, d, parse_bus_effects("all")), std::invalid_argument);
}

TEST(BusEffects, TicksAllocateNothing) {
  Scripted inner;
  BusEffectsHardware h(inner, two_drives(), parse_bus_effects("all"));
  rt::HardwareState s;
  const VecN tau = VecN::Constant(2, 0.5);
  h.read(s);  // the first read sizes the scratch (the executive's start() reads before the loop)
  h.write(tau);
  testing::AllocationScope scope;
  for (int k = 0; k < 100; ++k) {
    h.read(s);
    h.write(tau);
  }
  EXPECT_EQ(scope.count(), 0);
}

}  // namespace
}  // namespace armrehab::hw
