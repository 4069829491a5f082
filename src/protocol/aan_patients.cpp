#include "armrehab/protocol/aan_patients.hpp"

#include <cmath>
#include <stdexcept>

#include "study_util.hpp"

namespace armrehab::protocol {

using detail::fmt;

void use_patient_cohort(AanStudy& s, const std::string& band, int n, std::uint64_t seed) {
  if (band != "mild" && band != "moderate" && band != "severe") {
    throw std::invalid_argument("--cohort " + band + " is invalid: expected mild, moderate or severe");
  }
  s.patients = draw_cohort(band, n, seed);
  s.subjects.clear();
  for (const Patient& p : s.patients) s.subjects.push_back(p.body);
  s.name += "_" + band;
}

std::vector<AanCohortRow> aan_cohort_table(const AanStudy& s, const TrialMetrics& m) {
  std::vector<AanCohortRow> out;
  for (const auto& [strategy, per_trial] : m) {
    if (strategy == kFixedPd) continue;  // the slacking comparator is not an AAN strategy
    AanCohortRow row;
    row.strategy = strategy;
    double kp = 0, je = 0, ee = 0, cuff_rms = 0, cuff_peak = 0;
    long n = 0, nk = 0, n_cuff = 0;
    double kp_first = NAN;
    for (int k = 1; k < static_cast<int>(per_trial.size()); ++k) {
      double kp_k = 0;
      long n_k = 0;
      for (const auto& t : per_trial[k]) {
        for (int i = 1; i <= 4; ++i) kp_k += t.at("kp" + std::to_string(i));
        n_k += 4;
        if (k < s.relaxed_first) {
          je += t.at("joint_error");
          ee += t.at("ee_error");
          ++n;
          const auto rms = t.find("rms_cuff_force");
          const auto peak = t.find("peak_cuff_force");
          if (rms != t.end() && peak != t.end()) {
            cuff_rms += rms->second;
            cuff_peak += peak->second;
            ++n_cuff;
          }
        }
      }
      if (n_k == 0) continue;
      kp_k /= static_cast<double>(n_k);
      if (k == 1) kp_first = kp_k;
      if (k < s.relaxed_first) {
        kp += kp_k;
        ++nk;
      }
      // Before the protocol zeroes the gains itself.
      if (row.trials_to_15 < 0 && k <= s.zero_gains_after && std::isfinite(kp_first) && kp_k < 0.15 * kp_first) {
        row.trials_to_15 = k;
      }
    }
    row.kp_mean = nk ? kp / static_cast<double>(nk) : NAN;
    row.joint_error = n ? je / static_cast<double>(n) : NAN;
    row.ee_error = n ? ee / static_cast<double>(n) : NAN;
    // Every trial or none: a mean over part of them would not be the table's window.
    row.cuff_force_rms = n_cuff == n && n ? cuff_rms / static_cast<double>(n) : NAN;
    row.cuff_force_peak = n_cuff == n && n ? cuff_peak / static_cast<double>(n) : NAN;
    out.push_back(row);
  }
  return out;
}

std::vector<ClaimCheck> aan_patient_claims(const std::vector<AanCohortRow>& table) {
  const AanCohortRow *jbj = nullptr, *eeb = nullptr;
  for (const auto& r : table) {
    if (r.strategy == "JBJ") jbj = &r;
    if (r.strategy == "EEB") eeb = &r;
  }
  std::vector<ClaimCheck> out;
  if (!jbj || !eeb) return out;
  out.push_back({"aan_patient.1",
                 "JBJ keeps joint errors lower than EEB in early rehabilitation, at the cost of more assistance",
                 "seed 000, discussion (a hypothesis about patients)",
                 fmt("joint error %.3g", jbj->joint_error) + fmt(" vs %.3g rad", eeb->joint_error) +
                     fmt(", mean Kp %.3g", jbj->kp_mean) + fmt(" vs %.3g N m/rad", eeb->kp_mean),
                 jbj->joint_error < eeb->joint_error && jbj->kp_mean > eeb->kp_mean});
  return out;
}

std::vector<ClaimCheck> aan_study_claims(const AanStudy& s, const TrialMetrics& m) {
  std::vector<ClaimCheck> out = aan_claims(s, m);
  if (!s.patients.empty()) {
    for (auto& c : aan_patient_claims(aan_cohort_table(s, m))) out.push_back(std::move(c));
  }
  return out;
}

}  // namespace armrehab::protocol
