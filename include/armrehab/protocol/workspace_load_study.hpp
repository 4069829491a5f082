#pragma once
// The reachable work area against abduction loading on the EMU (Sukal, Ellis & Dewald 2007;
// Ellis et al. 2008), in simulation: healthy subjects and mild, moderate and severe virtual
// patients (protocol/patients.hpp) reach outward, as far as they can, in `directions` evenly
// spaced horizontal directions from a start posture, attached to the EMU with its arm-weight
// support (control::ArmSupport) at each support level from 100 % (no load) to 0 % (the arm's
// full weight). The subject anticipates the support: their feed-forward carries the fraction
// 1 - s of their own arm's weight (human::ReachingSubjectParams::gravity_fraction).
//
// Per trial (one direction at one level) the farthest point reached is the sampled wrist
// position of largest displacement along the direction; the work area of a subject at a level is
// the area of the polygon of those points in the horizontal plane (shoelace, in direction order).
// Configuration: studies/workspace_load.yaml; choices and results: docs/patients.md.

#include <map>
#include <string>
#include <vector>

#include "armrehab/human/reaching_subject.hpp"
#include "armrehab/protocol/patients.hpp"
#include "armrehab/protocol/runner.hpp"
#include "armrehab/protocol/shoulder.hpp"
#include "armrehab/protocol/study_hardware.hpp"

namespace armrehab::protocol {

struct WorkspaceLoadStudy {
  std::string name, description;
  std::uint64_t seed = 0;
  std::vector<std::string> cohorts;     // bands: healthy, mild, moderate, severe
  int subjects_per_cohort = 5;
  std::uint64_t cohort_seed = 0;
  std::vector<Patient> patients;        // cohort by cohort
  std::vector<double> supports;         // support levels, each in [0, 1], decreasing
  int directions = 8;
  sim::Vec4 start_posture = sim::Vec4::Zero();  // [rad]
  double edge_fraction = 0.95;          // the intended target: this fraction of the reach edge
  double max_distance = 0.4;            // along a direction, at most [m]
  double onset = 0.3, movement_time = 1.0, hold_time = 0.7;  // [s]
  human::ReachingSubjectParams subject; // feedback gains and delays (noise and seed per trial)
  ShoulderSpec shoulder;                // the subjects' GH centre (`subject` block)
  std::string config_yaml;
  StudyHardware hardware;  // every session's hardware (set_hardware; docs/canopen.md)
};

WorkspaceLoadStudy load_workspace_load_study(const std::string& path, int subjects_override = 0);
std::vector<Job> workspace_load_jobs(const WorkspaceLoadStudy& study);
JobFunction workspace_load_job(const WorkspaceLoadStudy& study);
std::map<std::string, std::string> workspace_load_metric_units();
std::string support_condition(double level);  // "support_100"
std::vector<SubjectSpec> workspace_load_subjects(const WorkspaceLoadStudy& study);
// The distance between the arm-support law's calibrated shoulder centre (the GH centre at rest)
// and the subject's GH centre at the start and at the intended target of every direction, every
// patient. With the girdle the law follows the GH centre on the rhythm (control/arm_support.hpp).
ShoulderMisalignment workspace_load_misalignment(const WorkspaceLoadStudy& study);

// One trial as read back: the subject, the level and the farthest point.
struct FarthestPoint {
  std::string subject;
  double support = 0;
  int direction = 0;
  double x = 0, y = 0;  // [m], shoulder frame
};
// The polygon's area (shoelace) of points in order [m^2].
double polygon_area(const std::vector<double>& x, const std::vector<double>& y);

struct WorkArea {
  std::string cohort;
  double support = 0;
  double mean_cm2 = 0, se_cm2 = 0;
  int n = 0;
};
// The cohort of a subject name ("moderate_3" -> "moderate").
std::string cohort_of(const std::string& subject);
// Per subject and level with every direction complete: the area; then per cohort and level the
// mean and standard error over subjects.
std::map<std::string, std::map<double, double>> subject_areas(const std::vector<FarthestPoint>& points,
                                                              int directions);
std::vector<WorkArea> work_areas(const std::vector<FarthestPoint>& points, int directions);
std::vector<ClaimCheck> workspace_load_claims(const std::vector<WorkArea>& areas);

}  // namespace armrehab::protocol
