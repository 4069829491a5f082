#pragma once
// The AAN strategies of seed 000 on virtual stroke patients (protocol/patients.hpp): the study's
// subjects replaced by a cohort of one band, a table per strategy and the paper's statements about
// patients as hypotheses checked in claims. The relaxed phase and the coordination change keep
// their meaning: what the patient can do, through the same impairments (docs/patients.md).

#include <map>
#include <string>
#include <vector>

#include "armrehab/protocol/aan_study.hpp"

namespace armrehab::protocol {

// Replaces the subjects by n patients of band (mild, moderate, severe), drawn from seed.
void use_patient_cohort(AanStudy& study, const std::string& band, int n, std::uint64_t seed);

struct AanCohortRow {
  std::string strategy;
  double kp_mean = 0;        // mean Kp over the active trials, subjects and joints [N m/rad]
  double joint_error = 0;    // mean over the active trials and subjects [rad, summed per trial]
  double ee_error = 0;       // [m, summed per trial]
  // The cuff forces over the same trials and subjects [N]: the mean of each trial's RMS and of
  // each trial's peak. NaN where the trials do not record them (stores written before).
  double cuff_force_rms = 0;
  double cuff_force_peak = 0;
  int trials_to_15 = -1;     // first trial (up to zero_gains_after) whose mean Kp is below 15 %
                             // of trial 1's; -1: never
};
// Active trials: those of phase "active" before the relaxed phase (early rehabilitation). One
// row per AAN strategy; the slacking comparator FIXED_PD is left out.
std::vector<AanCohortRow> aan_cohort_table(const AanStudy& study, const TrialMetrics& metrics);
// aan_patient.1: JBJ keeps the joint errors lower than EEB in early rehabilitation, at the cost
// of more assistance (seed 000's statement about patients, as a hypothesis).
std::vector<ClaimCheck> aan_patient_claims(const std::vector<AanCohortRow>& table);
// Every claim of an AAN study's run: aan_claims, and on a patient cohort (study.patients not
// empty) the hypotheses about patients after them.
std::vector<ClaimCheck> aan_study_claims(const AanStudy& study, const TrialMetrics& metrics);

}  // namespace armrehab::protocol
