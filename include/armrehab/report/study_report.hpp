#pragma once
// The report of a study: the generic figures of default_report() plus the figures particular to
// the study, chosen from the store's "study" metadata.
//   aan_comparison: the analogue of seed 000's Fig. 5, the joint trajectories of trials 36 and 40
//   against the reference for a typical subject, one figure per strategy and joint.
//   transparency: the analogues of seed 004's Fig. 5 (each metric, Free against the EMU, per
//   target, with the Wilcoxon result and its significance mark) and Fig. 6 (percentage change
//   from Free for the EMU and the exoskeleton), and the wrist speed of one subject's reaches;
//   in place of the generic per-trial figures, which mean little for interleaved targets.

#include "armrehab/protocol/transparency_study.hpp"
#include "armrehab/report/report.hpp"
#include "armrehab/store/study_store.hpp"

namespace armrehab::report {

ReportPage study_report(const store::StudyStore& store);

// The AAN figures alone. The typical subject is the one whose mean joint error over trials 36-40,
// averaged over strategies, is the median of all subjects. Empty when the trials are missing.
std::vector<Figure> aan_trajectory_figures(const store::StudyStore& store, int first = 36, int last = 40);

// The transparency study's complete movements, as stored (trials with a "target" metric).
std::vector<protocol::ReachRecord> reach_records(const store::StudyStore& store);
// The transparency figures alone (empty without Free and EMU movements).
std::vector<Figure> transparency_figures(const store::StudyStore& store);
// Significance mark of a p-value: "***" p < 0.001, "**" p < 0.01, "*" p < 0.05, else "n.s.".
std::string significance_mark(double p);

}  // namespace armrehab::report
