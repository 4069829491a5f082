#pragma once
// The validation of arm-weight support on the EMU (seed 004, section IV) in simulation:
//   hold: the subject's arm on the EMU at static postures across the workspace, the support at
//         each level; the shoulder and elbow torques the subject produces to hold still, averaged
//         over the end of each hold;
//   reach: a weak subject (feed-forward carrying only part of the arm's weight) reaching to the
//         transparency study's targets with the support off and on, with the five metrics.
// Configuration: studies/arm_support.yaml; choices and results: docs/arm_support.md.

#include <map>
#include <string>
#include <vector>

#include "armrehab/human/reaching_subject.hpp"
#include "armrehab/protocol/runner.hpp"
#include "armrehab/protocol/sensitivity.hpp"
#include "armrehab/protocol/shoulder.hpp"
#include "armrehab/protocol/subjects.hpp"
#include "armrehab/protocol/transparency_study.hpp"
#include "armrehab/protocol/study_hardware.hpp"

namespace armrehab::protocol {

struct ArmSupportStudy {
  std::string name, description;
  std::uint64_t seed = 0;
  std::vector<SubjectSpec> subjects;
  ShoulderSpec shoulder;  // the subject's GH centre (`subject` block): also the reaches'
  // Hold part: postures (arm joints [rad]) from the grid of the configuration, each level.
  std::vector<sim::Vec4> postures;
  std::vector<double> hold_levels;       // support levels, each in [0, 1]
  double hold_time = 2.0;                // [s]
  double measure_window = 0.5;           // the last part of the hold that is averaged [s]
  double hold_stiffness = 150;           // the subject's postural stiffness [N m/rad]
  double hold_damping = 8;               // [N m s/rad]
  // Reach part.
  std::vector<double> reach_levels;
  int reach_repetitions = 2;
  double gravity_fraction = 0.5;         // of the weak subject
  TransparencyStudy reach;               // targets, start, timing, tracker, subject (from the
                                         // transparency study's built-in configuration)
  SensitivitySpec sensitivity;  // the `sensitivity` block (empty when absent)
  std::string config_yaml;
  StudyHardware hardware;  // every session's hardware (set_hardware; docs/canopen.md)
};

ArmSupportStudy load_arm_support_study(const std::string& path, int subjects_override = 0);
std::vector<Job> arm_support_jobs(const ArmSupportStudy& study);
JobFunction arm_support_job(const ArmSupportStudy& study);
std::map<std::string, std::string> arm_support_metric_units();

// Condition names: "hold_<percent>" and "reach_<percent>", e.g. hold_100.
std::string hold_condition(double level);
std::string reach_condition(double level);

// Per condition, the trial metric maps (trial index order, 1-based index at position index - 1)
// of every subject: by_condition[condition][subject] = metrics of its trials in order.
using SupportMetrics = std::map<std::string, std::map<std::string, std::vector<std::map<std::string, double>>>>;
std::vector<ClaimCheck> arm_support_claims(const ArmSupportStudy& study, const SupportMetrics& metrics);
// The study run in memory (MemorySink, no store) and its claims, for the sensitivity table.
std::vector<ClaimCheck> arm_support_claims_in_memory(const ArmSupportStudy& study, int workers);

// The distance between the law's calibrated shoulder centre (the GH centre at rest) and the
// subject's GH centre over the hold postures. With the girdle the law follows the GH centre on the
// rhythm (control/arm_support.hpp); the trials' shoulder_estimate_error says how closely.
ShoulderMisalignment arm_support_misalignment(const ArmSupportStudy& study);

}  // namespace armrehab::protocol
