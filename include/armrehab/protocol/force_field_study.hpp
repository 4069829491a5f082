#pragma once
// The force-field adaptation experiment (Shadmehr & Mussa-Ivaldi 1994, J Neurosci 14:3208) with
// the spontaneous-recovery paradigm of Smith, Ghazizadeh & Shadmehr 2006 (PLoS Biol 4:e179), on
// the EMU. Virtual subjects reach from a centre to 8 targets on a circle in the horizontal plane.
//
// Block "learning" (two-state subject): null-field baseline, curl-field exposure (force_field,
// F = B v), null-field washout. Block "recovery", once with a two-state and once with a one-state
// subject: baseline, long exposure to B, the counter-field -B until the subject's learnt field no
// longer compensates B (its model-side adaptation index <= 0, at most the phase's trial count),
// then error-clamp trials (force_channel). The subject's adaptation carries from trial to trial
// within a job (one job per subject and block).
//
// Per trial: the signed perpendicular deviation at peak speed [m] (positive to the left of the
// movement, n = z x u), and in channel trials the adaptation index: the regression slope, through
// the origin, of the lateral force the subject pushes with (-n . F_cuff) on the ideal
// compensatory force (-n . B v) over the movement. Configuration: studies/force_field.yaml;
// docs/force_field.md.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "armrehab/human/adaptation.hpp"
#include "armrehab/human/reaching_subject.hpp"
#include "armrehab/protocol/runner.hpp"
#include "armrehab/protocol/sensitivity.hpp"
#include "armrehab/protocol/shoulder.hpp"
#include "armrehab/protocol/subjects.hpp"
#include "armrehab/protocol/study_hardware.hpp"

namespace armrehab::protocol {

// One phase of a block: its name (baseline, exposure, washout, counter, clamp), the environment
// (null_field, field, counter_field, channel) and its number of trials (the counter phase: at most).
struct ForceFieldPhase {
  std::string name;
  std::string environment;
  int trials = 0;
};

struct ForceFieldStudy {
  std::string name, description;
  std::uint64_t seed = 0;
  std::vector<SubjectSpec> subjects;
  int targets = 8;                    // on a circle, the first straight ahead (+x)
  double radius = 0.10;               // [m]
  sim::Vec4 start_posture = sim::Vec4::Zero();  // the centre's arm posture [rad]
  double onset = 0.3, movement_time = 0.6, record_time = 0.9, timestep = 1e-4;  // [s]
  Eigen::Matrix2d field = Eigen::Matrix2d::Zero();  // B [N s/m]
  double channel_stiffness = 3000, channel_damping = 50;  // [N/m], [N s/m]
  std::vector<ForceFieldPhase> learning, recovery;
  std::vector<std::string> recovery_models;  // two_state, one_state
  human::ReachingSubjectParams subject;      // noise and seed per subject and trial
  human::AdaptationParams adaptation;        // rates; the model per block
  ShoulderSpec shoulder;                     // the subject's GH centre (the EMU has no shoulder axes)
  SensitivitySpec sensitivity;               // the `sensitivity` block (empty when absent)
  std::string config_yaml;
  StudyHardware hardware;  // every session's hardware (set_hardware; docs/canopen.md)
};

// Reads path, or with an empty path the built-in studies/force_field.yaml. trials_scale in (0, 1]
// shortens every phase (at least 1 trial each), for small runs.
ForceFieldStudy load_force_field_study(const std::string& path, int subjects_override = 0,
                                       double trials_scale = 1.0);
// Jobs: per subject, "learning" and "recovery_<model>" for each recovery model.
std::vector<Job> force_field_jobs(const ForceFieldStudy& study);
JobFunction force_field_job(const ForceFieldStudy& study);
std::map<std::string, std::string> force_field_metric_units();

// The target direction of trial k (1-based): (k - 1) mod targets.
Vec3 force_field_direction(const ForceFieldStudy& study, int k);

// The signed perpendicular deviation at peak speed [m] of a hand path p (world frame, sampled
// at fs [Hz] from the go) from the line start -> target in the horizontal plane, positive along
// n = z x u. Throws std::invalid_argument for fewer than 3 samples.
double perpendicular_error_at_peak_speed(const std::vector<Vec3>& p, double fs, const Vec3& start,
                                         const Vec3& target);
// The regression slope through the origin of y on x (sum x y / sum x^2); NaN when sum x^2 = 0.
double regression_slope(const std::vector<double>& x, const std::vector<double>& y);
// The model-side adaptation index of internal-model weights x: <W_v, C>_F / <C, C>_F, with W_v
// the horizontal 2 x 2 block of the velocity columns and C = B the field.
double model_adaptation_index(const human::FieldWeights& x, const Eigen::Matrix2d& field);

// One trial as read back from the store.
struct ForceFieldRecord {
  std::string subject, condition, phase;
  int index = 0;
  double perp_error = 0;         // [m]
  double adaptation_index = NAN;  // channel trials only
};
// A completed trial's record from its metrics (perp_error, adaptation_index; NaN where absent), as
// the store's reader and the in-memory run both build it.
ForceFieldRecord force_field_record(std::string subject, std::string condition, std::string phase, int index,
                                    const std::map<std::string, double>& metrics);
std::vector<ClaimCheck> force_field_claims(const ForceFieldStudy& study, const std::vector<ForceFieldRecord>& records);
// The study run in memory (MemorySink, no store) and its claims, for the sensitivity table.
std::vector<ClaimCheck> force_field_claims_in_memory(const ForceFieldStudy& study, int workers);

}  // namespace armrehab::protocol
