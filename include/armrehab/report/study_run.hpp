#pragma once
// A named study run into its store, and its claims checked from what the store then holds:
// what `armrehab study NAME` does before printing, for callers that are not the command line
// (armrehab.run_study in Python, docs/python.md). Progress goes to stderr.

#include <string>
#include <vector>

#include "armrehab/protocol/aan_study.hpp"
#include "armrehab/protocol/arm_support_study.hpp"
#include "armrehab/protocol/force_field_study.hpp"
#include "armrehab/protocol/interaction_study.hpp"
#include "armrehab/protocol/runner.hpp"
#include "armrehab/protocol/study_hardware.hpp"
#include "armrehab/store/study_store.hpp"

namespace armrehab::report {

struct StudyRunOptions {
  std::string config;       // study YAML; empty: the built-in one
  std::string db;           // study store; empty: out/<study>.db
  int subjects = 0;         // 0: the configuration's number
  int workers = 0;          // 0: the number of cores
  int repetitions = 0;      // transparency: repetitions per target (0: the configuration's)
  bool extensions = false;  // aan: also the extensions SJB_PJ and BLEND
  double trials_scale = 1;  // force_field: every phase shortened to this fraction, in (0, 1]
  bool progress = true;     // progress lines on stderr
  std::string software_version = "unknown";
  // Every session's hardware (`--hardware`, `--bus`, `--bus-effects`; docs/canopen.md): validated
  // and recorded as the CLI does, so a store is resumed only with the same.
  protocol::StudyHardware hardware;
};

struct StudyRunResult {
  std::string study;        // the configuration's study name
  std::string db;           // the store written
  protocol::RunReport run;
  std::vector<store::Claim> claims;  // also stored in the study (replace_claims)
};

// What a study's claims are computed from, as the store holds it (this run and earlier ones):
// the metrics of the complete trials per condition (interaction); per strategy and trial index
// 1..trials (aan; index 0 empty); per condition and subject name (arm support).
protocol::MetricsByCondition interaction_metrics(const store::StudyStore& store);
protocol::TrialMetrics aan_metrics(const store::StudyStore& store, int trials);
protocol::SupportMetrics arm_support_metrics(const store::StudyStore& store);
// The force-field study's complete trials, in the store's order (session, then trial).
std::vector<protocol::ForceFieldRecord> force_field_records(const store::StudyStore& store);

// The study names: interaction, aan, transparency, arm_support, force_field, workspace_load
// (arm-support, force-field and workspace-load also accepted).
const std::vector<std::string>& study_names();

// Runs the study (resuming a store that holds some of it) and replaces its claims. Throws
// std::invalid_argument on an unknown name or a bad configuration, naming the key; a failed job
// is reported in run.errors, an interrupted run in run.interrupted.
StudyRunResult run_study(const std::string& name, const StudyRunOptions& options);

}  // namespace armrehab::report
