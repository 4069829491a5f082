// The AAN study on patients (protocol/aan_patients.hpp): the cohort replaces the subjects, the
// table's means and first-fall trial against hand-made trial metrics, and the hypothesis.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "armrehab/protocol/aan_patients.hpp"

namespace armrehab::protocol {
namespace {

std::map<std::string, double> trial(double kp, double je, double ee, double cuff = 1) {
  std::map<std::string, double> m{{"joint_error", je}, {"ee_error", ee}, {"rms_cuff_force", cuff},
                                  {"peak_cuff_force", 3 * cuff}};
  for (int i = 1; i <= 4; ++i) {
    m["kp" + std::to_string(i)] = kp;
    m["kd" + std::to_string(i)] = kp / 30;
  }
  return m;
}

TEST(AanPatients, CohortReplacesTheSubjectsWithPatientsOfTheBand) {
  AanStudy s;
  s.name = "aan";
  s.subjects = {SubjectSpec{}};
  use_patient_cohort(s, "moderate", 3, 4);
  ASSERT_EQ(s.subjects.size(), 3u);
  ASSERT_EQ(s.patients.size(), 3u);
  EXPECT_EQ(s.subjects[2].body_mass, s.patients[2].body.body_mass);
  EXPECT_EQ(s.patients[0].profile.band, "moderate");
  EXPECT_EQ(s.name, "aan_moderate");
  EXPECT_THROW(use_patient_cohort(s, "healthy", 3, 4), std::invalid_argument);
}

TEST(AanPatients, TableAveragesTheActiveTrialsAndFindsTheFirstFall) {
  AanStudy s;
  s.relaxed_first = 4;
  s.zero_gains_after = 5;
  TrialMetrics m;
  // Trials 1..6 (index 0 unused), two subjects; Kp 100, 50, 10, 200, 200, 0.
  const double kp[7] = {0, 100, 50, 10, 200, 200, 0};
  for (const char* st : {"EEB", "JBJ"}) {
    m[st].resize(7);
    for (int k = 1; k <= 6; ++k) {
      const double f = std::string(st) == "JBJ" ? 2.0 : 1.0;
      m[st][k] = {trial(f * kp[k], 1.0 / f * k, 0.1 * k, k), trial(f * kp[k], 1.0 / f * k, 0.1 * k, k)};
    }
  }
  const auto table = aan_cohort_table(s, m);
  ASSERT_EQ(table.size(), 2u);
  const AanCohortRow& eeb = table[0];
  EXPECT_EQ(eeb.strategy, "EEB");
  EXPECT_NEAR(eeb.kp_mean, (100 + 50 + 10) / 3.0, 1e-12);  // trials 1-3
  EXPECT_NEAR(eeb.joint_error, 2.0, 1e-12);               // mean of 1, 2, 3
  EXPECT_NEAR(eeb.ee_error, 0.2, 1e-12);
  EXPECT_NEAR(eeb.cuff_force_rms, 2.0, 1e-12);   // the same window: mean of 1, 2, 3
  EXPECT_NEAR(eeb.cuff_force_peak, 6.0, 1e-12);
  EXPECT_EQ(eeb.trials_to_15, 3);                          // 10 < 15 % of 100
  const auto claims = aan_patient_claims(table);
  ASSERT_EQ(claims.size(), 1u);
  EXPECT_TRUE(claims[0].holds) << claims[0].value;  // JBJ: half the error, twice the Kp
  // Never below 15 % before the protocol zeroes the gains: -1.
  for (int k = 1; k <= 6; ++k) m["EEB"][k] = {trial(k == 6 ? 0.0 : 100.0, 1, 1)};
  EXPECT_EQ(aan_cohort_table(s, m)[0].trials_to_15, -1);
  // A store written before the RMS was recorded: no cuff columns rather than a partial mean.
  m["EEB"][2][0].erase("rms_cuff_force");
  EXPECT_TRUE(std::isnan(aan_cohort_table(s, m)[0].cuff_force_rms));
  EXPECT_TRUE(std::isnan(aan_cohort_table(s, m)[0].cuff_force_peak));
}

TEST(AanPatients, StudyClaimsAddTheHypothesisOnPatientsOnly) {
  AanStudy s;  // the built-in protocol's trial counts and phases
  TrialMetrics m;
  for (const char* st : {"EEB", "JBJ", "SJB"}) {
    m[st].resize(s.trials + 1);
    for (int k = 1; k <= s.trials; ++k) m[st][k] = {trial(100, std::string(st) == "JBJ" ? 1 : 2, 0.1)};
  }
  auto ids = [](const std::vector<ClaimCheck>& c) {
    std::vector<std::string> out;
    for (const auto& x : c) out.push_back(x.id);
    return out;
  };
  const auto healthy = ids(aan_study_claims(s, m));
  EXPECT_EQ(ids(aan_claims(s, m)), healthy);
  EXPECT_EQ(std::count(healthy.begin(), healthy.end(), "aan_patient.1"), 0);
  use_patient_cohort(s, "mild", 1, 3);
  const auto patients = ids(aan_study_claims(s, m));
  ASSERT_EQ(patients.size(), healthy.size() + 1);
  EXPECT_EQ(patients.back(), "aan_patient.1");
}

}  // namespace
}  // namespace armrehab::protocol
