#pragma once
// The transparency evaluation of seed 004 (section III): virtual subjects reach from a fixed
// start to six targets, free, attached to the EMU in transparent mode at the wrist splint, and
// strapped into the ABLE exoskeleton in transparent mode at both cuffs (in the role the
// ArmeoPower plays in the paper's Fig. 6). A simulated tracker records the wrist; five metrics per
// movement; Wilcoxon signed-rank tests of Free against each robot; percentage changes from Free.
//
// Configuration (studies/transparency.yaml): see docs/transparency.md. Every value is required.

#include <map>
#include <string>
#include <vector>

#include "armrehab/analysis/wilcoxon.hpp"
#include "armrehab/human/adaptation.hpp"
#include "armrehab/human/reaching_subject.hpp"
#include "armrehab/protocol/runner.hpp"
#include "armrehab/protocol/sensitivity.hpp"
#include "armrehab/protocol/shoulder.hpp"
#include "armrehab/protocol/subjects.hpp"
#include "armrehab/protocol/study_hardware.hpp"
#include "armrehab/sim/tracker.hpp"

namespace armrehab::protocol {

struct ReachTarget {
  std::string name;  // e.g. "forward_up"
  Vec3 offset;       // wrist displacement from the start [m], x forward, y left, z up
};

struct TransparencyStudy {
  std::string name, description;
  std::uint64_t seed = 0;
  std::vector<SubjectSpec> subjects;
  std::vector<std::string> conditions;  // free, emu, exoskeleton (free first when present)
  std::vector<ReachTarget> targets;
  int repetitions = 10;
  sim::Vec4 start_posture = sim::Vec4::Zero();  // abduction, flexion, rotation, elbow [rad]
  double onset = 0.5;                // hold before the go [s]
  double movement_time = 1.0;        // planned reach time [s]
  double record_time = 1.5;          // recording from the go [s]
  double timestep = 1e-4;            // plant step [s]
  Vec3 exo_misalignment = Vec3::Zero();  // ABLE shoulder minus the subject's [m]
  sim::TrackerParams tracker;        // the wrist sensor
  double start_fraction = 0.05;      // movement start: speed above this fraction of the peak
  human::ReachingSubjectParams subject;  // seed and noise set per subject
  // The subject's trial-by-trial adaptation, carried over a job's trials (docs/subjects.md).
  human::AdaptationParams adaptation;
  ShoulderSpec shoulder;  // the subject's GH centre: fixed, or on the scapulohumeral rhythm
  SensitivitySpec sensitivity;  // the `sensitivity` block (empty when absent)
  std::string config_yaml;
  StudyHardware hardware;  // every session's hardware (set_hardware; docs/canopen.md)
};

// Reads path, or with an empty path the built-in studies/transparency.yaml. repetitions_override
// > 0 replaces the repetitions (for small runs).
TransparencyStudy load_transparency_study(const std::string& path, int subjects_override = 0,
                                          int repetitions_override = 0);
std::vector<Job> transparency_jobs(const TransparencyStudy& study);
JobFunction transparency_job(const TransparencyStudy& study);
std::map<std::string, std::string> transparency_metric_units();

// Trial k (1-based) of a job: the target index and the repetition (both 0-based). Targets are
// interleaved: 1..T is the first repetition of every target.
int target_of(const TransparencyStudy& study, int k);
int repetition_of(const TransparencyStudy& study, int k);

// The wrist start of a subject (shoulder frame) and its swivel angle.
struct ReachStart {
  Vec3 wrist;
  double swivel = 0;
};
ReachStart reach_start(const TransparencyStudy& study, const SubjectSpec& subject);

// The exoskeleton's misalignment over the study's postures: the distance between the ABLE's
// shoulder centre (exoskeleton_misalignment from the GH centre at rest) and the subject's GH
// centre, at 11 postures along the straight wrist path to every target of every subject.
ShoulderMisalignment transparency_misalignment(const TransparencyStudy& study);

// One reach of a study's subject to target `target` (0-based) as a finished trial (index, phase,
// metrics, the tracker's wrist signals, the cuff force; t_start = 0). The session: `robot` (none,
// emu, able) with `controller`; for arm_support, at support_level. seed: the trial's own.
struct ReachTrialSpec {
  model::RobotKind robot = model::RobotKind::kNone;
  std::string controller = "transparent";
  double support_level = 0;
  double gravity_fraction = 1.0;  // of the subject's feed-forward
  int target = 0;
  // The weights of the subject's internal model, or nullptr for none; with it, field_error (if
  // not null) receives the trial's learning signal.
  const human::FieldWeights* internal_model = nullptr;
  human::FieldWeights* field_error = nullptr;
};
TrialOutput run_reach_trial(const TransparencyStudy& study, const SubjectSpec& subject,
                            const ReachTrialSpec& spec, std::uint64_t seed);

// The five metrics of the paper (peak speed, time of peak speed, smoothness as SAL, curvature,
// accuracy) plus SPARC, in the order of the figures.
const std::vector<std::string>& transparency_metrics();

// One trial's metrics with its coordinates, as read back from the store.
struct ReachRecord {
  std::string condition;
  std::string subject;
  int target = 0, repetition = 0;
  std::map<std::string, double> metrics;
};

// The comparison of one condition with Free for one metric.
struct MetricComparison {
  double median_free = 0, median = 0;   // over every movement
  double percent_change = 0;            // 100 (median - median_free) / |median_free|
  double absolute_change = 0;           // median - median_free
  int pairs = 0;                        // subject x target means paired
  analysis::WilcoxonResult test;        // Free vs the condition, paired by subject and target
  bool tested = false;                  // false when fewer than one non-zero pair
};
struct TransparencySummary {
  // condition -> metric -> median over every movement (free included), the six metrics and
  // rms_cuff_force.
  std::map<std::string, std::map<std::string, double>> median;
  // condition (not free) -> metric -> comparison.
  std::map<std::string, std::map<std::string, MetricComparison>> vs_free;
};
TransparencySummary summarize_transparency(const std::vector<ReachRecord>& records);
std::vector<ClaimCheck> transparency_claims(const TransparencySummary& summary);
// The study run in memory (MemorySink, no store) and its claims, for the sensitivity table.
std::vector<ClaimCheck> transparency_claims_in_memory(const TransparencyStudy& study, int workers);

}  // namespace armrehab::protocol
