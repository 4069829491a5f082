#pragma once
// The report of a study: the generic figures of default_report() plus the figures particular to
// the study, chosen from the store's "study" metadata.
//   aan_comparison: the analogue of seed 000's Fig. 5, the joint trajectories of trials 36 and 40
//   against the reference for a typical subject, one figure per strategy and joint.

#include "armrehab/report/report.hpp"
#include "armrehab/store/study_store.hpp"

namespace armrehab::report {

ReportPage study_report(const store::StudyStore& store);

// The AAN figures alone. The typical subject is the one whose mean joint error over trials 36-40,
// averaged over strategies, is the median of all subjects. Empty when the trials are missing.
std::vector<Figure> aan_trajectory_figures(const store::StudyStore& store, int first = 36, int last = 40);

}  // namespace armrehab::report
