#pragma once
// CSV export of a study, readable by pandas (read_csv) and MATLAB (readtable):
//  - one CSV per trial that has signals, named <job_key>_trial<NNN>.csv with the session's
//    job_key sanitized (sanitize_name()) and the 1-based trial index; if two sessions' keys
//    sanitize to the same text, _s<session id> is appended. Header row "t [s],<channel> [<unit>],
//    ..." (a channel without a unit has no brackets), then one row per sample; t is the time
//    since the trial's start, i / rate. Channels of a trial normally share one rate; if they do
//    not, one file per rate is written, <job_key>_trial<NNN>_<rate>Hz.csv, each with the channels
//    of that rate. A channel shorter than the longest of its file leaves empty cells.
//  - trials.csv, one row per trial (complete and aborted): session (job_key), subject (name),
//    condition, index, phase, status (complete | aborted), t_start [s], t_end [s], one column per
//    metric found in any trial (sorted by name; "<metric> [<unit>]" when the meta key
//    "metric_unit.<metric>" gives one; empty where a trial lacks it), and signals_csv: the trial's
//    signal files, separated by ';'.
// Numbers are written in their shortest round-trip form (strtod reads back the same double, as
// with %.17g); NaN and infinities as NaN, Inf, -Inf. Text fields are quoted per RFC 4180 when
// they hold a comma, quote or newline.

#include <cstddef>
#include <string>

#include "armrehab/store/study_store.hpp"

namespace armrehab::report {

struct ExportSummary {
  std::size_t trials = 0;        // rows of trials.csv
  std::size_t signal_files = 0;  // per-trial CSV files written
};

// Creates dir if needed and writes the files above into it, replacing files of the same name.
// Throws std::runtime_error naming a file that cannot be written.
ExportSummary export_csv(const store::StudyStore& store, const std::string& dir);

}  // namespace armrehab::report
