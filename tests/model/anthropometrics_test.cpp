#include "armrehab/model/anthropometrics.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace armrehab::model {
namespace {

// Winter (2009), table 4.1, typed in again here rather than read from the header constants.
TEST(Anthropometrics, SegmentMassesAreWinterFractionsOfBodyMass) {
  const Anthropometrics a = anthropometrics(80.0, 1.80);
  EXPECT_NEAR(a.upper_arm.mass, 0.028 * 80.0, 1e-12);
  EXPECT_NEAR(a.forearm.mass, 0.016 * 80.0, 1e-12);
  EXPECT_NEAR(a.hand.mass, 0.006 * 80.0, 1e-12);
  EXPECT_DOUBLE_EQ(a.body_mass, 80.0);
  EXPECT_DOUBLE_EQ(a.height, 1.80);
}

TEST(Anthropometrics, SegmentLengthsAreWinterFractionsOfHeight) {
  const Anthropometrics a = anthropometrics(80.0, 1.80);
  EXPECT_NEAR(a.upper_arm.length, 0.186 * 1.80, 1e-12);
  EXPECT_NEAR(a.forearm.length, 0.146 * 1.80, 1e-12);
  EXPECT_NEAR(a.hand.length, 0.108 * 1.80, 1e-12);
}

TEST(Anthropometrics, CentresOfMassAndInertiasFollowTheTableFractions) {
  const Anthropometrics a = anthropometrics(70.0, 1.70);
  // Upper arm: COM 0.436 L from the shoulder; transverse k = 0.322 L, longitudinal k = 0.158 L.
  const double l = 0.186 * 1.70, m = 0.028 * 70.0;
  EXPECT_NEAR(a.upper_arm.com, 0.436 * l, 1e-12);
  EXPECT_NEAR(a.upper_arm.inertia.x(), m * std::pow(0.322 * l, 2), 1e-14);
  EXPECT_NEAR(a.upper_arm.inertia.y(), m * std::pow(0.322 * l, 2), 1e-14);
  EXPECT_NEAR(a.upper_arm.inertia.z(), m * std::pow(0.158 * l, 2), 1e-14);
  // The long axis has the smallest inertia for every segment.
  for (const Segment* s : {&a.upper_arm, &a.forearm, &a.hand}) {
    EXPECT_LT(s->inertia.z(), s->inertia.x());
    EXPECT_GT(s->inertia.z(), 0.0);
  }
}

// A randomized property: against a reference subject, masses scale as M, lengths as H and
// inertias as M H^2.
TEST(Anthropometrics, MassScalesLinearlyAndInertiaAsMassTimesHeightSquared) {
  const Anthropometrics ref = anthropometrics(75.0, 1.75);
  std::mt19937_64 rng(20240601);
  std::uniform_real_distribution<double> mass(20.0, 250.0), height(1.0, 2.3);
  for (int trial = 0; trial < 200; ++trial) {
    const double bm = mass(rng), h = height(rng);
    const Anthropometrics a = anthropometrics(bm, h);
    const double sm = bm / 75.0, sh = h / 1.75;
    const Segment* got[3] = {&a.upper_arm, &a.forearm, &a.hand};
    const Segment* base[3] = {&ref.upper_arm, &ref.forearm, &ref.hand};
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(got[k]->mass / base[k]->mass, sm, 1e-12);
      EXPECT_NEAR(got[k]->length / base[k]->length, sh, 1e-12);
      EXPECT_NEAR(got[k]->com / base[k]->com, sh, 1e-12);
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(got[k]->inertia[i] / base[k]->inertia[i], sm * sh * sh, 1e-11);
      }
    }
  }
}

TEST(Anthropometrics, RejectsBodyMassOutsideTwentyToTwoHundredFiftyKilograms) {
  EXPECT_THROW(anthropometrics(19.9, 1.75), std::invalid_argument);
  EXPECT_THROW(anthropometrics(250.1, 1.75), std::invalid_argument);
  EXPECT_THROW(anthropometrics(-75.0, 1.75), std::invalid_argument);
  EXPECT_THROW(anthropometrics(std::numeric_limits<double>::quiet_NaN(), 1.75),
               std::invalid_argument);
  EXPECT_THROW(anthropometrics(std::numeric_limits<double>::infinity(), 1.75),
               std::invalid_argument);
  EXPECT_NO_THROW(anthropometrics(20.0, 1.75));
  EXPECT_NO_THROW(anthropometrics(250.0, 1.75));
}

TEST(Anthropometrics, RejectsHeightOutsideOneToTwoPointThreeMetres) {
  EXPECT_THROW(anthropometrics(75.0, 0.99), std::invalid_argument);
  EXPECT_THROW(anthropometrics(75.0, 2.31), std::invalid_argument);
  EXPECT_THROW(anthropometrics(75.0, 175.0), std::invalid_argument);  // centimetres by mistake
  EXPECT_THROW(anthropometrics(75.0, std::numeric_limits<double>::quiet_NaN()),
               std::invalid_argument);
  EXPECT_NO_THROW(anthropometrics(75.0, 1.0));
  EXPECT_NO_THROW(anthropometrics(75.0, 2.3));
}

TEST(Anthropometrics, ErrorMessageNamesTheQuantityAndItsRange) {
  try {
    anthropometrics(10.0, 1.75);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("body mass"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[20, 250]"), std::string::npos) << e.what();
  }
  try {
    anthropometrics(75.0, 3.0);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("height"), std::string::npos) << e.what();
  }
}

// 75 kg, 1.75 m by hand: forearm 1.2 kg, 0.2555 m, COM 0.109865 m; hand 0.45 kg, 0.189 m,
// COM 0.095634 m past the wrist, i.e. 0.351134 m from the elbow.
// (1.2 * 0.109865 + 0.45 * 0.351134) / 1.65 = 0.1756656364 m.
TEST(Anthropometrics, ForearmHandComIsTheMassWeightedMeanFromTheElbow) {
  const Anthropometrics a = anthropometrics(75.0, 1.75);
  EXPECT_NEAR(forearm_hand_mass(a), 1.65, 1e-12);
  EXPECT_NEAR(forearm_hand_com(a), 0.17566563636363638, 1e-12);
  // It lies between the forearm's COM and the hand's.
  EXPECT_GT(forearm_hand_com(a), a.forearm.com);
  EXPECT_LT(forearm_hand_com(a), a.forearm.length + a.hand.com);
}

}  // namespace
}  // namespace armrehab::model
