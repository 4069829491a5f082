#pragma once
// The error-signal comparison of seed 000 (Proietti et al.): the AAN controller on the ABLE with
// virtual subjects, 40 trials per strategy tracking the outline of a foam block's face.
//
// Protocol (configurable, the paper's by default): trials 1-25 and 31-35 active, 26-30 relaxed,
// all gains zeroed after trial 35, 36-40 the task with a different inter-joint coordination.
// Task: the rod tip traces the 25 x 25 cm face; its four corners are joint configurations from the
// subject's inverse kinematics at the natural swivel angle, joined by straight lines in joint
// space, one outline per 10 s trial. Choices and their reasons: docs/aan.md.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "armrehab/control/aan.hpp"
#include "armrehab/control/joint_path.hpp"
#include "armrehab/human/aan_subject.hpp"
#include "armrehab/model/shoulder_rhythm.hpp"
#include "armrehab/protocol/patients.hpp"
#include "armrehab/protocol/runner.hpp"
#include "armrehab/protocol/shoulder.hpp"
#include "armrehab/protocol/sensitivity.hpp"
#include "armrehab/protocol/subjects.hpp"
#include "armrehab/protocol/study_hardware.hpp"

namespace armrehab::protocol {

struct AanTask {
  Vec3 block_center = Vec3(0.40, -0.05, -0.20);  // face centre from the shoulder [m]
  double block_size = 0.25;                      // face side [m]
  double swivel = deg2rad(20);                   // natural swivel angle [rad]
  double new_swivel = deg2rad(35);               // trials 36-40: added swivel [rad]
  double segment_time = 2.5;                     // one side of the outline [s]
};

struct AanStudy {
  std::string name, description;
  std::uint64_t seed = 0;
  std::vector<SubjectSpec> subjects;
  // EEB, JBJ, SJB, the extensions SJB_PJ, BLEND, and the comparator FIXED_PD (a PD with Kp =
  // fixed_pd_kp in every trial, no gain adaptation, no reset after zero_gains_after).
  std::vector<std::string> strategies;
  double fixed_pd_kp = 200;             // fixed_pd.kp [N m/rad], in [kp_min, kp_max]
  int fixed_pd_subjects = 5;            // fixed_pd.subjects: FIXED_PD runs on the first N subjects
  int trials = 40;
  double trial_duration = 10.0;         // [s]
  double timestep = 2e-4;               // plant step [s]
  Vec3 misalignment = Vec3::Zero();     // exoskeleton shoulder centre minus the subject's at rest [m]
  model::ShoulderModel shoulder = model::ShoulderModel::kRhythm;  // subject.shoulder
  model::ShoulderRhythmParams rhythm;   // subject.clavicle_length, subject.rhythm_scale
  control::AanParams gains;             // limits, gamma, xi; beta set per job
  std::string beta_rule = "calibrated"; // calibrated | paper
  double beta_fraction = 2.0;           // calibrated: beta = beta_fraction gamma / z_transparent
  int relaxed_first = 26, relaxed_last = 30;
  int zero_gains_after = 35;
  int new_first = 36, new_last = 40;
  AanTask task;
  human::AanSubjectParams active;       // the active subject (seed and noise set per subject)
  // subject.adaptation (with subject.adaptation_rates, then required); absent: none.
  human::AdaptationParams adaptation;
  double relaxed_effort = 0.2;          // relaxed: own-arm support fraction
  double relaxed_scale = 0.1;           // relaxed: feedback stiffness and damping scale
  SensitivitySpec sensitivity;          // `sensitivity` block (optional; empty when absent)
  // Virtual patients (protocol/aan_patients.hpp): empty, or one per subject in the same order,
  // whose impairments the active subject carries in every phase.
  std::vector<Patient> patients;
  std::string config_yaml;
  StudyHardware hardware;  // every session's hardware (set_hardware; docs/canopen.md)
};

// Reads path, or with an empty path the built-in studies/aan_comparison.yaml. strategies_override
// replaces the configured list when not empty (e.g. to add the extensions).
AanStudy load_aan_study(const std::string& path, int subjects_override = 0,
                        const std::vector<std::string>& strategies_override = {});
std::vector<Job> aan_jobs(const AanStudy& study);
JobFunction aan_job(const AanStudy& study);
std::map<std::string, std::string> aan_metric_units();

// The comparator's condition name, "FIXED_PD".
extern const char* const kFixedPd;

// The trial's phase name for index k: active, relaxed, new_coordination.
std::string aan_phase(const AanStudy& study, int k);

// The task's corners in the subject's joint space (ABLE coordinates), at swivel phi: the rod tip on
// the corner, with the GH centre on the rhythm when the subject's shoulder is `rhythm`.
std::vector<VecN> aan_corners(const AanStudy& study, const SubjectSpec& subject, double phi);

// Runs the whole study in memory on `workers` threads and checks its claims (for the sensitivity
// tables: nothing is stored).
std::vector<ClaimCheck> aan_claims_in_memory(const AanStudy& study, int workers);

// Misalignment over the study's postures: the distance between the exoskeleton's shoulder centre
// and the subject's GH centre, over the reference and new-coordination outlines of every subject
// (sampled at 100 Hz of trial time).
ShoulderMisalignment aan_misalignment(const AanStudy& study);

// The robot alone on the task in rigid mode (Kp, Kd = kp_max, kd_max) and transparent mode
// (Kp = Kd = 0): the per-trial z of every strategy signal. beta = fraction gamma / z_transparent.
struct BetaCalibration {
  VecN z_rigid_joint, z_transparent_joint;  // JBJ signal per joint
  double z_rigid_ee = 0, z_transparent_ee = 0;
  double z_rigid_alpha = 0, z_transparent_alpha = 0;
};
BetaCalibration calibrate_beta(const AanStudy& study, const SubjectSpec& subject, std::uint64_t seed);
VecN beta_for(const AanStudy& study, control::AanStrategy strategy, const BetaCalibration& c);
// The paper's values: JBJ (0.1, 0.1, 0.05, 0.05), SJB 0.01, EEB 0.01 (and 0.01 for extensions).
VecN paper_beta(control::AanStrategy strategy);

// Per strategy, per trial (1-based, index 0 unused), the metric maps of every subject.
using TrialMetrics = std::map<std::string, std::vector<std::vector<std::map<std::string, double>>>>;
std::vector<ClaimCheck> aan_claims(const AanStudy& study, const TrialMetrics& metrics);

// The slacking statistic of one condition: per subject, the mean contribution (metric
// "contribution") of the n trials ending at trial `last` minus that of trials 1..n, then the mean
// and standard error over subjects. Subjects are matched by their position in each trial's list
// (aan_metrics and aan_claims_in_memory keep it); only the positions present in all 2n trials
// count. NaN when no subject has them all.
struct ContributionChange {
  double first = 0, last = 0;  // mean contribution of the first and last n trials over subjects
  double change = 0, se = 0;   // last minus first: mean over subjects and its SE
  int subjects = 0;
};
ContributionChange contribution_change(const TrialMetrics& metrics, const std::string& condition, int last, int n = 5);

// The last trial of claim aan.8's window: the last before the protocol zeroes the gains
// (zero_gains_after; trial 35), else the last trial. In trials 36-40 every AAN strategy starts
// from the protocol's Kp = 0, not from its own adaptation, and the subject's intention changes.
int slacking_window_end(const AanStudy& study);

// Claim aan.8 alone, with n = min(5, last / 2) trials at each end (aan_claims includes it when
// FIXED_PD and one of EEB, JBJ, SJB ran).
std::optional<ClaimCheck> slacking_claim(const TrialMetrics& metrics, int last);

}  // namespace armrehab::protocol
