#pragma once
// The interaction check: each virtual subject, strapped into each robot in each controller mode,
// holds a posture and swings the shoulder slowly for a number of short trials, while the cuff
// forces, torques and safety events are recorded. It checks the whole chain (plant, subject,
// controller, supervisor, executive, runner, store, report) and how transparent each robot is
// in the simplest task; the papers' studies come in their own files.
//
// Configuration (studies/interaction_check.yaml):
//   study: name, description: text, seed: integer,
//   subjects: see subjects.hpp,
//   conditions: list of emu_transparent, emu_joint_impedance, able_transparent, able_joint_impedance,
//   trials: 1..100, trial_duration: [0.5, 60] s.

#include <map>
#include <string>
#include <vector>

#include "armrehab/protocol/runner.hpp"
#include "armrehab/protocol/study_hardware.hpp"
#include "armrehab/protocol/subjects.hpp"

namespace armrehab::protocol {

struct InteractionStudy {
  std::string name;
  std::string description;
  std::uint64_t seed = 0;
  std::vector<SubjectSpec> subjects;
  std::vector<std::string> conditions;
  int trials = 1;
  double trial_duration = 2.0;  // [s]
  std::string config_yaml;      // the configuration as loaded, for the record
  StudyHardware hardware;       // every session's hardware (set_hardware; docs/canopen.md)
};

// Reads path, or with an empty path the built-in studies/interaction_check.yaml. Throws
// std::invalid_argument naming the file, the key, the value and the allowed range.
InteractionStudy load_interaction_study(const std::string& path, int subjects_override = 0);
std::vector<Job> interaction_jobs(const InteractionStudy& study);
JobFunction interaction_job(const InteractionStudy& study);
// Unit of each trial metric, for reports.
std::map<std::string, std::string> interaction_metric_units();

// Trial metrics by condition, one vector of metric maps per condition, in any order.
using MetricsByCondition = std::map<std::string, std::vector<std::map<std::string, double>>>;
std::vector<ClaimCheck> interaction_claims(const MetricsByCondition& metrics);

}  // namespace armrehab::protocol
