#pragma once
// One study, loaded and ready to run: its name, recorded configuration, subjects, jobs and job
// function, its metrics' units, and its claims from a store. The one place that knows how each
// study is loaded, for `report::run_study` (Python's armrehab.run_study) and a sweep's points.

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "armrehab/protocol/runner.hpp"
#include "armrehab/protocol/study_hardware.hpp"
#include "armrehab/protocol/subjects.hpp"
#include "armrehab/store/study_store.hpp"

namespace armrehab::report {

struct LoadedStudy {
  std::string name, description, config_yaml;
  std::vector<protocol::SubjectSpec> subjects;
  std::vector<protocol::Job> jobs;
  protocol::JobFunction fn;
  std::map<std::string, std::string> units;  // metric units, for the store's meta
  bool signals_for_claims = false;           // the claims read the trials' signals
  // The study's claims from a store holding its sessions only.
  std::function<std::vector<protocol::ClaimCheck>(const store::StudyStore&)> claims;
};

struct StudyLoadOptions {
  int subjects = 0;         // 0: the configuration's number
  int repetitions = 0;      // transparency: repetitions per target (0: the configuration's)
  bool extensions = false;  // aan: the configuration's strategies, then SJB_PJ and BLEND
  double trials_scale = 1;  // force_field: every phase shortened to this fraction, in (0, 1]
  // A sweep point's special parameters: subjects.cohort (aan: a patient cohort, as many as the
  // configuration's subjects, under the configuration's study name).
  std::map<std::string, std::string> special;
  protocol::StudyHardware hardware;  // every session's (protocol::set_hardware)
};

// Loads the study `study` (interaction, aan, transparency, arm_support, force_field,
// workspace_load; with hyphens too) from config_path (empty: the built-in one). The study's loader checks every value's range and throws
// std::invalid_argument naming the key, as it does an unknown study.
LoadedStudy load_study(const std::string& study, const std::string& config_path, const StudyLoadOptions& options);

}  // namespace armrehab::report
