#pragma once
// A study's report: a self-contained index.html (HTML and CSS, no external assets) beside the
// figures it shows, with a facts table and the table of the claims checked for the study.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "armrehab/report/figure.hpp"
#include "armrehab/store/study_store.hpp"

namespace armrehab::report {

struct ReportPage {
  std::string title, subtitle;
  std::vector<Figure> figures;  // names unique within the page
  std::vector<store::Claim> claims;
  std::vector<std::pair<std::string, std::string>> facts;  // (what, value), shown in order
};

// Creates dir if needed, renders every figure into it and writes dir/index.html. The page shows
// each figure as <img src="name.svg"> with links to its PNG, CSV and gnuplot script, the facts
// and the claims (id, statement, source, our value, holds yes/no). Throws std::invalid_argument
// on duplicate figure names and whatever render_figure() throws.
void write_report(const ReportPage& page, const std::string& dir);

// The generic report of any study:
//  - for every summary metric found in the complete trials, a figure of the metric over the trial
//    index with one series per condition (the trial's, else its session's): the mean over the
//    sessions (subjects) of that condition with a band of +- one standard error (no band where
//    fewer than two sessions have the trial); aborted trials are left out;
//  - the claims from the store;
//  - facts: the study file, schema version, subjects, sessions per condition, trials complete and
//    aborted.
// The title is the meta key "name", else "study", else the file name; the subtitle is the key
// "description"; "software_version" and the creation time are facts when present.
// A metric's unit is read from the meta key "metric_unit.<metric>" (e.g. "metric_unit.rmse" =
// "rad"); a metric name that already holds "[unit]" is used as it is; otherwise the axis says
// "(unit not recorded)".
ReportPage default_report(const store::StudyStore& store);

// When the study was created, from the meta key "created" or "created_unix" (seconds since the
// epoch, shown as UTC "YYYY-MM-DD HH:MM:SS UTC"); nullopt if neither is set.
std::optional<std::string> created_text(const store::StudyStore& store);

// The main job's index: links to each study's report, given as (label, href relative to path),
// and the table of all claims. Creates the parent directory of path if needed.
void write_combined_index(const std::vector<std::pair<std::string, std::string>>& study_links,
                          const std::vector<store::Claim>& all_claims, const std::string& path);

}  // namespace armrehab::report
